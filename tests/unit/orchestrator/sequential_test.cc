#include "orchestrator/sequential.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

namespace kickoff::orchestrator {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

BatchSpec Spec(const char* text) {
  Result<BatchSpec> spec = ParseBatchSpec(json::parse(text), "x.json");
  EXPECT_TRUE(spec.ok()) << spec.status().message();
  return *spec;
}

BatchSpec HeadToHead(bool swap) {
  json doc = json::parse(R"({
    "name": "h2h",
    "matchups": [{"left": "Cyrus2018", "right": "Cyrus2017", "rounds": 100, "swap_sides": true},
                 {"left": "Cyrus2018", "right": "Helios2017", "rounds": 3}],
    "sequential": {"test": "head_to_head", "candidate": "Cyrus2018", "baseline": "Cyrus2017",
                   "elo0": 0, "elo1": 100}
  })");
  doc["matchups"][0]["swap_sides"] = swap;
  return Spec(doc.dump().c_str());
}

BatchSpec CommonOpponents() {
  return Spec(R"({
    "name": "t3",
    "matchups": [{"left": "Cyrus2017", "right": "Helios2017", "rounds": 50, "swap_sides": true},
                 {"left": "Cyrus2018", "right": "Helios2017", "rounds": 50, "swap_sides": true}],
    "sequential": {"test": "common_opponents", "candidate": "Cyrus2018",
                   "baseline": "Cyrus2017", "goals0": 0, "goals1": 1}
  })");
}

// The match of a matchup's round, on the given side.
MatchSpec MatchOf(const BatchSpec& spec, int64_t matchup, int64_t round, bool swapped) {
  for (const MatchSpec& m : ExpandBatch(spec)) {
    if (m.matchup == matchup && m.round == round && m.swapped == swapped) {
      return m;
    }
  }
  ADD_FAILURE() << "no match " << matchup << "/" << round << "/" << swapped;
  return {};
}

// Adds a match with `own` goals for `team` and `opp` for the other side.
std::optional<SequentialDecision> AddScore(SequentialTracker& t, const MatchSpec& m,
                                           const std::string& team, int64_t own, int64_t opp) {
  return m.left == team ? t.Add(m, own, opp) : t.Add(m, opp, own);
}

TEST(SequentialTrackerTest, APairCountsOnceBothMatchesHaveCompleted) {
  const BatchSpec spec = HeadToHead(true);
  SequentialTracker t(spec);
  EXPECT_FALSE(AddScore(t, MatchOf(spec, 0, 0, true), "Cyrus2018", 2, 0));
  EXPECT_EQ(t.Status().units, 0);
  // Round 1 completes first: units count in the order they complete.
  EXPECT_FALSE(AddScore(t, MatchOf(spec, 0, 1, false), "Cyrus2018", 1, 1));
  EXPECT_FALSE(AddScore(t, MatchOf(spec, 0, 1, true), "Cyrus2018", 0, 3));
  SequentialStatus s = t.Status();
  EXPECT_EQ(s.units, 1);
  EXPECT_EQ(s.matches_counted, 2);
  EXPECT_EQ(s.counts, (analysis::ScoreCounts{0, 1, 0, 0, 0}));  // a draw and a loss: LD
  EXPECT_FALSE(AddScore(t, MatchOf(spec, 0, 0, false), "Cyrus2018", 1, 0));
  s = t.Status();
  EXPECT_EQ(s.units, 2);
  EXPECT_EQ(s.counts, (analysis::ScoreCounts{0, 1, 0, 0, 1}));  // and two wins: WW
  EXPECT_EQ(s.wins, 2);
  EXPECT_EQ(s.draws, 1);
  EXPECT_EQ(s.losses, 1);
  EXPECT_EQ(s.units_planned, 100);
  EXPECT_EQ(s.matches_planned, 200);
  EXPECT_NEAR(s.bounds.upper, 2.944, 0.001);
}

