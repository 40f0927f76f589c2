// The pipeline on kickoffd and kickoff-worker processes on loopback: finished
// matches extracted into shards, a network retrained on them, and matches
// after training that play with the fresh model.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "analysis/dataset_writer.h"
#include "analysis/line_reader.h"
#include "analysis/match_summary.h"
#include "cli/api_commands.h"
#include "client/api_client.h"
#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"
#include "trainer/predict.h"
#include "worker/port_allocator.h"
#include "worker/process.h"
#include "worker/worker_loop.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// Only the matches Cyrus2017 plays are extracted (two), at both levels, in
// both samplings (pass first, then possession).
void ExpectBothSamplingsAtBothLevels(const json& ds) {
  ASSERT_EQ(ds["datasets"].size(), 4u) << ds.dump();
  for (const json& d : ds["datasets"]) {
    EXPECT_EQ(d["team"], "Cyrus2017");
    EXPECT_EQ(d["shards"], 2);
    EXPECT_GT(d["samples"].get<int64_t>(), 0);
  }
  EXPECT_EQ(ds["datasets"][0]["sampling"], "pass");
  EXPECT_EQ(ds["datasets"][2]["sampling"], "possession");
  EXPECT_EQ(ds["datasets"][0]["samples"],
            ds["datasets"][1]["samples"]);  // low and high: the same passes
  EXPECT_EQ(ds["datasets"][2]["samples"], ds["datasets"][3]["samples"]);
  ASSERT_EQ(ds["shards"].size(), 8u);
  for (const json& sh : ds["shards"]) {
    EXPECT_EQ(sh["artifact"].get<std::string>().find(".possession.") != std::string::npos,
              sh["sampling"] == "possession")
        << sh.dump();
  }
}

TEST(WorkerE2eTest, ExtractTasksTurnFinishedMatchesIntoShards) {
  Cluster c(10);
  // Cyrus2017 and Cyrus2018 v Helios2017, one round each way: 4 matches of
  // 300 cycles, two of them with Cyrus2017; both samplings.
  const int64_t batch = c.Submit(1, 150,
                                 {{"extract",
                                   {{"teams", {"Cyrus2017"}},
                                    {"levels", {"low", "high"}},
                                    {"sampling", {"pass", "possession"}}}}});
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["extract"]["done"], 2)
      << show.dump() << ReadFile(c.dir().File("w1.err")) << ReadFile(c.dir().File("w1.out"));
  json ds = c.Get("/v1/datasets?batch=" + std::to_string(batch) + "&shards=1");
  ASSERT_NO_FATAL_FAILURE(ExpectBothSamplingsAtBothLevels(ds));
  // kickoff datasets prints the same.
  Subprocess cli({BinaryPath("kickoff"), "datasets", "--batch", std::to_string(batch),
                  "--coordinator", c.url(), "--token-file", c.dir().File("data/token")},
                 "", c.dir().File("datasets.out"), c.dir().File("datasets.err"));
  auto st = cli.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0) << ReadFile(c.dir().File("datasets.err"));
  const std::string printed = ReadFile(c.dir().File("datasets.out"));
  EXPECT_THAT(printed, ::testing::StartsWith("team "));
  EXPECT_THAT(printed,
              ::testing::ContainsRegex("Cyrus2017 +pass +low +" +
                                       std::to_string(ds["datasets"][0]["samples"].get<int64_t>()) +
                                       " +2 +" + std::to_string(batch) + "\n"));
  // The stored shard holds what an offline extraction of the match's log gives.
  json results = c.Results(batch);
  for (const json& m : results["matches"]) {
    if (m["left"] != "Cyrus2017" && m["right"] != "Cyrus2017") {
      continue;
    }
    const std::string log =
        c.dir().File("m" + std::to_string(m["task"].get<int64_t>()) + ".rcg.gz");
    ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(m["task"].get<int64_t>()) +
                               "/artifacts/game.rcg.gz",
                           log)
                    .ok());
    analysis::ExtractOptions o;
    o.teams = {"CYRUS2017"};
    o.levels = {FeatureLevel::kLow};
    o.out_dir = c.dir().File("offline");
    auto offline = analysis::ExtractLog(log, o);
    ASSERT_TRUE(offline.ok()) << offline.status().ToString();
    char id[32];
    std::snprintf(id, sizeof id, "b%lld-m%05d-", static_cast<long long>(batch),
                  m["index"].get<int>());
    bool found = false;
    for (const json& sh : ds["shards"]) {
      const std::string name = sh["artifact"];
      if (sh["level"] != "low" || sh["sampling"] != "pass" || !name.starts_with(id)) {
        continue;
      }
      found = true;
      EXPECT_EQ(sh["samples"], offline->shards[0].samples) << name;
      const std::string got = c.dir().File(name);
      ASSERT_TRUE(
          c.Download(
               "/v1/tasks/" + std::to_string(sh["task"].get<int64_t>()) + "/artifacts/" + name, got)
              .ok());
      auto lines = analysis::LineReader::Open(got);
      ASSERT_TRUE(lines.ok());
      std::string header;
      bool complete;
      ASSERT_TRUE((*lines)->Next(&header, &complete));
      EXPECT_EQ(header, analysis::ShardHeader(FeatureLevel::kLow));
    }
    EXPECT_TRUE(found) << m.dump();
  }
}

