// The long reads (GET /v1/batches/B/results and /report) on kickoffd's
// reader threads, each on a read-only coordinator kept between requests:
// an orchestrator::Daemon on loopback, as kickoffd starts one. A report
// held on a reader does not hold a worker's lease, completion or a status on
// the I/O thread, and a results read meanwhile sees what was committed a
// moment before; many reads keep no more descriptors than readers; a kept
// reader follows a sequential test as the I/O thread does.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <future>
#include <thread>
#include <vector>

#include "client/api_client.h"
#include "orchestrator/daemon.h"
#include "tests/support/daemon.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

// This process's open descriptors of kickoff.db under `dir`.
int DatabaseDescriptors(const std::string& dir) {
  const std::filesystem::path db = std::filesystem::path(dir) / "kickoff.db";
  int n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/fd", ec)) {
    n += std::filesystem::read_symlink(e.path(), ec) == db ? 1 : 0;
  }
  return n;
}

// kickoffd in this process on loopback, with `reporter` behind
// GET /v1/batches/B/report, running until it goes out of scope.
struct Running {
  std::unique_ptr<Daemon> daemon;
  client::Endpoint endpoint;
};

Running Start(const std::string& data_dir, BatchReporter reporter) {
  DaemonOptions options;
  options.data_dir = data_dir;
  options.reporter = std::move(reporter);
  Result<std::unique_ptr<Daemon>> d = Daemon::Start(options);
  EXPECT_TRUE(d.ok()) << d.status().ToString();
  Running r;
  if (d.ok()) {
    r.daemon = std::move(*d);
    r.daemon->RunInBackground();
    r.endpoint.port = r.daemon->port();
    r.endpoint.token = r.daemon->token();
  }
  return r;
}

// The batch's id, submitted with `body`.
std::string Submit(client::ApiClient& api, const json& body) {
  Result<json> submitted = api.Call("POST", "/v1/batches", body);
  EXPECT_TRUE(submitted.ok()) << submitted.status().ToString();
  return submitted.ok() ? std::to_string((*submitted)["id"].get<int64_t>()) : "0";
}

TEST(HttpServerReaderTest, AHeldReportDoesNotHoldTheWorkersRequests) {
  kickoff::testing::TempDir dir;
  std::promise<void> release;
  std::shared_future<void> released = release.get_future().share();
  std::atomic<int> holding = 0;
  Running k = Start(dir.File("data"), [&](Coordinator& c, int64_t batch, int64_t) -> Result<json> {
    ++holding;
    released.wait();
    Result<json> results = c.Results(batch, true);
    if (!results.ok()) {
      return results.status();
    }
    return json{{"read_only", c.read_only()}, {"matches", (*results)["matches"].size()}};
  });
  ASSERT_NE(k.daemon, nullptr);
  client::Endpoint e = k.endpoint;
  e.timeout = std::chrono::seconds(5);  // a request held behind the report fails, not hangs
  client::ApiClient api(e);
  const std::string batch = Submit(api, kickoff::testing::DemoBody(1));

  Result<json> report = Status::Unavailable("not answered");
  std::thread slow([&] {
    client::ApiClient own(e);
    report = own.Call("GET", "/v1/batches/" + batch + "/report");
  });
  ASSERT_TRUE(kickoff::testing::WaitFor([&] { return holding == 1; }, 10s));
  // The report is held on a reader thread; the I/O thread goes on.
  Result<json> lease =
      api.Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
  ASSERT_TRUE(lease.ok()) << lease.status().ToString();
  ASSERT_EQ((*lease)["tasks"].size(), 1u);
  const json task = (*lease)["tasks"][0];
  Result<json> done =
      api.Call("POST", "/v1/tasks/" + std::to_string(task["id"].get<int64_t>()) + "/complete",
               json{{"attempt_id", task["attempt_id"]},
                    {"success", true},
                    {"result", {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}}}});
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  EXPECT_TRUE(api.Call("GET", "/v1/batches/" + batch).ok());
  // A results read on the other reader thread meanwhile, and it sees the
  // completion just committed.
  Result<json> results = api.Call("GET", "/v1/batches/" + batch + "/results");
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  int completed = 0;
  for (const json& m : (*results)["matches"]) {
    completed += m.value("outcome", "") == "completed" ? 1 : 0;
  }
  EXPECT_EQ(completed, 1);
  EXPECT_EQ(holding, 1);  // still held

  release.set_value();
  slow.join();
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ((*report)["read_only"], true);
  EXPECT_EQ((*report)["matches"], (*results)["matches"].size());
}