TEST(SequentialTrackerTest, AMatchTwiceOrOutsideTheTestChangesNothing) {
  const BatchSpec spec = HeadToHead(true);
  SequentialTracker t(spec);
  const MatchSpec m = MatchOf(spec, 0, 0, false);
  AddScore(t, m, "Cyrus2018", 1, 0);
  AddScore(t, m, "Cyrus2018", 0, 5);                           // the same match again
  AddScore(t, MatchOf(spec, 1, 0, false), "Cyrus2018", 0, 5);  // against Helios2017
  AddScore(t, MatchOf(spec, 0, 0, true), "Cyrus2018", 1, 0);
  EXPECT_EQ(t.Status().counts, (analysis::ScoreCounts{0, 0, 0, 0, 1}));
  EXPECT_EQ(t.Status().units, 1);
}

TEST(SequentialTrackerTest, AClearlyStrongerCandidateIsAcceptedOnceAndTheDecisionStays) {
  const BatchSpec spec = HeadToHead(true);
  SequentialTracker t(spec);
  std::optional<SequentialDecision> decision;
  int64_t round = 0;
  for (; round < 100 && !decision; ++round) {
    // Mostly won pairs, some split.
    const bool split = round % 4 == 3;
    AddScore(t, MatchOf(spec, 0, round, false), "Cyrus2018", 2, 0);
    decision = AddScore(t, MatchOf(spec, 0, round, true), "Cyrus2018", split ? 0 : 3, 1);
  }
  ASSERT_TRUE(decision.has_value());
  EXPECT_EQ(decision->verdict, analysis::Verdict::kH1);
  EXPECT_GE(decision->llr, decision->bounds.upper);
  EXPECT_EQ(decision->units, round);
  EXPECT_EQ(decision->matches, 2 * round);
  EXPECT_LT(round, 40);
  // Units after the decision count in the status, not in the decision.
  AddScore(t, MatchOf(spec, 0, round, false), "Cyrus2018", 0, 4);
  EXPECT_FALSE(AddScore(t, MatchOf(spec, 0, round, true), "Cyrus2018", 0, 4));
  const SequentialStatus s = t.Status();
  EXPECT_EQ(s.units, round + 1);
  ASSERT_TRUE(s.decision.has_value());
  EXPECT_EQ(s.decision->units, round);
  EXPECT_EQ(s.decision->llr, decision->llr);
  // The LLR after each unit: the decision's where it was taken, the last
  // one now; the dashboard plots it against the bounds.
  ASSERT_EQ(s.llr_path.size(), static_cast<size_t>(round + 1));
  EXPECT_EQ(s.llr_path[static_cast<size_t>(round - 1)], decision->llr);
  EXPECT_EQ(s.llr_path.back(), s.llr);
  EXPECT_LT(s.llr_path[0], decision->llr);
}

TEST(SequentialTrackerTest, EqualTeamsAreRejected) {
  const BatchSpec spec = HeadToHead(false);  // single matches: the trinomial model
  SequentialTracker t(spec);
  std::optional<SequentialDecision> decision;
  int64_t round = 0;
  for (; round < 100 && !decision; ++round) {
    const int64_t r = round % 3;  // win, draw, loss in turn
    decision =
        AddScore(t, MatchOf(spec, 0, round, false), "Cyrus2018", r == 0 ? 1 : 0, r == 2 ? 1 : 0);
  }
  ASSERT_TRUE(decision.has_value());
  EXPECT_EQ(decision->verdict, analysis::Verdict::kH0);
  EXPECT_LE(decision->llr, decision->bounds.lower);
  EXPECT_EQ(decision->matches, round);
  EXPECT_EQ(t.Status().counts.size(), 3u);
}

