// Sequential tests end to end on minisim: kickoffd and a kickoff-worker on
// loopback play a head-to-head batch until its test decides. A clearly
// stronger candidate stops with H1 well before the maximum; two identical
// teams stop with H0 or play to the maximum; no queued match of a decided
// test is played after the decision; `kickoff report sprt` says so in its
// exit code. An A/A test (one program under two names, the shipped twins of
// configs/teams/minisim.json) at [0, 50] does not accept H1, and every match
// it played scored what sim/local/local_match.h plays from the match's seed:
// the pipeline plays the pure function of the seed that the null study
// (bench/null_bench.cc) measures.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sim/local/local_match.h"
#include "tests/support/cluster.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

json HeadToHead(const std::string& candidate, const std::string& baseline, int rounds, double elo1,
                int half_time = 300) {
  return {{"name", "sprt-" + candidate},
          {"server", {{"options", {{"server::half_time", half_time}}}}},
          {"matchups",
           {{{"left", candidate}, {"right", baseline}, {"rounds", rounds}, {"swap_sides", true}}}},
          {"sequential",
           {{"test", "head_to_head"},
            {"candidate", candidate},
            {"baseline", baseline},
            {"elo0", 0},
            {"elo1", elo1}}}};
}

// `kickoff report sprt BATCH`: its exit code and output.
std::pair<int, std::string> ReportSprt(Cluster& c, int64_t batch) {
  Subprocess cli({BinaryPath("kickoff"), "report", "sprt", std::to_string(batch), "--coordinator",
                  c.url(), "--token-file", c.token_file()},
                 "", c.dir().File("sprt.out"), c.dir().File("sprt.err"));
  const std::optional<ExitStatus> st = cli.Wait(30s);
  const int rc = st && st->exited ? st->code : -1;
  return {rc, ReadFile(c.dir().File("sprt.out")) + ReadFile(c.dir().File("sprt.err"))};
}

// The matches of the batch that were played (done), and those stopped.
std::pair<int64_t, int64_t> PlayedAndStopped(Cluster& c, int64_t batch) {
  int64_t played = 0, stopped = 0;
  const json results = c.Results(batch);
  EXPECT_TRUE(results.contains("matches")) << results.dump();
  for (const json& m : results["matches"]) {
    played += m["state"] == "done" ? 1 : 0;
    if (m["state"] == "not_needed") {
      ++stopped;
      EXPECT_TRUE(m.value("outcome", json()).is_null()) << m.dump();  // never played
    }
  }
  return {played, stopped};
}

TEST(SequentialE2eTest, AClearlyStrongerCandidateIsAcceptedWellBeforeTheMaximum) {
  Cluster c(10);
  // minisim's Helios2017 beats its Cyrus2017 most of the time (docs/reports.md).
  const int64_t batch = c.SubmitSpec(HeadToHead("Helios2017", "Cyrus2017", 30, 100));
  ASSERT_GT(batch, 0);
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 300s)) << c.Show(batch).dump();
  const json show = c.Show(batch);
  const json& test = show["sequential"];
  ASSERT_EQ(test["verdict"], "H1") << show.dump();
  const int64_t decided = test["decision_matches"].get<int64_t>();
  EXPECT_LE(decided, 30) << "a clear difference should be seen in half the planned 60 matches";
  EXPECT_GE(test["decision_llr"].get<double>(), test["upper"].get<double>());
  // Played: the decision's matches and those running when it was taken (2
  // slots), nothing queued after it.
  const auto [played, stopped] = PlayedAndStopped(c, batch);
  EXPECT_GE(played, decided);
  EXPECT_LE(played, decided + 2) << show.dump();
  EXPECT_EQ(played + stopped, 60);
  EXPECT_EQ(show["matches"]["not_needed"], stopped);

  const auto [rc, out] = ReportSprt(c, batch);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_THAT(out, HasSubstr("H1 accepted after " + std::to_string(decided) + " of 60 matches"));
  EXPECT_THAT(out, HasSubstr("pentanomial"));
}

TEST(SequentialE2eTest, IdenticalTeamsStopWithH0OrPlayToTheMaximum) {
  Cluster c(10);
  // Without models minisim's Cyrus2018 is Cyrus2017 (sim/README.md).
  const int64_t batch = c.SubmitSpec(HeadToHead("Cyrus2018", "Cyrus2017", 12, 200));
  ASSERT_GT(batch, 0);
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 300s)) << c.Show(batch).dump();
  const json show = c.Show(batch);
  const std::string verdict = show["sequential"]["verdict"];
  const auto [played, stopped] = PlayedAndStopped(c, batch);
  const auto [rc, out] = ReportSprt(c, batch);
  if (verdict == "H0") {
    const int64_t decided = show["sequential"]["decision_matches"].get<int64_t>();
    EXPECT_LE(played, decided + 2) << show.dump();
    EXPECT_EQ(played + stopped, 24);
    EXPECT_EQ(rc, 3) << out;
    EXPECT_THAT(out, HasSubstr("H0 accepted after " + std::to_string(decided) + " of 24"));
  } else {
    ASSERT_EQ(verdict, "inconclusive") << show.dump();
    EXPECT_EQ(played, 24);
    EXPECT_EQ(stopped, 0);
    EXPECT_EQ(rc, 4) << out;
    EXPECT_THAT(out, HasSubstr("inconclusive: no decision after 24 of 24 matches"));
  }
}

TEST(SequentialE2eTest, AnAaTestDoesNotAcceptH1AndPlaysTheSeedsPureFunction) {
  Cluster c(10);
  json spec = HeadToHead("Cyrus2017", "Cyrus2017.twin", 40, 50, 30);
  spec["seed"] = 41;
  // Every answer in time however loaded the machine (sim/README.md), so that
  // the processes play the seed's game.
  spec["server"]["options"]["server::kick_off_wait"] = 50;
  spec["server"]["options"]["minisim::synch_timeout_ms"] = 60000;
  const int64_t batch = c.SubmitSpec(spec);
  ASSERT_GT(batch, 0);
  c.StartWorker("w1", 2);
  ASSERT_TRUE(c.WaitFinished(batch, 400s)) << c.Show(batch).dump();
  const json show = c.Show(batch);
  const std::string verdict = show["sequential"]["verdict"];
  EXPECT_NE(verdict, "H1") << show.dump();
  const auto [rc, out] = ReportSprt(c, batch);
  EXPECT_EQ(rc, verdict == "H0" ? 3 : 4) << out;
  // Each played match against the same seeds played in one process.
  const sim::Style cyrus = *sim::FindStyle("cyrus2017");
  int compared = 0;
  const json results = c.Results(batch);
  for (const json& m : results["matches"]) {
    if (m["state"] != "done") {
      continue;
    }
    sim::LocalMatchConfig local;
    local.left = local.right = cyrus;
    local.server_seed = local.left_seed = local.right_seed = m["seed"].get<uint64_t>();
    local.world = sim::MinisimProfileWorld(30);
    const sim::LocalMatchResult r = sim::PlayLocalMatch(local);
    EXPECT_EQ(m["left_score"], r.score_l) << m.dump();
    EXPECT_EQ(m["right_score"], r.score_r) << m.dump();
    ++compared;
  }
  EXPECT_GE(compared, 10);
}

}  // namespace
}  // namespace kickoff::testing
