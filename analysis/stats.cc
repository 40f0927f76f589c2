#include "analysis/stats.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>

namespace kickoff::analysis {
namespace {

namespace bm = boost::math;
// Out of a distribution's domain the answer is NaN (and overflow infinite),
// never an exception in the middle of a report.
using NoThrow = bm::policies::policy<bm::policies::domain_error<bm::policies::ignore_error>,
                                     bm::policies::overflow_error<bm::policies::ignore_error>,
                                     bm::policies::evaluation_error<bm::policies::ignore_error>>;

// The two-sided 95% point of the standard normal.
const double kZ95 = bm::quantile(bm::normal_distribution<double, NoThrow>(), 0.975);

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) {
    s += x;
  }
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

double Variance(const std::vector<double>& v, double mean) {
  if (v.size() < 2) {
    return 0;
  }
  double s = 0;
  for (double x : v) {
    s += (x - mean) * (x - mean);
  }
  return s / static_cast<double>(v.size() - 1);
}

}  // namespace

double StudentTCdf(double t, double df) {
  if (std::isinf(t)) {
    return t > 0 ? 1 : 0;
  }
  return bm::cdf(bm::students_t_distribution<double, NoThrow>(df), t);
}

double StudentTQuantile(double p, double df) {
  return bm::quantile(bm::students_t_distribution<double, NoThrow>(df), p);
}

double NormalCdf(double z) {
  if (std::isinf(z)) {
    return z > 0 ? 1 : 0;
  }
  return bm::cdf(bm::normal_distribution<double, NoThrow>(), z);
}

Summary Summarise(const std::vector<double>& values) {
  Summary s;
  s.n = static_cast<int64_t>(values.size());
  s.mean = Mean(values);
  s.sd = std::sqrt(Variance(values, s.mean));
  s.ci95 = {s.mean, s.mean};
  if (s.n >= 2) {
    const double half = StudentTQuantile(0.975, static_cast<double>(s.n - 1)) * s.sd /
                        std::sqrt(static_cast<double>(s.n));
    s.ci95 = {s.mean - half, s.mean + half};
  }
  return s;
}

Interval Wilson(int64_t successes, int64_t n) {
  if (n <= 0) {
    return {0, 1};
  }
  const double nn = static_cast<double>(n);
  const double p = static_cast<double>(successes) / nn;
  const double z2 = kZ95 * kZ95;
  const double denom = 1 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denom;
  const double half = kZ95 / denom * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

TestResult WelchT(const std::vector<double>& a, const std::vector<double>& b) {
  TestResult r;
  if (a.size() < 2 || b.size() < 2) {
    return r;
  }
  r.valid = true;
  const double ma = Mean(a), mb = Mean(b);
  const double va = Variance(a, ma) / static_cast<double>(a.size());
  const double vb = Variance(b, mb) / static_cast<double>(b.size());
  if (va + vb == 0) {
    r.statistic = ma == mb ? 0 : std::copysign(std::numeric_limits<double>::infinity(), ma - mb);
    r.df = static_cast<double>(a.size() + b.size() - 2);
    r.p = ma == mb ? 1 : 0;
    return r;
  }
  r.statistic = (ma - mb) / std::sqrt(va + vb);
  r.df =
      (va + vb) * (va + vb) /
      (va * va / static_cast<double>(a.size() - 1) + vb * vb / static_cast<double>(b.size() - 1));
  r.p = 2 * StudentTCdf(-std::fabs(r.statistic), r.df);
  return r;
}

TestResult TwoProportionZ(int64_t sa, int64_t na, int64_t sb, int64_t nb) {
  TestResult r;
  if (na <= 0 || nb <= 0) {
    return r;
  }
  r.valid = true;
  const double pa = static_cast<double>(sa) / static_cast<double>(na);
  const double pb = static_cast<double>(sb) / static_cast<double>(nb);
  const double pool = static_cast<double>(sa + sb) / static_cast<double>(na + nb);
  const double se = std::sqrt(pool * (1 - pool) *
                              (1.0 / static_cast<double>(na) + 1.0 / static_cast<double>(nb)));
  if (se == 0) {
    r.p = pa == pb ? 1 : 0;
    return r;
  }
  r.statistic = (pa - pb) / se;
  r.p = 2 * NormalCdf(-std::fabs(r.statistic));
  return r;
}

}  // namespace kickoff::analysis