// Each long read opens a read-only connection and closes it; SQLite keeps
// the closed one's descriptor of kickoff.db while kickoffd's connection
// holds a lock there, and the next read takes it again: one per reader
// thread at most, however many reads come.
TEST(HttpServerReaderTest, ManyLongReadsKeepAtMostOneDescriptorPerReaderThread) {
  kickoff::testing::TempDir dir;
  Running k = Start(dir.File("data"), [](Coordinator& c, int64_t batch, int64_t) -> Result<json> {
    Result<json> results = c.Results(batch, true);
    if (!results.ok()) {
      return results.status();
    }
    return json{{"matches", (*results)["matches"].size()}};
  });
  ASSERT_NE(k.daemon, nullptr);
  const client::Endpoint e = k.endpoint;
  client::ApiClient api(e);
  const std::string batch = Submit(api, kickoff::testing::DemoBody(1));
  const int before = DatabaseDescriptors(dir.File("data"));
  ASSERT_GE(before, 1);  // kickoffd's own connection

  std::atomic<int> answered = 0;
  for (int round = 0; round < 5; ++round) {
    std::vector<std::thread> readers;
    for (int i = 0; i < 8; ++i) {
      readers.emplace_back([&, i] {
        client::ApiClient own(e);
        const std::string what = i % 2 == 0 ? "/report" : "/results";
        answered += own.Call("GET", "/v1/batches/" + batch + what).ok() ? 1 : 0;
      });
    }
    for (std::thread& t : readers) {
      t.join();
    }
    EXPECT_LE(DatabaseDescriptors(dir.File("data")), before + 2) << "after round " << round;
  }
  EXPECT_EQ(answered, 40);
}

// A reader is kept between requests; the sequential test it follows is
// built again for each, so that a report after a completion has it, as
// GET /v1/batches/B on the I/O thread does.
TEST(HttpServerReaderTest, AKeptReaderSeesTheSequentialTestMoveOn) {
  kickoff::testing::TempDir dir;
  Running k =
      Start(dir.File("data"), [](Coordinator& c, int64_t batch, int64_t now) -> Result<json> {
        Result<json> shown = c.ShowBatch(batch, now);
        if (!shown.ok()) {
          return shown.status();
        }
        return json{{"llr_path", (*shown)["sequential"]["llr_path"]}};
      });
  ASSERT_NE(k.daemon, nullptr);
  const client::Endpoint e = k.endpoint;
  client::ApiClient api(e);
  json body = kickoff::testing::DemoBody(1);
  body["spec"].erase("report");
  body["spec"]["matchups"] = json::array(
      {{{"left", "Cyrus2018"}, {"right", "Cyrus2017"}, {"rounds", 20}, {"swap_sides", true}}});
  body["spec"]["sequential"] = {{"test", "head_to_head"},
                                {"candidate", "Cyrus2018"},
                                {"baseline", "Cyrus2017"},
                                {"elo0", 0},
                                {"elo1", 100}};
  const std::string batch = Submit(api, body);
  for (int pair = 0; pair < 3; ++pair) {
    // One unit: both matches of a pair, the candidate winning each.
    for (int side = 0; side < 2; ++side) {
      Result<json> lease =
          api.Call("POST", "/v1/lease", json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 1}});
      ASSERT_TRUE(lease.ok() && (*lease)["tasks"].size() == 1u) << lease->dump();
      const json task = (*lease)["tasks"][0];
      const bool left = task["payload"]["match"]["left"] == "Cyrus2018";
      ASSERT_TRUE(api.Call("POST",
                           "/v1/tasks/" + std::to_string(task["id"].get<int64_t>()) + "/complete",
                           json{{"attempt_id", task["attempt_id"]},
                                {"success", true},
                                {"result",
                                 {{"outcome", "completed"},
                                  {"left_score", left ? 2 : 0},
                                  {"right_score", left ? 0 : 2}}}})
                      .ok());
    }
    Result<json> shown = api.Call("GET", "/v1/batches/" + batch);
    Result<json> report = api.Call("GET", "/v1/batches/" + batch + "/report");
    ASSERT_TRUE(shown.ok() && report.ok());
    EXPECT_EQ((*report)["llr_path"], (*shown)["sequential"]["llr_path"]) << "after pair " << pair;
    EXPECT_EQ((*report)["llr_path"].size(), static_cast<size_t>(pair + 1));
  }
}

}  // namespace
}  // namespace kickoff::orchestrator
