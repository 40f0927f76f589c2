#include "analysis/sprt.h"

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>

#include "analysis/stats.h"

namespace kickoff::analysis {
namespace {

// Normalised Elo per unit of t-value: 800 / ln 10.
const double kNeloPerT = 800.0 / std::log(10.0);
// What a zero count becomes (fishtest's regularisation).
constexpr double kZeroCount = 1e-3;
constexpr double kEloClamp = 1000;

// A distribution of unit scores: value a_i (scaled to [0, 1]) with
// probability p_i.
struct Pdf {
  std::vector<double> a, p;
};

double Count(int64_t c, bool regularise) {
  return c == 0 && regularise ? kZeroCount : static_cast<double>(c);
}

double Total(const ScoreCounts& counts, bool regularise = true) {
  double n = 0;
  for (int64_t c : counts) {
    n += Count(c, regularise);
  }
  return n;
}

Pdf PdfOf(const ScoreCounts& counts, bool regularise = true) {
  const double n = Total(counts, regularise);
  Pdf pdf;
  const double last = static_cast<double>(counts.size() - 1);
  for (size_t i = 0; i < counts.size(); ++i) {
    pdf.a.push_back(static_cast<double>(i) / last);
    pdf.p.push_back(Count(counts[i], regularise) / n);
  }
  return pdf;
}

std::pair<double, double> MeanAndVariance(const Pdf& pdf) {
  double mean = 0;
  for (size_t i = 0; i < pdf.a.size(); ++i) {
    mean += pdf.p[i] * pdf.a[i];
  }
  double var = 0;
  for (size_t i = 0; i < pdf.a.size(); ++i) {
    var += pdf.p[i] * (pdf.a[i] - mean) * (pdf.a[i] - mean);
  }
  return {mean, var};
}

// The root x of sum_i p_i b_i / (1 + x b_i) = 0, for b of both signs: the
// Lagrange multiplier of the likelihood maximised under a constraint
// sum_i q_i b_i = 0 (then q_i = p_i / (1 + x b_i)). The sum falls from +inf
// to -inf between its poles -1 / max b and -1 / min b.
double Secular(const std::vector<double>& p, const std::vector<double>& b) {
  const double lo = -1.0 / *std::max_element(b.begin(), b.end());
  const double hi = -1.0 / *std::min_element(b.begin(), b.end());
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
  std::uintmax_t iterations = 200;
  const auto [x0, x1] = boost::math::tools::toms748_solve(
      f, lo + eps, hi - eps, boost::math::tools::eps_tolerance<double>(52), iterations);
  return (x0 + x1) / 2;
}

// The maximum-likelihood distribution on pdf's values with mean s.
std::vector<double> MleWithMean(const Pdf& pdf, double s) {
  std::vector<double> b;
  for (double a : pdf.a) {
    b.push_back(a - s);
  }
  const double x = Secular(pdf.p, b);
  std::vector<double> q;
  for (size_t i = 0; i < b.size(); ++i) {
    q.push_back(pdf.p[i] / (1 + x * b[i]));
  }
  return q;
}

// The maximum-likelihood distribution on pdf's values with t-value
// (mean - 1/2) / sigma = t, by the fixed-point iteration of
// "normalized_elo_practical" section 4.1.
std::vector<double> MleWithTValue(const Pdf& pdf, double t) {
  const size_t n = pdf.a.size();
  Pdf q{pdf.a, std::vector<double>(n, 1.0 / static_cast<double>(n))};
  for (int iteration = 0; iteration < 100; ++iteration) {
    const auto [mu, var] = MeanAndVariance(q);
    const double sigma = std::sqrt(var);
    std::vector<double> b;
    for (double a : pdf.a) {
      const double z = (mu - a) / sigma;
      b.push_back(a - 0.5 - t * sigma * (1 + z * z) / 2);
    }
    const double x = Secular(pdf.p, b);
    double change = 0;
    for (size_t i = 0; i < n; ++i) {
      const double next = pdf.p[i] / (1 + x * b[i]);
      change = std::max(change, std::abs(next - q.p[i]));
      q.p[i] = next;
    }
    if (change < 1e-12) {
      break;
    }
  }
  return q.p;
}

bool Usable(const ScoreCounts& counts) {
  if (counts.size() != 3 && counts.size() != 5) {
    return false;
  }
  int64_t n = 0;
  for (int64_t c : counts) {
    if (c < 0) {
      return false;
    }
    n += c;
  }
  return n > 0;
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
  if (!Usable(counts)) {
    return 0;
  }
  const Pdf pdf = PdfOf(counts);
  std::vector<double> q0, q1;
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
  double llr = 0;
  for (size_t i = 0; i < pdf.p.size(); ++i) {
    llr += pdf.p[i] * (std::log(q1[i]) - std::log(q0[i]));
  }
  return Total(counts) * llr;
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
  const double half = boost::math::quantile(boost::math::normal(), 0.975) * std::sqrt(var / units);
  auto nelo = [&](double s) { return (s - 0.5) / sigma_match * kNeloPerT; };
  // A score at or past 0 or 1 has an infinite Elo: the figures stop at
  // +-1000, as fishtest's do.
  auto elo = [](double s) {
    return std::clamp(EloOfScore(std::clamp(s, 1e-12, 1 - 1e-12)), -kEloClamp, kEloClamp);
  };
  for (int64_t c : counts) {
    e.units += c;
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
