#include "analysis/sprt.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <tuple>
#include <utility>

#include "analysis/stats.h"
#include "core/sequential_spec.h"

namespace kickoff::analysis {
namespace {

// Normalised Elo per unit of t-value: 800 / ln 10.
const double kNeloPerT = 800.0 / std::log(10.0);
// What a zero count becomes (fishtest's regularisation), and, past a
// million units, the least share of the units a bin is given (see sprt.h).
constexpr double kZeroCount = 1e-3;
constexpr double kLeastShare = 1e-9;
constexpr double kEloClamp = 1000;

namespace bm = boost::math;
// Boost.Math reports through these instead of throwing: a request's
// statistics never throw (sprt.h). Brackets are checked before each solve.
using NoThrow = bm::policies::policy<bm::policies::domain_error<bm::policies::ignore_error>,
                                     bm::policies::evaluation_error<bm::policies::ignore_error>,
                                     bm::policies::overflow_error<bm::policies::ignore_error>>;

// A distribution of unit scores: value a_i (scaled to [0, 1]) with
// probability p_i.
struct Pdf {
  std::vector<double> a, p;
};

double RawTotal(const ScoreCounts& counts) {
  double n = 0;
  for (int64_t c : counts) {
    n += static_cast<double>(c);
  }
  return n;
}

double Count(int64_t c, double floor, bool regularise) {
  return regularise ? std::max(static_cast<double>(c), floor) : static_cast<double>(c);
}

double FloorOf(const ScoreCounts& counts) {
  return std::max(kZeroCount, kLeastShare * RawTotal(counts));
}

double Total(const ScoreCounts& counts, bool regularise = true) {
  const double floor = FloorOf(counts);
  double n = 0;
  for (int64_t c : counts) {
    n += Count(c, floor, regularise);
  }
  return n;
}

Pdf PdfOf(const ScoreCounts& counts, bool regularise = true) {
  const double n = Total(counts, regularise);
  const double floor = FloorOf(counts);
  Pdf pdf;
  const double last = static_cast<double>(counts.size() - 1);
  for (size_t i = 0; i < counts.size(); ++i) {
    pdf.a.push_back(static_cast<double>(i) / last);
    pdf.p.push_back(Count(counts[i], floor, regularise) / n);
  }
  return pdf;
}

std::pair<double, double> MeanAndVariance(const std::vector<double>& a,
                                          const std::vector<double>& p) {
  double mean = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    mean += p[i] * a[i];
  }
  double var = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    var += p[i] * (a[i] - mean) * (a[i] - mean);
  }
  return {mean, var};
}

std::pair<double, double> MeanAndVariance(const Pdf& pdf) { return MeanAndVariance(pdf.a, pdf.p); }

// The root x of sum_i p_i b_i / (1 + x b_i) = 0: the Lagrange multiplier
// of the likelihood maximised under a constraint sum_i q_i b_i = 0 (then
// q_i = p_i / (1 + x b_i)). The sum falls from +inf to -inf between its
// poles -1 / max b and -1 / min b, so there is one root when b has both
// signs and none otherwise (nullopt: no distribution q_i > 0 meets the
// constraint).
std::optional<double> Secular(const std::vector<double>& p, const std::vector<double>& b) {
  const double b_max = *std::max_element(b.begin(), b.end());
  const double b_min = *std::min_element(b.begin(), b.end());
  if (!(b_max > 0 && b_min < 0)) {
    return std::nullopt;
  }
  const double lo = -1.0 / b_max;
  const double hi = -1.0 / b_min;
  auto f = [&](double x) {
    double s = 0;
    for (size_t i = 0; i < b.size(); ++i) {
      s += p[i] * b[i] / (1 + x * b[i]);
    }
    return s;
  };
  double eps = (hi - lo) * 1e-9;
  while (eps > (hi - lo) * 1e-300 && (f(lo + eps) <= 0 || f(hi - eps) >= 0)) {
    eps *= 1e-3;
  }
  const double f_lo = f(lo + eps), f_hi = f(hi - eps);
  if (!(f_lo > 0 && f_hi < 0)) {
    return std::nullopt;  // the poles are too close for doubles to separate
  }
  std::uintmax_t iterations = 200;
  const auto [x0, x1] =
      bm::tools::toms748_solve(f, lo + eps, hi - eps, f_lo, f_hi,
                               bm::tools::eps_tolerance<double>(52), iterations, NoThrow());
  const double x = (x0 + x1) / 2;
  return std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
}

