#include "analysis/null_test.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>

namespace kickoff::analysis {

MeanInterval NormalMeanInterval(const Moments& m, double level) {
  MeanInterval out;
  out.n = m.n;
  if (m.n == 0) {
    return out;
  }
  out.mean = out.low = out.high = m.Mean();
  if (m.n < 2) {
    return out;
  }
  const double n = static_cast<double>(m.n);
  const double sample_var = m.Variance() * n / (n - 1);
  const double z = boost::math::quantile(boost::math::normal(), 0.5 + level / 2);
  const double half = z * std::sqrt(sample_var / n);
  out.low = out.mean - half;
  out.high = out.mean + half;
  return out;
}

void Correlation::Add(double x, double y) {
  ++n_;
  sx_ += x;
  sy_ += y;
  sxy_ += x * y;
  sxx_ += x * x;
  syy_ += y * y;
}

bool Correlation::Defined() const {
  if (n_ < 3) {
    return false;
  }
  const double n = static_cast<double>(n_);
  return sxx_ / n - (sx_ / n) * (sx_ / n) > 1e-12 && syy_ / n - (sy_ / n) * (sy_ / n) > 1e-12;
}

double Correlation::R() const {
  if (!Defined()) {
    return 0;
  }
  const double n = static_cast<double>(n_);
  const double cov = sxy_ / n - (sx_ / n) * (sy_ / n);
  const double r =
      cov / std::sqrt((sxx_ / n - (sx_ / n) * (sx_ / n)) * (syy_ / n - (sy_ / n) * (sy_ / n)));
  return std::clamp(r, -1.0, 1.0);
}

double Correlation::P() const {
  if (!Defined()) {
    return 1;
  }
  return std::erfc(std::abs(R()) * std::sqrt(static_cast<double>(n_)) / std::sqrt(2.0));
}

namespace {

// A match's points as W-D-L.
void Count(double points, NullTestFigures& f) {
  if (points > 0.75) {
    ++f.wins;
  } else if (points < 0.25) {
    ++f.losses;
  } else {
    ++f.draws;
  }
}

// The pentanomial bin of a pair score in [0, 2]: 0, 0.5, 1, 1.5, 2.
size_t BinOf(double pair_score) {
  return static_cast<size_t>(std::clamp(std::lround(2 * pair_score), 0L, 4L));
}

}  // namespace

NullTestFigures NullTestOf(const std::vector<PairPoints>& pairs) {
  NullTestFigures f;
  Moments first, left;
  for (const PairPoints& p : pairs) {
    Count(p.when_left, f);
    Count(p.when_right, f);
    ++f.pentanomial[BinOf(p.when_left + p.when_right)];
    first.Add((p.when_left + p.when_right) / 2);
    left.Add((p.when_left + 1 - p.when_right) / 2);
    f.within_pair.Add(p.when_left, p.when_right);
  }
  f.pairs = static_cast<int64_t>(pairs.size());
  f.first = NormalMeanInterval(first, kNullTestLevel);
  f.left = NormalMeanInterval(left, kNullTestLevel);
  f.elo = EstimateElo(f.pentanomial);
  f.first_outside = f.pairs > 0 && !f.first.Contains(0.5);
  f.left_outside = f.pairs > 0 && !f.left.Contains(0.5);
  if (f.pairs < kNullTestMinPairs) {
    f.verdict = NullVerdict::kTooFew;
  } else {
    f.verdict = f.first_outside || f.left_outside ? NullVerdict::kBiased : NullVerdict::kFair;
  }
  return f;
}

}  // namespace kickoff::analysis
