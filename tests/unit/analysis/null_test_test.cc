#include "analysis/null_test.h"

#include <gtest/gtest.h>

#include <vector>

namespace kickoff::analysis {
namespace {

// Four pairs, the first-listed team's points when left and when right,
// with every figure worked out by hand (z(0.995) = 2.5758293):
//   its shares  0.75, 0.5, 0.25, 1.0: mean 0.625, sample variance 0.3125 / 3,
//               half-interval z · sqrt(0.104167 / 4) = 0.415673;
//   left side's 0.75, 0.5, 0.25, 0.5: mean 0.5, sample variance 0.125 / 3,
//               half-interval 0.262894;
//   within a pair x = 1, .5, 0, 1 against y = .5, .5, .5, 1: cov 0.046875,
//               var 0.171875 and 0.046875, r = 0.522233, p = erfc(r·2/√2).
const std::vector<PairPoints> kFour = {{1, 0.5}, {0.5, 0.5}, {0, 0.5}, {1, 1}};

TEST(NullTestTest, FiguresOfFourPairsByHand) {
  const NullTestFigures f = NullTestOf(kFour);
  EXPECT_EQ(f.pairs, 4);
  EXPECT_EQ(f.wins, 3);
  EXPECT_EQ(f.draws, 4);
  EXPECT_EQ(f.losses, 1);
  EXPECT_EQ(f.pentanomial, (ScoreCounts{0, 1, 1, 1, 1}));
  EXPECT_NEAR(f.first.mean, 0.625, 1e-12);
  EXPECT_NEAR(f.first.low, 0.2093273335, 1e-9);
  EXPECT_NEAR(f.first.high, 1.0406726665, 1e-9);
  EXPECT_NEAR(f.left.mean, 0.5, 1e-12);
  EXPECT_NEAR(f.left.low, 0.2371055226, 1e-9);
  EXPECT_NEAR(f.left.high, 0.7628944774, 1e-9);
  EXPECT_NEAR(f.within_pair.R(), 0.5222329679, 1e-9);
  EXPECT_NEAR(f.within_pair.P(), 0.2962698715, 1e-9);
  const EloEstimate e = EstimateElo(ScoreCounts{0, 1, 1, 1, 1});
  EXPECT_EQ(f.elo.elo, e.elo);  // the pentanomial Elo of analysis/sprt.h
  EXPECT_EQ(f.elo.elo_low, e.elo_low);
  EXPECT_FALSE(f.first_outside);
  EXPECT_FALSE(f.left_outside);
  EXPECT_EQ(f.verdict, NullVerdict::kTooFew);  // 4 pairs of the 10 a verdict needs
}

std::vector<PairPoints> Repeat(std::vector<PairPoints> unit, size_t times) {
  std::vector<PairPoints> out;
  for (size_t i = 0; i < times; ++i) {
    out.insert(out.end(), unit.begin(), unit.end());
  }
  return out;
}

TEST(NullTestTest, AFairSetupHasHalfThePointsForTheTeamAndTheSide) {
  // Each team wins on the left once in every two pairs: 50% for each.
  const NullTestFigures f = NullTestOf(Repeat({{1, 0}, {0, 1}, {0.5, 0.5}, {1, 1}, {0, 0}}, 2));
  EXPECT_EQ(f.pairs, 10);
  EXPECT_NEAR(f.first.mean, 0.5, 1e-12);
  EXPECT_NEAR(f.left.mean, 0.5, 1e-12);
  EXPECT_EQ(f.verdict, NullVerdict::kFair);
}

TEST(NullTestTest, ATeamThatWinsEveryPairIsBiasedTheSideIsNot) {
  // Its shares 1, 0.75, 0.75; the left side's 0.5, 0.75, 0.25.
  const NullTestFigures f = NullTestOf(Repeat({{1, 1}, {1, 0.5}, {0.5, 1}}, 4));
  EXPECT_TRUE(f.first_outside);
  EXPECT_FALSE(f.left_outside);
  EXPECT_EQ(f.verdict, NullVerdict::kBiased);
}

TEST(NullTestTest, TheLeftSideWinningEveryMatchIsBiasedTheTeamIsNot) {
  // Left wins every match: the first-listed team wins when left, loses when right.
  const NullTestFigures f = NullTestOf(Repeat({{1, 0}}, 10));
  EXPECT_NEAR(f.first.mean, 0.5, 1e-12);
  EXPECT_NEAR(f.left.mean, 1.0, 1e-12);
  EXPECT_FALSE(f.first_outside);
  EXPECT_TRUE(f.left_outside);
  EXPECT_EQ(f.verdict, NullVerdict::kBiased);
  EXPECT_FALSE(f.within_pair.Defined());  // neither result varies
  EXPECT_EQ(f.within_pair.P(), 1);
}

TEST(NullTestTest, NoPairsGiveNoVerdictAndNoInterval) {
  const NullTestFigures f = NullTestOf({});
  EXPECT_EQ(f.pairs, 0);
  EXPECT_EQ(f.verdict, NullVerdict::kTooFew);
  EXPECT_FALSE(f.first_outside);
  EXPECT_EQ(f.first.n, 0);
}

TEST(NullTestTest, NormalMeanIntervalUsesTheSampleVariance) {
  Moments m;
  for (double x : {1.0, 2.0, 3.0, 4.0}) {
    m.Add(x);
  }
  // Sample variance 5/3; 95%: 1.959964 · sqrt(5/12) = 1.265153.
  const MeanInterval i = NormalMeanInterval(m, 0.95);
  EXPECT_EQ(i.n, 4);
  EXPECT_NEAR(i.mean, 2.5, 1e-12);
  EXPECT_NEAR(i.high - i.mean, 1.2651513, 1e-6);
  EXPECT_NEAR(i.mean - i.low, 1.2651513, 1e-6);
  Moments one;
  one.Add(0.7);
  EXPECT_EQ(NormalMeanInterval(one, 0.99).low, 0.7);
}

}  // namespace
}  // namespace kickoff::analysis
