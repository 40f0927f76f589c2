// The librcsc kit's marking (integrations/librcsc/kickoff_marking.h): Eq. 1
// and Eq. 2 scores and the greedy assignment on fixed states with known
// answers, and the features dump's rows (kickoff_dump.h) against the
// extractor's shard rows (analysis/dataset_writer.h).
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "analysis/dataset_writer.h"
#include "integrations/librcsc/kickoff_dump.h"
#include "integrations/librcsc/kickoff_marking.h"

namespace kickoff_librcsc {
namespace {

PlayerState At(double x, double y) {
  PlayerState p;
  p.known = true;
  p.x = x;
  p.y = y;
  return p;
}

std::vector<int> Unums(const std::vector<RankedOpponent>& r) {
  std::vector<int> out;
  for (const RankedOpponent& o : r) {
    out.push_back(o.unum);
  }
  return out;
}

TEST(MarkingTest, Eq1ScoresAnOpponentNearerOurGoalHigher) {
  // Agent's frame: our goal centre at (-52.5, 0). At (-40, 0): 92.5 from
  // their goal line, 12.5 m from our goal: 92.5 + 27.5.
  EXPECT_DOUBLE_EQ(ThreatScore(-40, 0), 120.0);
  EXPECT_DOUBLE_EQ(ThreatScore(0, 0), 52.5);  // 52.5 m from our goal: no bonus
  EXPECT_DOUBLE_EQ(ThreatScore(52.5, 34), 0.0);
  EXPECT_GT(ThreatScore(-30, 5), ThreatScore(-30, 25));  // nearer the goal centre
  EXPECT_GT(ThreatScore(-45, 20), ThreatScore(-10, 0));
}

TEST(MarkingTest, RankingLeavesOutTheHolderAndUnknownPlayersAndBreaksTiesByUnum) {
  WorldSnapshot w;
  w.theirs[1] = At(-20, 10);   // 2
  w.theirs[3] = At(-40, 0);    // 4
  w.theirs[5] = At(-20, -10);  // 6: the same score as 2
  w.theirs[8] = At(-45, 3);    // 9: the holder
  EXPECT_EQ(Unums(RankOpponents(w, 9, std::nullopt)), (std::vector<int>{4, 2, 6}));
  EXPECT_EQ(Unums(RankOpponents(w, 0, std::nullopt)), (std::vector<int>{9, 4, 2, 6}));
}

TEST(MarkingTest, Eq2MultipliesEachScoreByOnePlusItsProbability) {
  WorldSnapshot w;
  w.theirs[6] = At(-30, 8);   // 7
  w.theirs[9] = At(-28, -8);  // 10: a little less dangerous by Eq. 1
  Probabilities p{};
  p[6] = 0.05;
  p[9] = 0.60;
  const std::vector<RankedOpponent> eq1 = RankOpponents(w, 0, std::nullopt);
  const std::vector<RankedOpponent> eq2 = RankOpponents(w, 0, p);
  ASSERT_EQ(Unums(eq1), (std::vector<int>{7, 10}));
  ASSERT_EQ(Unums(eq2), (std::vector<int>{10, 7}));
  EXPECT_DOUBLE_EQ(eq2[0].score, ThreatScore(-28, -8) * 1.60);
  EXPECT_DOUBLE_EQ(eq2[1].score, ThreatScore(-30, 8) * 1.05);
  // Equal probabilities keep Eq. 1's order.
  Probabilities flat{};
  flat.fill(1.0 / 11);
  EXPECT_EQ(Unums(RankOpponents(w, 0, flat)), Unums(eq1));

  // One marker between them: Eq. 1 marks 7, Eq. 2 the likely receiver 10.
  const std::vector<Marker> one = {{2, -36, 0}};
  const std::vector<Mark> m1 = AssignMarks(w, eq1, one, MarkingOptions());
  const std::vector<Mark> m2 = AssignMarks(w, eq2, one, MarkingOptions());
  ASSERT_EQ(m1.size(), 1u);
  ASSERT_EQ(m2.size(), 1u);
  EXPECT_EQ(m1[0].opponent, 7);
  EXPECT_EQ(m2[0].opponent, 10);
}

TEST(MarkingTest, TheMarkPointIsGoalSideOfTheOpponent) {
  const auto [x, y] = MarkPoint(At(-32.5, 15), MarkingOptions());  // 25 m from the goal centre
  EXPECT_NEAR(x, -32.5 - 1.5 * 20 / 25, 1e-12);
  EXPECT_NEAR(y, 15 - 1.5 * 15 / 25, 1e-12);
  const auto [gx, gy] = MarkPoint(At(-51.5, 0.5), MarkingOptions());
  EXPECT_EQ(gx, -52.5);
  EXPECT_EQ(gy, 0.0);
}

TEST(MarkingTest, TheGreedyLoopGivesTheTopOpponentItsBestDefenderFirst) {
  WorldSnapshot w;
  w.theirs[8] = At(-40, 0);     // 9: the most dangerous
  w.theirs[9] = At(-38, 12);    // 10
  w.theirs[10] = At(-20, -20);  // 11: the least
  // Defender 3 is nearest both 9's and 10's mark points; 9 ranks first and
  // takes it, 10 gets 4; 11 is within reach of nobody left.
  const std::vector<Marker> markers = {{4, -38, 20}, {3, -41, 4}};
  const std::vector<Mark> marks =
      AssignMarks(w, RankOpponents(w, 0, std::nullopt), markers, MarkingOptions());
  ASSERT_EQ(marks.size(), 2u);
  EXPECT_EQ(marks[0].opponent, 9);
  EXPECT_EQ(marks[0].defender, 3);
  EXPECT_EQ(marks[1].opponent, 10);
  EXPECT_EQ(marks[1].defender, 4);
  const auto [x9, y9] = MarkPoint(w.theirs[8], MarkingOptions());
  EXPECT_EQ(marks[0].x, x9);
  EXPECT_EQ(marks[0].y, y9);
}

TEST(MarkingTest, AnOpponentOutOfEveryDefendersReachStaysUnmarked) {
  WorldSnapshot w;
  w.theirs[8] = At(-40, 0);  // 9: nobody within 15 m of its mark point
  w.theirs[6] = At(-5, 0);   // 7: defender 6 is 2.5 m from its mark point
  const std::vector<Mark> marks =
      AssignMarks(w, RankOpponents(w, 0, std::nullopt), {{6, -8, 2}}, MarkingOptions());
  ASSERT_EQ(marks.size(), 1u);
  EXPECT_EQ(marks[0].opponent, 7);
  EXPECT_EQ(marks[0].defender, 6);
  EXPECT_TRUE(AssignMarks(w, RankOpponents(w, 0, std::nullopt), {}, MarkingOptions()).empty());
  // Equidistant defenders: the lower unum, whatever the order given.
  WorldSnapshot one;
  one.theirs[0] = At(-20, 0);
  const auto [mx, my] = MarkPoint(one.theirs[0], MarkingOptions());
  const std::vector<Mark> tie = AssignMarks(one, RankOpponents(one, 0, std::nullopt),
                                            {{8, mx, my + 3}, {5, mx, my - 3}}, MarkingOptions());
  ASSERT_EQ(tie.size(), 1u);
  EXPECT_EQ(tie[0].defender, 5);
}

TEST(MarkingTest, EveryOpponentAndDefenderIsUsedAtMostOnce) {
  WorldSnapshot w;
  for (int u = 1; u <= kTeamSize; ++u) {
    w.theirs[static_cast<size_t>(u - 1)] = At(-45 + 3.0 * u, -25 + 5.0 * u);
  }
  std::vector<Marker> markers;
  for (int u = 2; u <= 8; ++u) {
    markers.push_back({u, -40 + 3.0 * u, -20 + 5.0 * u});
  }
  const std::vector<Mark> marks =
      AssignMarks(w, RankOpponents(w, 0, std::nullopt), markers, MarkingOptions());
  EXPECT_EQ(marks.size(), markers.size());
  std::vector<int> seen_d(12), seen_o(12);
  for (const Mark& m : marks) {
    EXPECT_EQ(++seen_d[static_cast<size_t>(m.defender)], 1);
    EXPECT_EQ(++seen_o[static_cast<size_t>(m.opponent)], 1);
  }
}

TEST(DumpTest, TheHeaderAndRowsAreAShardsAtLevelHigh) {
  EXPECT_EQ(DumpHeader(), kickoff::analysis::ShardHeader(kickoff::FeatureLevel::kHigh));

  WorldSnapshot w;
  w.ball = {-10.25, 3.5, 0.4, -0.0000001};
  for (int u = 1; u <= kTeamSize; ++u) {
    w.ours[static_cast<size_t>(u - 1)] = At(-40 + 7.1 * u, -30 + 5.3 * u);
    w.theirs[static_cast<size_t>(u - 1)] = At(45 - 6.7 * u, 28 - 4.9 * u);
  }
  w.theirs[4].known = false;  // missing: -2
  Features f{};
  ComputeFeatures(w, Team::kTheirs, &f);

  DumpRowInfo info;
  info.agent_side = 'l';
  info.agent_unum = 7;
  info.cycle = 1234;
  info.holder_side = 'r';
  info.holder_team = "HELIOS_BASE";
  info.other_team = "CYRUS2018";
  info.holder_unum = 9;
  info.holder_ball_dist = 0.8123456789;
  const std::string row = DumpRow(info, f);

  kickoff::analysis::PassSample s;
  s.cycle = 1234;
  s.side = 'r';
  s.team = "HELIOS_BASE";
  s.opponent = "CYRUS2018";
  s.passer = 9;
  s.passer_ball_dist = 0.8123456789;
  s.receiver = 1;
  for (size_t i = 0; i < f.size(); ++i) {
    s.features[i] = f[i];
  }
  std::string want;
  kickoff::analysis::AppendShardRow("agent-l7", s, kickoff::FeatureLevel::kHigh, &want);
  const std::string tail = ",1,0\n";
  ASSERT_EQ(want.substr(want.size() - tail.size()), tail);
  EXPECT_EQ(row, want.substr(0, want.size() - tail.size()) + ",0,-1\n");
  EXPECT_NE(row.find(",-2,"), std::string::npos);

  for (auto [v, text] : {std::pair<double, const char*>{-0.0000001, "0"},
                         {-2.0, "-2"},
                         {0.8123456789, "0.812346"},
                         {1.0, "1"},
                         {0.25, "0.25"}}) {
    std::string got;
    AppendShardNumber(v, &got);
    EXPECT_EQ(got, text) << v;
  }
}

}  // namespace
}  // namespace kickoff_librcsc