// The whole study on minisim with fixed seeds: 48 matches of Helios2017,
// extraction, training; the high-level model beats both simple baselines on
// held-out matches (top-1 0.520 against 0.446 for the nearest team-mate and
// 0.160 for the most frequent receiver when this was written; the run is
// deterministic, and the test asks for margins of 0.05 and 0.2).
TEST(WorkerE2eTest, RetrainingOnAMinisimDatasetBeatsTheBaselines) {
  Cluster c(30);
  json spec = {{"name", "retrain-helios2017"},
               {"server", {{"profile", "minisim"}}},
               {"seed", 2017},
               {"matchups", json::array()},
               {"extract", {{"teams", {"Helios2017"}}, {"levels", {"low", "high"}}}},
               {"train", {{"teams", {"Helios2017"}}, {"levels", {"low", "high"}}, {"seed", 1}}}};
  for (const char* other : {"Gliders2016", "Oxsy2017", "Cyrus2017", "Cyrus2018"}) {
    spec["matchups"].push_back(
        {{"left", "Helios2017"}, {"right", other}, {"rounds", 6}, {"swap_sides", true}});
  }
  const int64_t batch = c.SubmitSpec(spec);
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 900s)) << c.Show(batch).dump();
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["done"], 48);
  if (show["tasks"]["extract"]["done"] != 48) {
    // Each match that did not complete gives no dataset: say which and why.
    for (const json& m : c.Results(batch)["matches"]) {
      if (m.value("outcome", "") != "completed") {
        ADD_FAILURE() << "match " << m.value("index", -1) << ": " << m.dump();
      }
    }
  }
  EXPECT_EQ(show["tasks"]["extract"]["done"], 48) << show.dump();
  ASSERT_EQ(show["tasks"]["train"]["done"], 2) << ReadFile(c.dir().File("w1.out"));
  json models = c.Get("/v1/models?batch=" + std::to_string(batch) + "&curves=1");
  ASSERT_EQ(models["models"].size(), 2u) << models.dump();
  json high;
  for (const json& m : models["models"]) {
    EXPECT_EQ(m["team"], "Helios2017");
    EXPECT_GT(m["samples"].get<int64_t>(), 4000);
    EXPECT_EQ(m["metrics"]["split"]["test"]["matches"], 7);  // 48 x 0.15, whole matches
    EXPECT_FALSE(m["metrics"]["curve"].empty());
    if (m["level"] == "high") {
      high = m;
    }
  }
  ASSERT_FALSE(high.is_null());
  const json& mt = high["metrics"];
  const double top1 = mt["top1"], top2 = mt["top2"];
  const json& base = mt["baselines"];
  std::printf(
      "high level: test top-1 %.3f top-2 %.3f; nearest team-mate %.3f %.3f; most frequent %.3f "
      "%.3f\n",
      top1, top2, base["nearest_teammate"]["top1"].get<double>(),
      base["nearest_teammate"]["top2"].get<double>(), base["most_frequent"]["top1"].get<double>(),
      base["most_frequent"]["top2"].get<double>());
  EXPECT_GE(top1, base["nearest_teammate"]["top1"].get<double>() + 0.05) << mt.dump();
  EXPECT_GE(top1, base["most_frequent"]["top1"].get<double>() + 0.2) << mt.dump();
  EXPECT_GE(top2, base["most_frequent"]["top2"].get<double>() + 0.2) << mt.dump();
  // The model file loads in the standalone header.
  const std::string model = c.dir().File("helios.high.model");
  ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(high["task"].get<int64_t>()) +
                             "/artifacts/" + high["artifact"].get<std::string>(),
                         model)
                  .ok());
  kickoff_predict::Model loaded;
  std::string error;
  ASSERT_TRUE(loaded.Load(model, &error)) << error;
  EXPECT_EQ(loaded.inputs(), 385);
  EXPECT_EQ(loaded.level(), "high");
  // kickoff report table2 prints it.
  Subprocess cli({BinaryPath("kickoff"), "report", "table2", "--batch", std::to_string(batch),
                  "--coordinator", c.url(), "--token-file", c.dir().File("data/token")},
                 "", c.dir().File("table2.out"), c.dir().File("table2.err"));
  auto st = cli.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0) << ReadFile(c.dir().File("table2.err"));
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.3f / %.3f", top1, top2);
  const std::string table = ReadFile(c.dir().File("table2.out"));
  EXPECT_THAT(table, HasSubstr(cell));
  EXPECT_THAT(table, ::testing::ContainsRegex("Helios2017 +pass +" +
                                              std::to_string(high["samples"].get<int64_t>()) +
                                              " \\([0-9.]+\\)"));
}

