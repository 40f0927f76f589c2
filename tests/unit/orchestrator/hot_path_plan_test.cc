// What leasing, heartbeats, completions and the lease reaper ask SQLite, and
// the plan of each statement: every row is found through an index (no SCAN
// of a table, no sort in a temporary b-tree), so that these stay cheap in the
// number of queued tasks and batches (issue 24: one coordinator for a
// thousand nodes). The statements are the ones the real code runs, traced.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "core/artifact_root.h"
#include "core/sha256.h"
#include "core/strict_json.h"
#include "orchestrator/coordinator.h"
#include "tests/support/temp_dir.h"

namespace kickoff::orchestrator {
namespace {

using kickoff::testing::SourcePath;
using nlohmann::json;

// A batch of `rounds` x 2 minisim matches with extraction and training.
json Body(int rounds) {
  json spec = *ReadStrictJsonFile(SourcePath("configs/matchups/dataset-helios2017.json"));
  spec["matchups"] = json::array({spec["matchups"][0]});
  spec["matchups"][0]["rounds"] = rounds;
  spec["train"]["levels"] = {"low"};
  return {{"spec", spec},
          {"teams", *ReadStrictJsonFile(SourcePath("configs/teams/minisim.json"))},
          {"server", *ReadStrictJsonFile(SourcePath("configs/servers/minisim.json"))}};
}

bool IsControl(const std::string& sql) {
  for (const char* word : {"BEGIN", "COMMIT", "ROLLBACK", "PRAGMA", "SAVEPOINT", "RELEASE"}) {
    if (sql.rfind(word, 0) == 0) {
      return true;
    }
  }
  return false;
}

TEST(HotPathPlanTest, LeasesHeartbeatsAndCompletionsFindEveryRowThroughAnIndex) {
  kickoff::testing::TempDir dir;
  CoordinatorOptions options;
  options.artifact_root = dir.File("shared");  // completions with logs in a shared root too
  auto opened = Coordinator::Open(dir.File("data"), options);
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  Coordinator& c = **opened;
  int64_t now = 1000;
  for (int i = 0; i < 3; ++i) {  // other batches queued beside the one worked on
    ASSERT_TRUE(c.Submit(Body(20), ++now).ok());
  }

  std::set<std::string> statements;
  c.store().database().TraceStatements([&](const std::string& sql) { statements.insert(sql); });
  auto lease = c.Lease(json{{"worker", "w"}, {"kinds", {"match"}}, {"slots", 3}}, ++now);
  ASSERT_TRUE(lease.ok()) << lease.status().ToString();
  const json tasks = (*lease)["tasks"];
  ASSERT_EQ(tasks.size(), 3u);
  ASSERT_TRUE(
      c.Lease(json{{"worker", "w"}, {"kinds", {"train", "extract"}}, {"slots", 1}}, ++now).ok());
  json leases = json::array();
  for (const json& t : tasks) {
    leases.push_back({{"task", t["id"]}, {"attempt_id", t["attempt_id"]}});
  }
  ASSERT_TRUE(c.HeartbeatAll(json{{"worker", "w"}, {"leases", leases}}, ++now).ok());
  ASSERT_TRUE(
      c.Heartbeat(tasks[0]["id"].get<int64_t>(), {{"attempt_id", tasks[0]["attempt_id"]}}, ++now)
          .ok());
  const json result = {{"outcome", "completed"}, {"left_score", 1}, {"right_score", 0}};
  const int64_t first = tasks[0]["id"].get<int64_t>();
  const std::string rel = artifact_root::PathOf(tasks[0]["batch"].get<int64_t>(), first,
                                                tasks[0]["attempt_id"].get<std::string>(), "log");
  std::filesystem::create_directories(
      std::filesystem::path(dir.File("shared/" + rel)).parent_path());
  std::ofstream(dir.File("shared/" + rel)) << "log";
  const json shared = {{"name", "log"}, {"path", rel}, {"size", 3}, {"sha256", Sha256Hex("log")}};
  auto done = c.Complete(first,
                         {{"attempt_id", tasks[0]["attempt_id"]},
                          {"success", true},
                          {"result", result},
                          {"shared_artifacts", json::array({shared})}},
                         ++now);
  ASSERT_TRUE(done.ok()) << done.status().ToString();
  c.RecordVerification(
      {{first, "log", dir.File("shared/" + rel), 3, Sha256Hex("log")}, "digest", ""});
  ASSERT_TRUE(c.Complete(tasks[1]["id"].get<int64_t>(),
                         {{"attempt_id", tasks[1]["attempt_id"]},
                          {"success", false},
                          {"error", "a team crashed"}},
                         ++now)
                  .ok());
  ASSERT_TRUE(
      c.Release(tasks[2]["id"].get<int64_t>(), {{"attempt_id", tasks[2]["attempt_id"]}}, ++now)
          .ok());
  ASSERT_TRUE(c.store().ExpireLeases(now + 3'600'000).ok());
  c.store().database().TraceStatements({});

  int checked = 0;
  for (const std::string& sql : statements) {
    if (IsControl(sql)) {
      continue;
    }
    Result<std::vector<std::string>> plan = c.store().database().QueryPlan(sql);
    ASSERT_TRUE(plan.ok()) << sql << ": " << plan.status().ToString();
    ++checked;
    for (const std::string& step : *plan) {
      EXPECT_FALSE(step.rfind("SCAN ", 0) == 0 && step != "SCAN CONSTANT ROW")
          << sql << "\n  walks a whole table or index: " << step;
      EXPECT_EQ(step.find("TEMP B-TREE"), std::string::npos)
          << sql << "\n  sorts what it reads: " << step;
    }
  }
  EXPECT_GE(checked, 8) << "the trace saw too few statements to mean anything";
}

}  // namespace
}  // namespace kickoff::orchestrator
