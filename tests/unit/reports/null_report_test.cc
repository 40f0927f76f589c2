#include "reports/null_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/match_spec.h"

namespace kickoff::reports {
namespace {

using ::testing::HasSubstr;

BatchSpec TwinSpec(int64_t rounds) {
  BatchSpec spec;
  spec.name = "aa";
  spec.seed = 7;
  spec.null_test = true;
  MatchupSpec m;
  m.left = "A";
  m.right = "A.twin";
  m.rounds = rounds;
  m.swap_sides = true;
  spec.matchups.push_back(m);
  return spec;
}

// The results of the spec's matches in order, the first-listed team A
// scoring `a_goals(round, a_left)` and its twin 1 each match.
msg::BatchResults ResultsOf(const BatchSpec& spec, int (*a_goals)(int64_t, bool)) {
  msg::BatchResults r;
  for (const MatchSpec& m : ExpandBatch(spec)) {
    msg::MatchRow row;
    row.index = m.index;
    row.state = "done";
    row.left = m.left;
    row.right = m.right;
    row.outcome = "completed";
    const int a = a_goals(m.round, !m.swapped);
    row.left_score = m.swapped ? 1 : a;
    row.right_score = m.swapped ? a : 1;
    r.matches.push_back(row);
  }
  return r;
}

msg::BatchStatus Finished() {
  msg::BatchStatus b;
  b.id = 3;
  b.name = "aa";
  b.state = "finished";
  return b;
}

TEST(NullReportTest, PairsAreTheRoundsOfTheSpecWithBothMatchesCompleted) {
  const BatchSpec spec = TwinSpec(12);
  // A wins on the left, draws on the right: 0.75 of each pair's points.
  msg::BatchResults results = ResultsOf(spec, [](int64_t, bool left) { return left ? 2 : 1; });
  results.matches[0].outcome = "invalid";  // its pair is left out, its twin match too
  results.matches[5].state = "not_needed";
  results.matches[5].outcome.reset();
  results.matches[5].left_score.reset();
  const NullTestResult r = NullTestOfBatch(spec, results);
  ASSERT_EQ(r.matchups.size(), 1u);
  EXPECT_EQ(r.all.pairs, 10);
  EXPECT_EQ(r.left_out, 2);  // the completed halves of the two broken pairs
  EXPECT_EQ(r.all.wins, 10);
  EXPECT_EQ(r.all.draws, 10);
  EXPECT_EQ(r.all.losses, 0);
  EXPECT_NEAR(r.all.first.mean, 0.75, 1e-12);
  EXPECT_NEAR(r.all.left.mean, 0.75, 1e-12);  // A won each time it was on the left
  EXPECT_EQ(ExitCodeOfNullTest(Finished(), r), kExitBiased);
  EXPECT_EQ(NullVerdictLine(Finished(), r),
            "biased at the 99% level: the first-listed team's points 75.0% [75.0, 75.0] and the "
            "left side's points 75.0% [75.0, 75.0] leave out 50%");
}

TEST(NullReportTest, AFairBatchExitsZeroAndSaysSo) {
  const BatchSpec spec = TwinSpec(12);
  // The left side wins in even rounds, the right side in odd ones.
  const msg::BatchResults results =
      ResultsOf(spec, [](int64_t round, bool left) { return (round % 2 == 0) == left ? 2 : 0; });
  const NullTestResult r = NullTestOfBatch(spec, results);
  EXPECT_EQ(r.all.pairs, 12);
  EXPECT_EQ(ExitCodeOfNullTest(Finished(), r), 0);
  const std::string text = Render(NullReport(Finished(), r), Format::kText);
  EXPECT_THAT(text, HasSubstr("Null test of batch 3 (aa)"));
  EXPECT_THAT(text,
              HasSubstr("A vs A.twin   12      24        12-0-12   50.0% [50.0, 50.0]          "
                        "50.0% [11.2, 88.8]       +0.0 [-2.8, +2.8]   -1.00 (0.00)"));
  EXPECT_THAT(text, HasSubstr("verdict: no bias at the 99% level (first-listed 50.0% [50.0, "
                              "50.0], left side 50.0% [11.2, 88.8])"));
  const std::string csv = Render(NullReport(Finished(), r), Format::kCsv);
  EXPECT_THAT(csv, HasSubstr("first,second,pairs,matches,wins,draws,losses,ll,ld,dd_wl,wd,ww,"));
  EXPECT_THAT(csv, HasSubstr("A,A.twin,12,24,12,0,12,0,0,12,0,0,0.5,0.5,0.5,0.5,"));
}

TEST(NullReportTest, TooFewPairsOrARunningBatchGiveNoVerdict) {
  const BatchSpec spec = TwinSpec(9);
  const NullTestResult r = NullTestOfBatch(spec, ResultsOf(spec, [](int64_t, bool) { return 1; }));
  EXPECT_EQ(ExitCodeOfNullTest(Finished(), r), kExitNoVerdict);
  EXPECT_EQ(NullVerdictLine(Finished(), r), "no verdict: 9 complete pairs, a null test needs 10");
  const BatchSpec more = TwinSpec(12);
  const NullTestResult all_draws =
      NullTestOfBatch(more, ResultsOf(more, [](int64_t, bool) { return 1; }));
  msg::BatchStatus running = Finished();
  running.state = "running";
  EXPECT_EQ(ExitCodeOfNullTest(Finished(), all_draws), 0);
  EXPECT_EQ(ExitCodeOfNullTest(running, all_draws), kExitNoVerdict);
  EXPECT_THAT(NullVerdictLine(running, all_draws),
              HasSubstr("no verdict yet: the batch is still running (so far 12 complete pairs;"));
}

TEST(NullReportTest, SeveralMatchupsGetARowOverAll) {
  BatchSpec spec = TwinSpec(10);
  MatchupSpec b = spec.matchups[0];
  b.left = "B";
  b.right = "B.twin";
  spec.matchups.push_back(b);
  const NullTestResult r = NullTestOfBatch(spec, ResultsOf(spec, [](int64_t, bool) { return 1; }));
  ASSERT_EQ(r.matchups.size(), 2u);
  EXPECT_EQ(r.matchups[1].first, "B");
  EXPECT_EQ(r.matchups[0].figures.pairs, 10);
  EXPECT_EQ(r.matchups[1].figures.pairs, 10);
  EXPECT_EQ(r.all.pairs, 20);
  const std::string text = Render(NullReport(Finished(), r), Format::kText);
  EXPECT_THAT(text, HasSubstr("\nall "));
}

}  // namespace
}  // namespace kickoff::reports
