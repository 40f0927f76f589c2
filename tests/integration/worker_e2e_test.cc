// kickoffd and kickoff-worker processes together on loopback: a batch from
// submission to the last result, and a worker SIGKILLed in the middle of a match.
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include <unistd.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "analysis/dataset_writer.h"
#include "analysis/line_reader.h"
#include "cli/api_commands.h"
#include "client/api_client.h"
#include "tests/support/cluster.h"
#include "trainer/predict.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using ::testing::HasSubstr;
using nlohmann::json;
using namespace std::chrono_literals;


TEST(WorkerE2eTest, TwentyMatchesOnTwoWorkersOfTwoSlots) {
  Cluster c(10);
  const int64_t batch = c.Submit(5, 5);  // 2 pairings x 5 rounds x 2 sides, 100-cycle matches
  c.StartWorker("w1", 2);
  c.StartWorker("w2", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 180s)) << c.Show(batch).dump();
  json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 20u);
  struct Span {
    int port;
    int64_t start, end;
  };
  std::vector<Span> spans;
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["outcome"], "completed") << m.dump();
    EXPECT_EQ(m["attempts"], 1) << m.dump();
    ASSERT_TRUE(m.contains("port"));
    spans.push_back({m["port"].get<int>(), m["timings"]["started_at_ms"].get<int64_t>(),
                     m["timings"]["ended_at_ms"].get<int64_t>()});
  }
  // No two matches that overlapped in time shared a port.
  for (size_t i = 0; i < spans.size(); ++i) {
    for (size_t j = i + 1; j < spans.size(); ++j) {
      bool overlap = spans[i].start < spans[j].end && spans[j].start < spans[i].end;
      EXPECT_FALSE(overlap && spans[i].port == spans[j].port) << "port " << spans[i].port;
    }
  }
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(WorkerE2eTest, SigkilledWorkerTakesItsMatchWithItAndAnotherFinishesIt) {
  Cluster c(3);
  const int64_t batch = c.Submit(1, 300);  // 4 full-length matches
  Subprocess& victim = c.StartWorker("victim", 1);
  ASSERT_TRUE(WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/victim")) >= 3; }, 20s));
  std::this_thread::sleep_for(500ms);  // in the middle of the match
  victim.Signal(SIGKILL);
  ASSERT_TRUE(victim.Wait(5s).has_value());
  EXPECT_TRUE(WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/victim")) == 0; }, 5s))
      << "a process of the killed worker's match survived";
  c.StartWorker("rescuer", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  json results = c.Results(batch);
  ASSERT_EQ(results["matches"].size(), 4u);
  int retried = 0;
  for (const json& m : results["matches"]) {
    EXPECT_EQ(m["outcome"], "completed") << m.dump();
    retried += m["attempts"].get<int>() == 2 ? 1 : 0;
  }
  EXPECT_EQ(retried, 1);  // exactly the match that was running, once more
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work")), 0);
}

TEST(WorkerE2eTest, FirstSigtermDrainsSecondCancelsAndReleases) {
  Cluster c(30);
  const int64_t batch = c.Submit(1, 300);  // 4 full-length matches
  Subprocess& w = c.StartWorker("drain", 1);
  ASSERT_TRUE(WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/drain")) >= 3; }, 20s));
  w.Signal(SIGTERM);
  // The running match finishes, then the worker leaves without leasing more.
  auto st = w.Wait(60s);
  ASSERT_TRUE(st.has_value());
  EXPECT_TRUE(st->exited);
  EXPECT_EQ(st->code, 0);
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["done"], 1) << show.dump();
  EXPECT_EQ(show["tasks"]["match"]["queued"], 3);

  Subprocess& w2 = c.StartWorker("cancel", 1);
  ASSERT_TRUE(WaitFor([&] { return c.MatchProcessesUnder(c.dir().File("work/cancel")) >= 3; }, 20s));
  w2.Signal(SIGTERM);
  std::this_thread::sleep_for(200ms);
  w2.Signal(SIGTERM);
  st = w2.Wait(30s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_EQ(c.MatchProcessesUnder(c.dir().File("work/cancel")), 0);
  // The lease went back at once (no waiting for it to expire) without spending an attempt.
  show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["leased"], 0) << show.dump();
  EXPECT_EQ(show["tasks"]["match"]["queued"], 3);
  const json results = c.Results(batch);
  for (const json& m : results["matches"]) {
    if (m["state"] == "queued") {
      EXPECT_EQ(m["attempts"], 0) << m.dump();
    }
  }
}


TEST(WorkerE2eTest, ReleaseOnTermGivesTheLeaseBackWhenTheMatchGetsTheSameSignal) {
  // As under Slurm's scancel: SIGTERM reaches the worker and every process
  // of its match at once.
  Cluster c(60);
  const int64_t batch = c.Submit(1, 300, json::object(), 1);  // 2 full-length matches
  Subprocess& w = c.StartWorker("slurmish", 1, "", {"--release-on-term"});
  const std::string dir = c.dir().File("work/slurmish");
  ASSERT_TRUE(WaitFor([&] { return Cluster::MatchProcessesUnder(dir) >= 3; }, 20s));
  std::this_thread::sleep_for(500ms);  // kicked off
  for (pid_t p : Cluster::MatchPidsUnder(dir)) {
    ::kill(p, SIGTERM);
  }
  w.Signal(SIGTERM);
  auto st = w.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0);
  EXPECT_EQ(Cluster::MatchProcessesUnder(dir), 0);
  // Given back at once (the lease has 60 s), no attempt spent, no failure recorded.
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["leased"], 0) << show.dump();
  EXPECT_EQ(show["tasks"]["match"]["queued"], 2) << show.dump();
  for (const json& m : c.Results(batch)["matches"]) {
    EXPECT_EQ(m["attempts"], 0) << m.dump();
  }
  EXPECT_THAT(ReadFile(c.dir().File("slurmish.err")) + ReadFile(c.dir().File("slurmish.out")),
              HasSubstr("lease given back"));
}

TEST(WorkerE2eTest, AWorkerShortOfDiskLeasesNothingUntilThereIsRoom) {
  Cluster c(30);
  const int64_t batch = c.Submit(1, 50, json::object(), 1);  // 2 short matches
  // More free space than any disk has: it must not take a task.
  Subprocess& w = c.StartWorker("full", 1, "", {"--min-free-mb", "1000000000"});
  auto log = [&] { return ReadFile(c.dir().File("full.out")) + ReadFile(c.dir().File("full.err")); };
  ASSERT_TRUE(WaitFor([&] { return log().find("leasing nothing") != std::string::npos; }, 10s)) << log();
  EXPECT_THAT(log(), HasSubstr("--min-free-mb"));
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(c.Show(batch)["tasks"]["match"]["queued"], 2);
  w.Signal(SIGTERM);
  ASSERT_TRUE(w.Wait(10s).has_value());
  c.StartWorker("roomy", 1);
  ASSERT_TRUE(c.WaitFinished(batch, 60s)) << c.Show(batch).dump();
}

TEST(WorkerE2eTest, ExtractTasksTurnFinishedMatchesIntoShards) {
  Cluster c(10);
  // Cyrus2017 and Cyrus2018 v Helios2017, one round each way: 4 matches of
  // 300 cycles, two of them with Cyrus2017.
  const int64_t batch =
      c.Submit(1, 150, {{"extract", {{"teams", {"Cyrus2017"}}, {"levels", {"low", "high"}}}}});
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 120s)) << c.Show(batch).dump();
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["extract"]["done"], 2) << show.dump() << ReadFile(c.dir().File("w1.err")) << ReadFile(c.dir().File("w1.out"));
  json ds = c.Get("/v1/datasets?batch=" + std::to_string(batch) + "&shards=1");
  // Only the matches Cyrus2017 plays are extracted, at both levels.
  ASSERT_EQ(ds["datasets"].size(), 2u) << ds.dump();
  for (const json& d : ds["datasets"]) {
    EXPECT_EQ(d["team"], "Cyrus2017");
    EXPECT_EQ(d["shards"], 2);
    EXPECT_GT(d["samples"].get<int64_t>(), 0);
  }
  EXPECT_EQ(ds["datasets"][0]["samples"], ds["datasets"][1]["samples"]);  // low and high: the same passes
  ASSERT_EQ(ds["shards"].size(), 4u);
  // kickoff datasets prints the same.
  Subprocess cli({BinaryPath("kickoff"), "datasets", "--batch", std::to_string(batch), "--coordinator", c.url(),
                  "--token-file", c.dir().File("data/token")},
                 "", c.dir().File("datasets.out"), c.dir().File("datasets.err"));
  auto st = cli.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0) << ReadFile(c.dir().File("datasets.err"));
  const std::string printed = ReadFile(c.dir().File("datasets.out"));
  EXPECT_THAT(printed, ::testing::StartsWith("team "));
  EXPECT_THAT(printed, HasSubstr("Cyrus2017            low   " ));
  EXPECT_THAT(printed, HasSubstr(std::to_string(ds["datasets"][0]["samples"].get<int64_t>()) + "       2  " +
                                     std::to_string(batch) + "\n"));
  // The stored shard holds what an offline extraction of the match's log gives.
  json results = c.Results(batch);
  for (const json& m : results["matches"]) {
    if (m["left"] != "Cyrus2017" && m["right"] != "Cyrus2017") {
      continue;
    }
    const std::string log = c.dir().File("m" + std::to_string(m["task"].get<int64_t>()) + ".rcg.gz");
    ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(m["task"].get<int64_t>()) + "/artifacts/game.rcg.gz", log).ok());
    analysis::ExtractOptions o;
    o.teams = {"CYRUS2017"};
    o.levels = {FeatureLevel::kLow};
    o.out_dir = c.dir().File("offline");
    auto offline = analysis::ExtractLog(log, o);
    ASSERT_TRUE(offline.ok()) << offline.status().ToString();
    char id[32];
    std::snprintf(id, sizeof id, "b%lld-m%05d-", static_cast<long long>(batch), m["index"].get<int>());
    bool found = false;
    for (const json& sh : ds["shards"]) {
      const std::string name = sh["artifact"];
      if (sh["level"] != "low" || !name.starts_with(id)) {
        continue;
      }
      found = true;
      EXPECT_EQ(sh["samples"], offline->shards[0].samples) << name;
      const std::string got = c.dir().File(name);
      ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(sh["task"].get<int64_t>()) + "/artifacts/" + name, got).ok());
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
    spec["matchups"].push_back({{"left", "Helios2017"}, {"right", other}, {"rounds", 6}, {"swap_sides", true}});
  }
  const int64_t batch = c.SubmitSpec(spec);
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 900s)) << c.Show(batch).dump();
  json show = c.Show(batch);
  EXPECT_EQ(show["tasks"]["match"]["done"], 48);
  EXPECT_EQ(show["tasks"]["extract"]["done"], 48);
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
  std::printf("high level: test top-1 %.3f top-2 %.3f; nearest team-mate %.3f %.3f; most frequent %.3f %.3f\n", top1,
              top2, base["nearest_teammate"]["top1"].get<double>(), base["nearest_teammate"]["top2"].get<double>(),
              base["most_frequent"]["top1"].get<double>(), base["most_frequent"]["top2"].get<double>());
  EXPECT_GE(top1, base["nearest_teammate"]["top1"].get<double>() + 0.05) << mt.dump();
  EXPECT_GE(top1, base["most_frequent"]["top1"].get<double>() + 0.2) << mt.dump();
  EXPECT_GE(top2, base["most_frequent"]["top2"].get<double>() + 0.2) << mt.dump();
  // The model file loads in the standalone header.
  const std::string model = c.dir().File("helios.high.model");
  ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(high["task"].get<int64_t>()) + "/artifacts/" +
                             high["artifact"].get<std::string>(),
                         model)
                  .ok());
  kickoff_predict::Model loaded;
  std::string error;
  ASSERT_TRUE(loaded.Load(model, &error)) << error;
  EXPECT_EQ(loaded.inputs(), 385);
  EXPECT_EQ(loaded.level(), "high");
  // kickoff report table2 prints it.
  Subprocess cli({BinaryPath("kickoff"), "report", "table2", "--batch", std::to_string(batch), "--coordinator",
                  c.url(), "--token-file", c.dir().File("data/token")},
                 "", c.dir().File("table2.out"), c.dir().File("table2.err"));
  auto st = cli.Wait(20s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->code, 0) << ReadFile(c.dir().File("table2.err"));
  char cell[64];
  std::snprintf(cell, sizeof cell, "%.3f / %.3f (%lld)", top1, top2, static_cast<long long>(high["samples"].get<int64_t>()));
  EXPECT_THAT(ReadFile(c.dir().File("table2.out")), HasSubstr(cell));
}

}  // namespace
}  // namespace kickoff::testing