// The experiment in miniature: datasets, training, then matches in which
// Cyrus2018 plays with the fresh model of its opponent (model_argv).
TEST(WorkerE2eTest, MatchesAfterTrainingPlayWithTheFreshModel) {
  Cluster c(30);
  json spec = {
      {"name", "mini-experiment"},
      {"server", {{"profile", "minisim"}, {"options", {{"server::half_time", 300}}}}},
      {"seed", 9},
      {"matchups",
       {{{"left", "Helios2017"}, {"right", "Gliders2016"}, {"rounds", 2}, {"swap_sides", true}},
        {{"left", "Cyrus2018"},
         {"right", "Helios2017"},
         {"rounds", 1},
         {"swap_sides", true},
         {"models", {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "high"}}}}}},
        {{"left", "Cyrus2017"}, {"right", "Helios2017"}, {"rounds", 1}, {"after_training", true}}}},
      {"report", {{"kind", "table3"}, {"baseline", "Cyrus2017"}, {"candidate", "Cyrus2018"}}},
      {"extract", {{"teams", {"Helios2017"}}, {"levels", {"high"}}}},
      {"train",
       {{"teams", {"Helios2017"}}, {"levels", {"high"}}, {"hidden", {16}}, {"epochs", 5}}}};
  const int64_t batch = c.SubmitSpec(spec);
  EXPECT_EQ(c.Show(batch)["tasks"]["match"]["queued"], 4);  // the three after-training matches wait
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 300s)) << c.Show(batch).dump();
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["done"], 7) << show.dump();
  EXPECT_EQ(show["tasks"]["extract"]["done"], 4);  // not the matches after training
  EXPECT_EQ(show["tasks"]["train"]["done"], 1);
  json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 7u);
  int with_model = 0;
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["outcome"], "completed") << m.dump();
    if (m["left"] != "Cyrus2018" && m["right"] != "Cyrus2018") {
      continue;
    }
    EXPECT_GE(m["index"].get<int>(), 4);  // numbered after the first phase
    const std::string side = m["left"] == "Cyrus2018" ? "left" : "right";
    const std::string err =
        c.dir().File("cyrus-" + std::to_string(m["index"].get<int>()) + ".stderr");
    ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(m["task"].get<int64_t>()) + "/artifacts/" +
                               side + ".stderr",
                           err)
                    .ok());
    EXPECT_THAT(ReadFile(err), HasSubstr("cyrus2018 marks with the high model of Helios2017"));
    ++with_model;
  }
  EXPECT_EQ(with_model, 2);
  // Table 3 of such a batch counts the matches after training only.
  Subprocess cli({BinaryPath("kickoff"), "report", "table3", "--batch", std::to_string(batch),
                  "--coordinator", c.url(), "--token-file", c.dir().File("data/token")},
                 "", c.dir().File("t3.out"), c.dir().File("t3.err"));
  ASSERT_TRUE(cli.Wait(20s).has_value());
  const std::string t3 = ReadFile(c.dir().File("t3.out"));
  EXPECT_THAT(t3, HasSubstr("(mini-experiment) after training"));
  EXPECT_THAT(t3, ::testing::ContainsRegex(
                      "Helios2017 +[0-9.]+ – [0-9.]+ \\(n=1\\) +[0-9.]+ – [0-9.]+ \\(n=2\\)"));
}

}  // namespace
}  // namespace kickoff::testing