// q_i = p_i / (1 + x b_i), nullopt unless every q_i is positive and finite.
std::optional<std::vector<double>> Weights(const std::vector<double>& p,
                                           const std::vector<double>& b, double x) {
  std::vector<double> q;
  for (size_t i = 0; i < b.size(); ++i) {
    const double w = 1 + x * b[i];
    if (!(w > 0) || !std::isfinite(p[i] / w)) {
      return std::nullopt;
    }
    q.push_back(p[i] / w);
  }
  return q;
}

// The maximum-likelihood distribution on pdf's values with mean s (nullopt
// for s outside (0, 1)).
std::optional<std::vector<double>> MleWithMean(const Pdf& pdf, double s) {
  std::vector<double> b;
  for (double a : pdf.a) {
    b.push_back(a - s);
  }
  const std::optional<double> x = Secular(pdf.p, b);
  return x ? Weights(pdf.p, b, *x) : std::nullopt;
}

// The coefficients of the constraint (mean - 1/2) = t sigma linearised at
// a distribution of mean mu and deviation sigma (sum_i q_i b_i is the
// constraint's value for q of these moments).
std::vector<double> TValueCoefficients(const Pdf& pdf, double t, double mu, double sigma) {
  std::vector<double> b;
  for (double a : pdf.a) {
    const double z = (mu - a) / sigma;
    b.push_back(a - 0.5 - t * sigma * (1 + z * z) / 2);
  }
  return b;
}

// The fixed-point iteration of "normalized_elo_practical" section 4.1 from
// the uniform distribution: quick, and what fishtest computes, but it
// needs each step's linearised constraint to have both signs, which fails
// from about a t-value of 0.9 (nullopt then, or when it does not converge).
std::optional<std::vector<double>> FixedPointWithTValue(const Pdf& pdf, double t) {
  const size_t n = pdf.a.size();
  std::vector<double> q(n, 1.0 / static_cast<double>(n));
  for (int iteration = 0; iteration < 100; ++iteration) {
    const auto [mu, var] = MeanAndVariance(pdf.a, q);
    const double sigma = std::sqrt(var);
    if (!(sigma > 0)) {
      return std::nullopt;
    }
    const std::vector<double> b = TValueCoefficients(pdf, t, mu, sigma);
    const std::optional<double> x = Secular(pdf.p, b);
    std::optional<std::vector<double>> next = x ? Weights(pdf.p, b, *x) : std::nullopt;
    if (!next) {
      return std::nullopt;
    }
    double change = 0;
    for (size_t i = 0; i < n; ++i) {
      change = std::max(change, std::abs((*next)[i] - q[i]));
    }
    q = *std::move(next);
    if (change < 1e-12) {
      return q;
    }
  }
  return std::nullopt;
}

// At u = mu - 1/2 (t > 0, sigma = u / t): the distribution q(u) that the
// linearised constraint at these moments gives, and r(u), its mean minus
// mu. A root of r is a stationary point of the likelihood under the
// constraint (q then has mean mu and, from sum q_i b_i = 0, deviation
// sigma).
struct ScanPoint {
  double r = 0;
  std::vector<double> q;
};
std::optional<ScanPoint> ScanAt(const Pdf& pdf, double t, double u) {
  const double mu = 0.5 + u;
  const std::vector<double> b = TValueCoefficients(pdf, t, mu, u / t);
  const std::optional<double> x = Secular(pdf.p, b);
  std::optional<std::vector<double>> q = x ? Weights(pdf.p, b, *x) : std::nullopt;
  if (!q) {
    return std::nullopt;
  }
  ScanPoint s{-mu, *std::move(q)};
  for (size_t i = 0; i < s.q.size(); ++i) {
    s.r += s.q[i] * pdf.a[i];
  }
  return s;
}

double LogLikelihood(const std::vector<double>& p, const std::vector<double>& q) {
  double l = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    l += p[i] * std::log(q[i]);
  }
  return l;
}

// The u where some b_i > 0, as intervals: b_i > 0 exactly when
// u is in e_i (1 -+ 1 / sqrt(1 + t^2)), e_i = a_i - 1/2 > 0 (b_i times
// 2 sigma t is a quadratic in u with these roots); b_0 < 0 always. Merged,
// and within mu < 1.
std::vector<std::pair<double, double>> ScanDomain(const Pdf& pdf, double t) {
  const double kappa = 1 / std::sqrt(1 + t * t);
  std::vector<std::pair<double, double>> parts;
  for (double a : pdf.a) {
    if (const double e = a - 0.5; e > 0) {
      parts.emplace_back(e * (1 - kappa), std::min(0.5, e * (1 + kappa)));
    }
  }
  std::sort(parts.begin(), parts.end());
  std::vector<std::pair<double, double>> merged;
  for (const auto& p : parts) {
    if (!merged.empty() && p.first <= merged.back().second) {
      merged.back().second = std::max(merged.back().second, p.second);
    } else {
      merged.push_back(p);
    }
  }
  return merged;
}

