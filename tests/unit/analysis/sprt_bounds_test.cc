// The sequential statistics at the edges of what a spec may say: the
// normalised model's wide intervals (issue 37, item 4: [0, 300] to
// [0, 2000] threw "toms748_solve: Parameters a and b out of order" from
// the t-value iteration, and every completion of such a batch answered
// 500), checked against a brute-force search of the likelihood; and huge
// or empty counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "analysis/sprt.h"
#include "core/sequential_spec.h"

namespace kickoff::analysis {
namespace {

const double kNeloPerT = 800.0 / std::log(10.0);
constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

std::vector<double> Regularised(const ScoreCounts& c) {
  double n = 0;
  for (int64_t x : c) {
    n += x == 0 ? 1e-3 : static_cast<double>(x);
  }
  std::vector<double> p;
  for (int64_t x : c) {
    p.push_back((x == 0 ? 1e-3 : static_cast<double>(x)) / n);
  }
  return p;
}

double Total(const ScoreCounts& c) {
  double n = 0;
  for (int64_t x : c) {
    n += x == 0 ? 1e-3 : static_cast<double>(x);
  }
  return n;
}

double LogLikelihood(const std::vector<double>& p, const std::vector<double>& q) {
  double l = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!(q[i] > 0)) {
      return kMinusInf;
    }
    l += p[i] * std::log(q[i]);
  }
  return l;
}

// The maximum of f over (lo, hi) by a fine grid and a ternary search
// around its best point (f is -inf where the parameter is infeasible).
template <typename F>
double MaximiseOnLine(F f, double lo, double hi) {
  constexpr int kGrid = 400'000;
  double best = kMinusInf, best_x = lo;
  for (int k = 1; k < kGrid; ++k) {
    const double x = lo + (hi - lo) * k / kGrid;
    if (const double v = f(x); v > best) {
      best = v;
      best_x = x;
    }
  }
  double a = std::max(lo, best_x - (hi - lo) / kGrid), b = std::min(hi, best_x + (hi - lo) / kGrid);
  for (int i = 0; i < 200; ++i) {
    const double m1 = a + (b - a) / 3, m2 = b - (b - a) / 3;
    (f(m1) < f(m2) ? a : b) = f(m1) < f(m2) ? m1 : m2;
  }
  return std::max(best, f((a + b) / 2));
}

// Three bins {0, 1/2, 1}: a distribution is fixed by its mean m and second
// moment e2 (q1 = 4 (m - e2), q2 = 2 e2 - m), so the hypothesis "t-value
// t" is a line in m and the likelihood's maximum on it a 1-D search.
double BestTrinomial(const std::vector<double>& p, double t) {
  if (t == 0) {  // mean 1/2: q0 = q2 = s
    return MaximiseOnLine([&](double s) { return LogLikelihood(p, {s, 1 - 2 * s, s}); }, 0, 0.5);
  }
  auto at = [&](double m) {
    const double sigma = (m - 0.5) / t;
    if (!(sigma > 0)) {
      return kMinusInf;
    }
    const double e2 = sigma * sigma + m * m;
    const double q1 = 4 * (m - e2), q2 = 2 * e2 - m;
    return LogLikelihood(p, {1 - q1 - q2, q1, q2});
  };
  return t > 0 ? MaximiseOnLine(at, 0.5, 1) : MaximiseOnLine(at, 0, 0.5);
}

double TValue(const std::vector<double>& q) {
  const double last = static_cast<double>(q.size() - 1);
  double m = 0, e2 = 0;
  for (size_t i = 0; i < q.size(); ++i) {
    m += q[i] * static_cast<double>(i) / last;
    e2 += q[i] * (static_cast<double>(i) / last) * (static_cast<double>(i) / last);
  }
  return (m - 0.5) / std::sqrt(std::max(0.0, e2 - m * m));
}

