// The sequential tests' statistics against published test vectors.
//
// LLR: fastchess app/tests/sprt_test.cpp (Disservin/fastchess), the cases
// "normalized trinomial 1" and "2", "logistic trinomial 1" and "2",
// "normalized pentanomial 1" and "2", "logistic pentanomial 1" and "2",
// which fastchess checks to 1% and which fishtest's LLRcalc.LLR_logistic /
// LLR_normalized (the exact GSPRT that fishtest's update_SPRT runs, and
// this code) give to the printed two decimals. fastchess's cases "3" (every
// unit in one bin) are left out: fastchess returns a clamped figure there,
// while this code, like fishtest, regularises the zero bins (a one-bin
// sample is tested below on its own terms). fastchess's Stats takes
// (wins, losses, draws) and pentanomials as (LL, LD, WL, DD, WD, WW).
//
// Elo: fastchess app/tests/elo_test.cpp, "EloWDL 1" to "3" and
// "EloPentanomial 1" to "3" (difference and 95% error, logistic and
// normalised, and the LOS where it prints one).
#include "analysis/sprt.h"

#include <gtest/gtest.h>

#include <cmath>

namespace kickoff::analysis {
namespace {

ScoreCounts Trinomial(int64_t wins, int64_t losses, int64_t draws) { return {losses, draws, wins}; }

ScoreCounts Pentanomial(int64_t ll, int64_t ld, int64_t wl, int64_t dd, int64_t wd, int64_t ww) {
  return {ll, ld, wl + dd, wd, ww};
}

TEST(SprtTest, LlrAgreesWithFastchessVectors) {
  const auto logistic = EloModel::kLogistic;
  const auto normalized = EloModel::kNormalized;
  EXPECT_NEAR(EloLlr(Trinomial(36433, 36027, 68692), 0, 2, normalized), 0.92, 0.005);
  EXPECT_NEAR(EloLlr(Trinomial(10871, 10650, 20431), -1.75, 0.25, normalized), 2.30, 0.005);
  EXPECT_NEAR(EloLlr(Trinomial(21404, 21184, 40708), 0.5, 2.5, logistic), -1.57, 0.005);
  EXPECT_NEAR(EloLlr(Trinomial(57433, 57030, 106593), 0, 2, logistic), -2.59, 0.005);
  EXPECT_NEAR(EloLlr(Pentanomial(365, 16618, 36029, 200, 16974, 390), 0, 2, normalized), 2.25,
              0.005);
  EXPECT_NEAR(EloLlr(Pentanomial(127, 4883, 10311, 401, 5150, 104), -1.75, 0.25, normalized), 3.01,
              0.005);
  EXPECT_NEAR(EloLlr(Pentanomial(223, 9863, 20279, 1000, 10037, 246), 0.5, 2.5, logistic), -3.07,
              0.005);
  EXPECT_NEAR(EloLlr(Pentanomial(871, 26175, 55003, 980, 26678, 821), 0, 2, logistic), -4.98,
              0.005);
}

TEST(SprtTest, EloAgreesWithFastchessVectors) {
  const EloEstimate w1 = EstimateElo(Trinomial(76, 89, 123));
  EXPECT_NEAR(w1.nelo, -20.76, 0.005);
  EXPECT_NEAR((w1.nelo_high - w1.nelo_low) / 2, 40.13, 0.005);
  EXPECT_NEAR(w1.los, 0.1553, 0.00005);

  const EloEstimate w2 = EstimateElo(Trinomial(136, 96, 111));
  EXPECT_NEAR(w2.nelo, 49.77, 0.005);
  EXPECT_NEAR((w2.nelo_high - w2.nelo_low) / 2, 36.77, 0.005);
  EXPECT_NEAR(w2.elo, 40.70, 0.005);
  EXPECT_NEAR((w2.elo_high - w2.elo_low) / 2, 30.43, 0.005);
  EXPECT_NEAR(w2.los, 0.9960, 0.00005);

  const EloEstimate w3 = EstimateElo(Trinomial(34, 356, 0));
  EXPECT_NEAR(w3.nelo, -508.44, 0.005);
  EXPECT_NEAR((w3.nelo_high - w3.nelo_low) / 2, 34.48, 0.005);

  const EloEstimate p1 = EstimateElo(Pentanomial(34, 54, 31, 32, 64, 75));
  EXPECT_NEAR(p1.nelo, 57.94, 0.005);
  EXPECT_NEAR((p1.nelo_high - p1.nelo_low) / 2, 28.28, 0.005);
  EXPECT_NEAR(p1.elo, 55.58, 0.005);
  EXPECT_NEAR((p1.elo_high - p1.elo_low) / 2, 27.65, 0.005);
  EXPECT_NEAR(p1.los, 1.0, 0.00005);

  const EloEstimate p2 = EstimateElo(Pentanomial(332, 433, 457, 41, 333, 334));
  EXPECT_NEAR(p2.nelo, -9.17, 0.005);
  EXPECT_NEAR((p2.nelo_high - p2.nelo_low) / 2, 10.96, 0.005);
  EXPECT_NEAR(p2.elo, -8.64, 0.005);
  EXPECT_NEAR((p2.elo_high - p2.elo_low) / 2, 10.33, 0.005);
  EXPECT_NEAR(p2.los, 0.0505, 0.00005);

  const EloEstimate p3 = EstimateElo(Pentanomial(7895, 8757, 5485, 200, 568, 9999));
  EXPECT_NEAR(p3.nelo, -19.01, 0.005);
  EXPECT_NEAR((p3.nelo_high - p3.nelo_low) / 2, 2.65, 0.005);
  EXPECT_NEAR(p3.elo, -21.04, 0.005);
  EXPECT_NEAR((p3.elo_high - p3.elo_low) / 2, 2.95, 0.005);
  EXPECT_EQ(p3.units, 7895 + 8757 + 5485 + 200 + 568 + 9999);
}

TEST(SprtTest, WaldBoundsAndVerdicts) {
  const LlrBounds b = WaldBounds(0.05, 0.05);
  EXPECT_NEAR(b.lower, -2.944439, 1e-6);
  EXPECT_NEAR(b.upper, 2.944439, 1e-6);
  const LlrBounds skew = WaldBounds(0.05, 0.10);
  EXPECT_NEAR(skew.lower, std::log(0.10 / 0.95), 1e-12);
  EXPECT_NEAR(skew.upper, std::log(0.90 / 0.05), 1e-12);
  EXPECT_EQ(VerdictOf(2.95, b), Verdict::kH1);
  EXPECT_EQ(VerdictOf(b.upper, b), Verdict::kH1);
  EXPECT_EQ(VerdictOf(2.94, b), Verdict::kContinue);
  EXPECT_EQ(VerdictOf(-2.95, b), Verdict::kH0);
  EXPECT_EQ(VerdictOf(0, b), Verdict::kContinue);
}

TEST(SprtTest, OneSidedSamplesAreFiniteAndPointTheRightWay) {
  // Every pair won twice: strong evidence for the higher bound, but finite.
  const double all_won = EloLlr({0, 0, 0, 0, 10}, 0, 50, EloModel::kLogistic);
  EXPECT_TRUE(std::isfinite(all_won));
  EXPECT_GT(all_won, 0);
  const double all_lost = EloLlr({10, 0, 0, 0, 0}, 0, 50, EloModel::kLogistic);
  EXPECT_TRUE(std::isfinite(all_lost));
  EXPECT_LT(all_lost, 0);
  // More of the same is more evidence.
  EXPECT_GT(EloLlr({0, 0, 0, 0, 20}, 0, 50, EloModel::kLogistic), all_won);
  const EloEstimate e = EstimateElo({0, 0, 0, 0, 10});
  EXPECT_TRUE(std::isfinite(e.elo));
  EXPECT_GT(e.elo, 400);
  EXPECT_GT(e.los, 0.999);
}

TEST(SprtTest, NoUnitsNoEvidence) {
  EXPECT_EQ(EloLlr({0, 0, 0}, 0, 5, EloModel::kLogistic), 0);
  EXPECT_EQ(EloLlr({0, 0, 0, 0, 0}, 0, 5, EloModel::kNormalized), 0);
  EXPECT_EQ(EloLlr({1, 2}, 0, 5, EloModel::kLogistic), 0);  // neither 3 nor 5 bins
  EXPECT_EQ(EstimateElo({}).units, 0);
}

TEST(SprtTest, SymmetricCountsMirrorTheLlr) {
  // Swapping wins and losses and negating both bounds gives the same LLR.
  const ScoreCounts c{3, 10, 25, 14, 6};
  const ScoreCounts mirrored{6, 14, 25, 10, 3};
  EXPECT_NEAR(EloLlr(c, 0, 10, EloModel::kLogistic), EloLlr(mirrored, 0, -10, EloModel::kLogistic),
              1e-9);
  EXPECT_NEAR(EloLlr(c, 0, 10, EloModel::kNormalized),
              EloLlr(mirrored, 0, -10, EloModel::kNormalized), 1e-9);
}

TEST(SprtTest, MeanLlrIsTheNormalGlr) {
  Moments m;
  for (double x : {1.0, -1.0, 2.0, 0.0, 3.0, 1.0, 2.0, -2.0, 1.0, 1.0}) {
    m.Add(x);
  }
  EXPECT_EQ(m.n, 10);
  EXPECT_DOUBLE_EQ(m.Mean(), 0.8);
  EXPECT_NEAR(m.Variance(), 1.96, 1e-12);  // sum of squares 26 / 10 - 0.64
  // (n / 2) log((v + (mean - mu0)^2) / (v + (mean - mu1)^2)), v with its floor.
  const double v = 1.96 + 1e-6;
  EXPECT_NEAR(MeanLlr(m, 0, 1), 5 * std::log((v + 0.64) / (v + 0.04)), 1e-12);
  EXPECT_NEAR(MeanLlr(m, 0, 1), -MeanLlr(m, 1, 0), 1e-12);
  EXPECT_GT(MeanLlr(m, 0, 1), 0);
  EXPECT_LT(MeanLlr(m, 0.8, 2), 0);

  const MeanEstimate e = EstimateMean(m);
  EXPECT_DOUBLE_EQ(e.mean, 0.8);
  // sd = sqrt(19.6 / 9); t(0.975, 9) = 2.262157.
  const double half = 2.262157163 * std::sqrt(19.6 / 9) / std::sqrt(10.0);
  EXPECT_NEAR(e.low, 0.8 - half, 1e-8);
  EXPECT_NEAR(e.high, 0.8 + half, 1e-8);

  Moments one;
  one.Add(3);
  EXPECT_EQ(MeanLlr(one, 0, 1), 0);
  EXPECT_DOUBLE_EQ(EstimateMean(one).low, 3);
  Moments same;
  same.Add(1);
  same.Add(1);
  EXPECT_TRUE(std::isfinite(MeanLlr(same, 0, 1)));
}

}  // namespace
}  // namespace kickoff::analysis