// Where the fixed point fails: the best of the stationary points, found as
// the sign changes of r(u) over the domain where the constraint can be
// met (ScanDomain), on a grid that is dense towards each end of it (the
// roots crowd there when the sample is far from the hypothesis), each
// refined by bracketed root finding. t > 0.
std::optional<std::vector<double>> ScanWithTValue(const Pdf& pdf, double t) {
  std::vector<double> steps;  // fractions of each interval
  for (int j = 2; j <= 44; ++j) {
    steps.push_back(std::ldexp(1.0, -j));
    steps.push_back(1 - std::ldexp(1.0, -j));
  }
  for (int k = 1; k <= 16; ++k) {
    steps.push_back(k / 17.0);
  }
  std::sort(steps.begin(), steps.end());
  std::optional<std::vector<double>> best;
  double best_l = -std::numeric_limits<double>::infinity();
  auto consider = [&](const ScanPoint& s) {
    if (std::abs(s.r) < 1e-6 && LogLikelihood(pdf.p, s.q) > best_l) {
      best_l = LogLikelihood(pdf.p, s.q);
      best = s.q;
    }
  };
  auto r_of = [&](double u) {
    const std::optional<ScanPoint> s = ScanAt(pdf, t, u);
    return s ? s->r : std::numeric_limits<double>::quiet_NaN();
  };
  for (const auto& [lo, hi] : ScanDomain(pdf, t)) {
    std::optional<ScanPoint> prev;
    double prev_u = lo;
    for (double step : steps) {
      const double u = lo + (hi - lo) * step;
      std::optional<ScanPoint> here = ScanAt(pdf, t, u);
      if (here && here->r == 0) {
        consider(*here);
      } else if (here && prev && u > prev_u && (here->r > 0) != (prev->r > 0)) {
        std::uintmax_t iterations = 100;
        const auto [u0, u1] =
            bm::tools::toms748_solve(r_of, prev_u, u, prev->r, here->r,
                                     bm::tools::eps_tolerance<double>(50), iterations, NoThrow());
        if (std::optional<ScanPoint> root = ScanAt(pdf, t, (u0 + u1) / 2)) {
          consider(*root);
        }
      }
      prev = std::move(here);
      prev_u = u;
    }
  }
  return best;
}

// The maximum-likelihood distribution on pdf's values with t-value
// (mean - 1/2) / sigma = t (nullopt if none was found; see sprt.h).
std::optional<std::vector<double>> MleWithTValue(const Pdf& pdf, double t) {
  if (t == 0) {
    return MleWithMean(pdf, 0.5);
  }
  if (std::optional<std::vector<double>> q = FixedPointWithTValue(pdf, t)) {
    return q;
  }
  if (t > 0) {
    return ScanWithTValue(pdf, t);
  }
  // The mirror image: scores 1 - a, t-value -t.
  Pdf mirrored{pdf.a, {pdf.p.rbegin(), pdf.p.rend()}};
  std::optional<std::vector<double>> q = ScanWithTValue(mirrored, -t);
  if (q) {
    std::reverse(q->begin(), q->end());
  }
  return q;
}

bool Usable(const ScoreCounts& counts) {
  if (counts.size() != 3 && counts.size() != 5) {
    return false;
  }
  bool any = false;
  for (int64_t c : counts) {
    if (c < 0) {
      return false;
    }
    any = any || c > 0;
  }
  return any;
}

}  // namespace

std::string_view Name(Verdict v) {
  switch (v) {
    case Verdict::kContinue:
      return "continue";
    case Verdict::kH0:
      return "H0";
    case Verdict::kH1:
      return "H1";
  }
  return "continue";
}

LlrBounds WaldBounds(double alpha, double beta) {
  return {std::log(beta / (1 - alpha)), std::log((1 - beta) / alpha)};
}

Verdict VerdictOf(double llr, const LlrBounds& bounds) {
  if (llr >= bounds.upper) {
    return Verdict::kH1;
  }
  if (llr <= bounds.lower) {
    return Verdict::kH0;
  }
  return Verdict::kContinue;
}

double EloOfScore(double score) { return -400.0 * std::log10(1.0 / score - 1.0); }

double ScoreOfElo(double elo) { return 1.0 / (1.0 + std::pow(10.0, -elo / 400.0)); }

