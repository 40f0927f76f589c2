// kickoffd and kickoff-worker processes sharing an artifact root
// (--artifact-root on both, core/artifact_root.h): the logs and shards of a
// minisim batch written there and recorded where they are, read in place by
// the extract tasks and by kickoffd's downloads, their digests checked by
// kickoffd's verifier; and a worker that does not see kickoffd's root.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "core/artifact_root.h"
#include "core/sha256.h"
#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

json InfoOf(Cluster& c, int64_t task, const std::string& name) {
  return c.Get("/v1/tasks/" + std::to_string(task) + "/artifacts/" + name + "?info=1");
}

TEST(SharedRootE2eTest, LogsAndShardsAreWrittenIntoTheRootAndReadThereInPlace) {
  TempDir shared;
  const std::string root = shared.File("root");
  Cluster c(10, {}, "127.0.0.1", {"--artifact-root", root});
  // 4 matches of 300 cycles, the two of Cyrus2017 extracted at one level.
  const int64_t batch =
      c.Submit(1, 150, {{"extract", {{"teams", {"Cyrus2017"}}, {"levels", {"low"}}}}});
  c.StartWorker("w1", 2, "", {"--artifact-root", root});
  ASSERT_TRUE(c.WaitFinished(batch, 120s))
      << c.Show(batch).dump() << ReadFile(c.dir().File("w1.err"));
  const json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["extract"]["done"], 2) << show.dump();
  const json results = c.Results(batch);
  ExpectOneCompletedResultPerMatch(results, 4);
  std::vector<std::pair<int64_t, std::string>> stored;  // (task, name) of every artifact
  for (const json& m : results["matches"]) {
    const int64_t task = m["task"].get<int64_t>();
    EXPECT_FALSE(fs::exists(c.dir().File("data/artifacts/" + std::to_string(task))))
        << "a log of task " << task << " went through kickoffd";
    ASSERT_FALSE(m["artifacts"].empty()) << m.dump();
    for (const json& a : m["artifacts"]) {
      stored.emplace_back(task, a["name"].get<std::string>());
      EXPECT_EQ(a.value("shared_path", ""),
                InfoOf(c, task, a["name"].get<std::string>()).value("path", "-"));
    }
  }
  const json ds = c.Get("/v1/datasets?batch=" + std::to_string(batch) + "&shards=1");
  ASSERT_EQ(ds["shards"].size(), 2u) << ds.dump();
  for (const json& sh : ds["shards"]) {
    stored.emplace_back(sh["task"].get<int64_t>(), sh["artifact"].get<std::string>());
  }
  // Each is recorded in the root under its attempt, and its digest is
  // checked by kickoffd's verifier soon after.
  for (const auto& [task, name] : stored) {
    ASSERT_TRUE(
        WaitFor([&] { return InfoOf(c, task, name).value("verified", "") == "digest"; }, 20s))
        << InfoOf(c, task, name).dump();
    const json info = InfoOf(c, task, name);
    EXPECT_EQ(info["location"], "shared");
    const std::optional<artifact_root::Parsed> p =
        artifact_root::Parse(info["path"].get<std::string>());
    ASSERT_TRUE(p.has_value()) << info.dump();
    EXPECT_EQ(p->batch, batch);
    EXPECT_EQ(p->task, task);
    EXPECT_EQ(p->name, name);
    // A download reads it in place, with the bytes recorded.
    const std::string back = c.dir().File("back-" + std::to_string(task) + "-" + name);
    ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(task) + "/artifacts/" + name, back).ok());
    Result<FileDigest> d = Sha256File(back);
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d->sha256, info["sha256"]);
    EXPECT_EQ(Sha256File(root + "/" + info["path"].get<std::string>())->sha256, d->sha256);
  }
  // One attempt directory per task, nothing half-written.
  const SharedRootFiles in_root = SharedRootContents(root);
  EXPECT_EQ(in_root.parts, 0);
  EXPECT_EQ(in_root.attempts.size(), 6u);  // 4 matches, 2 extractions
  for (const auto& [task, attempts] : in_root.attempts) {
    EXPECT_EQ(attempts.size(), 1u) << task;
  }
  client::ApiClient api = c.Api();
  auto metrics = api.Raw("GET", "/metrics");
  ASSERT_TRUE(metrics.ok()) << metrics.status().ToString();
  EXPECT_THAT(metrics->body, HasSubstr("kickoff_shared_artifacts_recorded_total " +
                                       std::to_string(stored.size())));
  EXPECT_THAT(metrics->body,
              HasSubstr("kickoff_shared_artifacts_verified_total{result=\"mismatch\"} 0"));
}

TEST(SharedRootE2eTest, AWorkerThatDoesNotSeeKickoffdsRootRefusesToStart) {
  TempDir shared;
  Cluster c(10, {}, "127.0.0.1", {"--artifact-root", shared.File("root")});
  // A directory kickoffd never started with.
  Subprocess& stray = c.StartWorker("stray", 1, "", {"--artifact-root", shared.File("elsewhere")});
  std::optional<ExitStatus> st = stray.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 2);
  EXPECT_THAT(ReadFile(c.dir().File("stray.err")), HasSubstr(".kickoff-root does not exist"));
  // Another root, with an id of its own: not kickoffd's.
  ASSERT_TRUE(artifact_root::OpenOrCreate(shared.File("other")).ok());
  Subprocess& other = c.StartWorker("other", 1, "", {"--artifact-root", shared.File("other")});
  st = other.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 2);
  EXPECT_THAT(ReadFile(c.dir().File("other.err")), HasSubstr("they are not the same directory"));
}

}  // namespace
}  // namespace kickoff::testing