namespace kickoff::testing {
namespace {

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
        {{"left", "Cyrus2018"}, {"right", "Helios2017"}, {"rounds", 1}, {"swap_sides", true},
         {"models", {{"Cyrus2018", {{"team", "Helios2017"}, {"level", "high"}}}}}},
        {{"left", "Cyrus2017"}, {"right", "Helios2017"}, {"rounds", 1}, {"after_training", true}}}},
      {"report", {{"kind", "table3"}, {"baseline", "Cyrus2017"}, {"candidate", "Cyrus2018"}}},
      {"extract", {{"teams", {"Helios2017"}}, {"levels", {"high"}}}},
      {"train", {{"teams", {"Helios2017"}}, {"levels", {"high"}}, {"hidden", {16}}, {"epochs", 5}}}};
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
    const std::string err = c.dir().File("cyrus-" + std::to_string(m["index"].get<int>()) + ".stderr");
    ASSERT_TRUE(c.Download("/v1/tasks/" + std::to_string(m["task"].get<int64_t>()) + "/artifacts/" + side + ".stderr",
                           err)
                    .ok());
    EXPECT_THAT(ReadFile(err), HasSubstr("cyrus2018 marks with the high model of Helios2017"));
    ++with_model;
  }
  EXPECT_EQ(with_model, 2);
  // Table 3 of such a batch counts the matches after training only.
  Subprocess cli({BinaryPath("kickoff"), "report", "table3", "--batch", std::to_string(batch), "--coordinator",
                  c.url(), "--token-file", c.dir().File("data/token")},
                 "", c.dir().File("t3.out"), c.dir().File("t3.err"));
  ASSERT_TRUE(cli.Wait(20s).has_value());
  const std::string t3 = ReadFile(c.dir().File("t3.out"));
  EXPECT_THAT(t3, HasSubstr("(mini-experiment) after training"));
  EXPECT_THAT(t3, ::testing::ContainsRegex("Helios2017 +[0-9.]+ – [0-9.]+ \\(n=1\\) +[0-9.]+ – [0-9.]+ \\(n=2\\)"));
}

}  // namespace
}  // namespace kickoff::testing