// Random distributions with t-value t (t > 0): a random point and one of a
// t-value above t (almost all on the top bin), mixed by bisection.
std::vector<std::vector<double>> RandomWithTValue(size_t bins, double t, int count) {
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> e(1);
  std::vector<double> top(bins, 1e-9);
  top.back() = 1 - 1e-9 * static_cast<double>(bins - 1);
  std::vector<std::vector<double>> out;
  while (static_cast<int>(out.size()) < count) {
    std::vector<double> q(bins);
    double s = 0;
    for (double& x : q) {
      x = std::pow(e(rng), 3.0);
      s += x;
    }
    for (double& x : q) {
      x /= s;
    }
    if (TValue(q) >= t) {
      continue;
    }
    double lo = 0, hi = 1;
    std::vector<double> mix(bins);
    for (int i = 0; i < 100; ++i) {
      const double lambda = (lo + hi) / 2;
      for (size_t k = 0; k < bins; ++k) {
        mix[k] = (1 - lambda) * q[k] + lambda * top[k];
      }
      (TValue(mix) < t ? lo : hi) = lambda;
    }
    out.push_back(mix);
  }
  return out;
}

// The maximum log-likelihood with mean 1/2 (the normalised Elo 0
// hypothesis), by bisection on its Lagrange multiplier.
double BestAtHalf(const std::vector<double>& p) {
  const double last = static_cast<double>(p.size() - 1);
  auto g = [&](double x) {
    double s = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      const double b = static_cast<double>(i) / last - 0.5;
      s += p[i] * b / (1 + x * b);
    }
    return s;
  };
  double lo = -2 + 1e-15, hi = 2 - 1e-15;
  for (int i = 0; i < 200; ++i) {
    ((g((lo + hi) / 2) > 0) ? lo : hi) = (lo + hi) / 2;
  }
  std::vector<double> q;
  for (size_t i = 0; i < p.size(); ++i) {
    q.push_back(p[i] / (1 + (lo + hi) / 2 * (static_cast<double>(i) / last - 0.5)));
  }
  return LogLikelihood(p, q);
}

const std::vector<double> kWideBounds = {300, 400, 1000, 2000};

TEST(SprtBoundsTest, WideNormalizedIntervalsOnSingleMatchesAreTheBruteForceMaximum) {
  const std::vector<ScoreCounts> samples = {{3, 5, 2},    {0, 1, 0}, {10, 0, 0}, {0, 0, 7},
                                            {40, 80, 30}, {1, 0, 1}, {0, 2, 9}};
  for (double elo1 : kWideBounds) {
    for (const ScoreCounts& c : samples) {
      SCOPED_TRACE("elo1 " + std::to_string(elo1) + ", counts " + std::to_string(c[0]) + " " +
                   std::to_string(c[1]) + " " + std::to_string(c[2]));
      double llr = 0;
      ASSERT_NO_THROW(llr = EloLlr(c, 0, elo1, EloModel::kNormalized));
      const std::vector<double> p = Regularised(c);
      const double expected = Total(c) * (BestTrinomial(p, elo1 / kNeloPerT) - BestTrinomial(p, 0));
      EXPECT_NEAR(llr, expected, 1e-6 * (1 + std::abs(expected)));
    }
  }
  // Neither bound at 0, and a non-regression test's negative interval.
  const ScoreCounts c{12, 20, 9};
  const std::vector<double> p = Regularised(c);
  EXPECT_NEAR(EloLlr(c, 100, 1000, EloModel::kNormalized),
              Total(c) * (BestTrinomial(p, 1000 / kNeloPerT) - BestTrinomial(p, 100 / kNeloPerT)),
              1e-6);
  EXPECT_NEAR(EloLlr(c, -2000, -400, EloModel::kNormalized),
              Total(c) * (BestTrinomial(p, -400 / kNeloPerT) - BestTrinomial(p, -2000 / kNeloPerT)),
              1e-6);
}