double EloLlr(const ScoreCounts& counts, double elo0, double elo1, EloModel model) {
  if (!Usable(counts) || !std::isfinite(elo0) || !std::isfinite(elo1)) {
    return 0;
  }
  elo0 = std::clamp(elo0, -kMaxSequentialElo, kMaxSequentialElo);
  elo1 = std::clamp(elo1, -kMaxSequentialElo, kMaxSequentialElo);
  const Pdf pdf = PdfOf(counts);
  std::optional<std::vector<double>> q0, q1;
  if (model == EloModel::kLogistic) {
    q0 = MleWithMean(pdf, ScoreOfElo(elo0));
    q1 = MleWithMean(pdf, ScoreOfElo(elo1));
  } else {
    // A pair's score has twice a match's variance: its t-value is sqrt(2)
    // times the per-match one.
    const double scale = counts.size() == 5 ? std::sqrt(2.0) : 1.0;
    q0 = MleWithTValue(pdf, elo0 / kNeloPerT * scale);
    q1 = MleWithTValue(pdf, elo1 / kNeloPerT * scale);
  }
  if (!q0 || !q1) {
    return 0;  // no figure: no evidence either way (sprt.h)
  }
  const double llr = Total(counts) * (LogLikelihood(pdf.p, *q1) - LogLikelihood(pdf.p, *q0));
  return std::isfinite(llr) ? llr : 0;
}

EloEstimate EstimateElo(const ScoreCounts& counts) {
  EloEstimate e;
  if (!Usable(counts)) {
    return e;
  }
  // The counts as they are (as fastchess estimates), unless a sample on one
  // side of its mean only would give no variance or an infinite Elo.
  bool regularise = false;
  auto [score, var] = MeanAndVariance(PdfOf(counts, regularise));
  if (!(var > 0)) {
    regularise = true;
    std::tie(score, var) = MeanAndVariance(PdfOf(counts, regularise));
  }
  const double units = Total(counts, regularise);
  // Per match: a pair's score spans [0, 1] for two matches.
  const double sigma_match = counts.size() == 5 ? std::sqrt(2 * var) : std::sqrt(var);
  const double half =
      bm::quantile(bm::normal_distribution<double, NoThrow>(), 0.975) * std::sqrt(var / units);
  auto nelo = [&](double s) { return (s - 0.5) / sigma_match * kNeloPerT; };
  // A score at or past 0 or 1 has an infinite Elo: the figures stop at
  // +-1000, as fishtest's do.
  auto elo = [](double s) {
    return std::clamp(EloOfScore(std::clamp(s, 1e-12, 1 - 1e-12)), -kEloClamp, kEloClamp);
  };
  for (int64_t c : counts) {
    e.units = c > std::numeric_limits<int64_t>::max() - e.units
                  ? std::numeric_limits<int64_t>::max()
                  : e.units + c;
  }
  e.score = score;
  e.elo = elo(score);
  e.elo_low = elo(score - half);
  e.elo_high = elo(score + half);
  e.nelo = nelo(score);
  e.nelo_low = nelo(score - half);
  e.nelo_high = nelo(score + half);
  e.los = NormalCdf((score - 0.5) / std::sqrt(var / units));
  return e;
}

double Moments::Variance() const {
  if (n == 0) {
    return 0;
  }
  const double mean = Mean();
  return std::max(0.0, sum_sq / static_cast<double>(n) - mean * mean);
}

double MeanLlr(const Moments& m, double mu0, double mu1) {
  if (m.n < 2) {
    return 0;
  }
  // A sample of equal values fits one hypothesis exactly: the floor keeps
  // its ratio finite (and tiny against any real spread of goals).
  constexpr double kVarianceFloor = 1e-6;
  const double mean = m.Mean();
  const double var = m.Variance() + kVarianceFloor;
  const double s0 = var + (mean - mu0) * (mean - mu0);
  const double s1 = var + (mean - mu1) * (mean - mu1);
  return static_cast<double>(m.n) / 2 * std::log(s0 / s1);
}

MeanEstimate EstimateMean(const Moments& m) {
  MeanEstimate e{m.n, m.Mean(), m.Mean(), m.Mean()};
  if (m.n < 2) {
    return e;
  }
  const double n = static_cast<double>(m.n);
  const double sd = std::sqrt(m.Variance() * n / (n - 1));
  const double half = StudentTQuantile(0.975, n - 1) * sd / std::sqrt(n);
  e.low = e.mean - half;
  e.high = e.mean + half;
  return e;
}

}  // namespace kickoff::analysis
