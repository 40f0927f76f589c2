#include "analysis/stats.h"

#include <cmath>
#include <limits>

namespace kickoff::analysis {
namespace {

constexpr double kZ95 = 1.959963984540054;

// Continued fraction of the incomplete beta function (modified Lentz).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr int kMaxIterations = 300;
  constexpr double kEps = 1e-15;
  constexpr double kTiny = 1e-300;
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::fabs(d) < kTiny) {
    d = kTiny;
  }
  d = 1 / d;
  double h = d;
  for (int m = 1; m <= kMaxIterations; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    d = std::fabs(d) < kTiny ? kTiny : d;
    c = 1 + aa / c;
    c = std::fabs(c) < kTiny ? kTiny : c;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    d = std::fabs(d) < kTiny ? kTiny : d;
    c = 1 + aa / c;
    c = std::fabs(c) < kTiny ? kTiny : c;
    d = 1 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1) < kEps) {
      break;
    }
  }
  return h;
}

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

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (x <= 0) {
    return 0;
  }
  if (x >= 1) {
    return 1;
  }
  const double front =
      std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) {
    return front * BetaContinuedFraction(a, b, x) / a;
  }
  return 1 - front * BetaContinuedFraction(b, a, 1 - x) / b;
}

double StudentTCdf(double t, double df) {
  if (std::isinf(t)) {
    return t > 0 ? 1 : 0;
  }
  const double x = df / (df + t * t);
  const double tail = 0.5 * RegularizedIncompleteBeta(df / 2, 0.5, x);
  return t > 0 ? 1 - tail : tail;
}

double StudentTQuantile(double p, double df) {
  // Bisection on the CDF: monotone, and 200 halvings reach double precision.
  double lo = -1e3, hi = 1e3;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (StudentTCdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

Summary Summarise(const std::vector<double>& values) {
  Summary s;
  s.n = static_cast<int64_t>(values.size());
  s.mean = Mean(values);
  s.sd = std::sqrt(Variance(values, s.mean));
  s.ci95 = {s.mean, s.mean};
  if (s.n >= 2) {
    const double half = StudentTQuantile(0.975, static_cast<double>(s.n - 1)) * s.sd / std::sqrt(static_cast<double>(s.n));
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
  r.df = (va + vb) * (va + vb) /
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
  const double se = std::sqrt(pool * (1 - pool) * (1.0 / static_cast<double>(na) + 1.0 / static_cast<double>(nb)));
  if (se == 0) {
    r.p = pa == pb ? 1 : 0;
    return r;
  }
  r.statistic = (pa - pb) / se;
  r.p = 2 * NormalCdf(-std::fabs(r.statistic));
  return r;
}

}  // namespace kickoff::analysis