TEST(SprtBoundsTest, WideNormalizedIntervalsOnPairsBeatEveryDistributionOfTheirTValue) {
  const std::vector<ScoreCounts> samples = {
      {0, 1, 0, 0, 0}, {2, 5, 10, 5, 2}, {0, 0, 0, 0, 1}, {1, 0, 0, 0, 0}, {30, 20, 10, 5, 1}};
  for (double elo1 : kWideBounds) {
    const double t = elo1 / kNeloPerT * std::sqrt(2.0);
    const std::vector<std::vector<double>> others = RandomWithTValue(5, t, 20'000);
    for (const ScoreCounts& c : samples) {
      SCOPED_TRACE("elo1 " + std::to_string(elo1) + ", counts from " + std::to_string(c[0]));
      double llr = 0;
      ASSERT_NO_THROW(llr = EloLlr(c, 0, elo1, EloModel::kNormalized));
      ASSERT_TRUE(std::isfinite(llr));
      const std::vector<double> p = Regularised(c);
      const double l1 = llr / Total(c) + BestAtHalf(p);
      EXPECT_LE(l1, LogLikelihood(p, p) + 1e-12);  // no more than the unconstrained maximum
      double sampled = kMinusInf;
      for (const std::vector<double>& q : others) {
        sampled = std::max(sampled, LogLikelihood(p, q));
      }
      EXPECT_GE(l1, sampled - 1e-9);
    }
  }
}

TEST(SprtBoundsTest, WideIntervalsPointTheRightWay) {
  // Pairs between equal teams reject a 300-Elo gap; pairs all won twice
  // against a 1000-Elo one make evidence for the upper bound.
  const ScoreCounts equal{20, 60, 120, 60, 20};
  EXPECT_LT(EloLlr(equal, 0, 300, EloModel::kNormalized), -2.95);
  EXPECT_GT(EloLlr({0, 0, 0, 0, 40}, 0, 1000, EloModel::kNormalized), 2.95);
  // The mirror image gives the mirrored LLR on the scan's side too.
  EXPECT_NEAR(EloLlr({1, 3, 9, 4, 2}, 0, 400, EloModel::kNormalized),
              EloLlr({2, 4, 9, 3, 1}, 0, -400, EloModel::kNormalized), 1e-6);
}

TEST(SprtBoundsTest, HugeAndEmptyCountsGiveFiniteFigures) {
  const int64_t big = std::numeric_limits<int64_t>::max();
  for (EloModel model : {EloModel::kLogistic, EloModel::kNormalized}) {
    for (const ScoreCounts& c : {ScoreCounts{big, big, big, big, big}, ScoreCounts{0, 0, big},
                                 ScoreCounts{big, 0, 0, 0, 1}, ScoreCounts{1, 0, big - 1}}) {
      for (auto [e0, e1] : {std::pair{0.0, 5.0}, {0.0, 2000.0}, {-2000.0, 2000.0}}) {
        EXPECT_TRUE(std::isfinite(EloLlr(c, e0, e1, model)));
      }
      const EloEstimate e = EstimateElo(c);
      EXPECT_EQ(e.units, big);  // every sample here sums to at least INT64_MAX: saturated
      for (double v :
           {e.score, e.elo, e.elo_low, e.elo_high, e.nelo, e.nelo_low, e.nelo_high, e.los}) {
        EXPECT_TRUE(std::isfinite(v));
      }
    }
  }
  // Bounds outside the spec's limit are taken at it; non-finite ones give 0.
  const ScoreCounts c{3, 4, 5};
  EXPECT_DOUBLE_EQ(EloLlr(c, 0, 1e9, EloModel::kLogistic),
                   EloLlr(c, 0, kMaxSequentialElo, EloModel::kLogistic));
  EXPECT_EQ(EloLlr(c, 0, std::numeric_limits<double>::quiet_NaN(), EloModel::kNormalized), 0);
}

}  // namespace
}  // namespace kickoff::analysis
