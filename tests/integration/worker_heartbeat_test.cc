// POST /v1/heartbeat over real HTTP on loopback: a worker's every lease
// renewed in one request, past the 2 s lease of the test daemon, and each
// lease it cannot renew named with why.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>

#include "client/api_client.h"
#include "tests/support/daemon.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

class WorkerHeartbeatTest : public ::testing::Test {
 protected:
  WorkerHeartbeatTest() : daemon_(dir_.File("data")), api_(daemon_.Endpoint()) {}
  TempDir dir_;
  Daemon daemon_;
  client::ApiClient api_;
};

TEST_F(WorkerHeartbeatTest, RenewsEveryLeaseOfAWorkerInOneRequest) {
  ASSERT_TRUE(api_.Call("POST", "/v1/batches", DemoBody(1)).ok());
  auto lease =
      api_.Call("POST", "/v1/lease", json{{"worker", "w1"}, {"kinds", {"match"}}, {"slots", 2}});
  ASSERT_TRUE(lease.ok());
  ASSERT_EQ((*lease)["tasks"].size(), 2u);
  const json a = (*lease)["tasks"][0], b = (*lease)["tasks"][1];
  const json beat = {{"worker", "w1"},
                     {"leases",
                      {{{"task", a["id"]}, {"attempt_id", a["attempt_id"]}},
                       {{"task", b["id"]}, {"attempt_id", b["attempt_id"]}},
                       {{"task", 9999}, {"attempt_id", "9999-1-x"}}}}};
  // Beaten every 1.2 s, both outlive their 2 s lease.
  for (int i = 0; i < 3; ++i) {
    std::this_thread::sleep_for(1200ms);
    auto r = api_.Call("POST", "/v1/heartbeat", beat);
    ASSERT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_EQ((*r)["lease_ms"], 2000);
    EXPECT_EQ((*r)["renewed"], json({a["id"], b["id"]}));
    ASSERT_EQ((*r)["refused"].size(), 1u);
    EXPECT_EQ((*r)["refused"][0]["task"], 9999);
    EXPECT_EQ((*r)["refused"][0]["error"], "not_found");
  }
  auto other =
      api_.Call("POST", "/v1/lease", json{{"worker", "w2"}, {"kinds", {"match"}}, {"slots", 8}});
  ASSERT_TRUE(other.ok());
  for (const json& t : (*other)["tasks"]) {
    EXPECT_NE(t["id"], a["id"]);
    EXPECT_NE(t["id"], b["id"]);
  }
  // A completed task is refused as stale; a bad body names where.
  json done = {{"attempt_id", a["attempt_id"]},
               {"success", true},
               {"result", {{"outcome", "completed"}, {"left_score", 0}, {"right_score", 0}}}};
  ASSERT_TRUE(
      api_.Call("POST", "/v1/tasks/" + std::to_string(a["id"].get<int64_t>()) + "/complete", done)
          .ok());
  auto after = api_.Call("POST", "/v1/heartbeat", beat);
  ASSERT_TRUE(after.ok());
  EXPECT_EQ((*after)["renewed"], json({b["id"]}));
  EXPECT_EQ((*after)["refused"][0]["task"], a["id"]);
  EXPECT_EQ((*after)["refused"][0]["error"], "conflict");
  auto bad =
      api_.Call("POST", "/v1/heartbeat", json{{"worker", "w1"}, {"leases", {{{"task", "7"}}}}});
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("/leases/0/task: must be a positive integer"));
}

}  // namespace
}  // namespace kickoff::testing