TEST(SequentialTrackerTest, CommonOpponentsCompareGoalDifferencesRoundByRound) {
  const BatchSpec spec = CommonOpponents();
  SequentialTracker t(spec);
  // Round 0: the candidate 3-1 and 2-2 (+1 a match), the baseline 0-1 and
  // 1-1 (-0.5): the unit is +1.5.
  AddScore(t, MatchOf(spec, 1, 0, false), "Cyrus2018", 3, 1);
  AddScore(t, MatchOf(spec, 1, 0, true), "Cyrus2018", 2, 2);
  AddScore(t, MatchOf(spec, 0, 0, false), "Cyrus2017", 0, 1);
  EXPECT_EQ(t.Status().units, 0);
  AddScore(t, MatchOf(spec, 0, 0, true), "Cyrus2017", 1, 1);
  SequentialStatus s = t.Status();
  EXPECT_EQ(s.units, 1);
  EXPECT_EQ(s.matches_counted, 4);
  EXPECT_DOUBLE_EQ(s.diffs.Mean(), 1.5);

  std::optional<SequentialDecision> decision;
  int64_t round = 1;
  for (; round < 50 && !decision; ++round) {
    const int64_t noise = round % 3;  // 0, 1, 2 goals
    AddScore(t, MatchOf(spec, 1, round, false), "Cyrus2018", 2 + noise, 1);
    AddScore(t, MatchOf(spec, 1, round, true), "Cyrus2018", 1, noise);
    AddScore(t, MatchOf(spec, 0, round, false), "Cyrus2017", noise, 2);
    decision = AddScore(t, MatchOf(spec, 0, round, true), "Cyrus2017", 1, 1);
  }
  ASSERT_TRUE(decision.has_value());
  EXPECT_EQ(decision->verdict, analysis::Verdict::kH1);
  EXPECT_EQ(decision->matches, 4 * decision->units);
  s = t.Status();
  EXPECT_EQ(s.llr_path.size(), static_cast<size_t>(s.units));
  EXPECT_EQ(s.llr_path.back(), s.llr);
  EXPECT_GT(s.goals.low, 0);
  EXPECT_EQ(s.units_planned, 50);
  EXPECT_EQ(s.matches_planned, 200);
}

TEST(SequentialTrackerTest, MatchIndexesAreThoseOfTheTest) {
  const BatchSpec spec = HeadToHead(true);
  SequentialTracker t(spec);
  EXPECT_EQ(t.MatchIndexes().size(), 200u);
  for (const MatchSpec& m : ExpandBatch(spec)) {
    const bool listed = std::count(t.MatchIndexes().begin(), t.MatchIndexes().end(), m.index) == 1;
    EXPECT_EQ(listed, m.matchup == 0) << m.index;
  }
}

TEST(SequentialTrackerTest, ARestoredDecisionStands) {
  const BatchSpec spec = HeadToHead(true);
  SequentialTracker t(spec);
  SequentialDecision stored{analysis::Verdict::kH0, -3.1, analysis::WaldBounds(0.05, 0.05), 7, 14};
  t.Restore(stored);
  for (int64_t round = 0; round < 30; ++round) {
    AddScore(t, MatchOf(spec, 0, round, false), "Cyrus2018", 3, 0);
    EXPECT_FALSE(AddScore(t, MatchOf(spec, 0, round, true), "Cyrus2018", 3, 0));
  }
  EXPECT_EQ(t.decision()->verdict, analysis::Verdict::kH0);
  EXPECT_EQ(t.decision()->units, 7);
}

TEST(SequentialDecisionTest, RoundTripsAndReadsStrictly) {
  SequentialDecision d{analysis::Verdict::kH1, 2.97, analysis::WaldBounds(0.05, 0.1), 106, 212};
  Result<SequentialDecision> back = SequentialDecision::FromJson(d.ToJson(), "stored");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->ToJson(), d.ToJson());
  json bad = d.ToJson();
  bad["verdict"] = "H2";
  bad["extra"] = 1;
  Result<SequentialDecision> r = SequentialDecision::FromJson(bad, "stored");
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(), HasSubstr("stored: /verdict: must be \"H0\" or \"H1\""));
  EXPECT_THAT(r.status().message(), HasSubstr("stored: /extra: unknown key"));
}

}  // namespace
}  // namespace kickoff::orchestrator
