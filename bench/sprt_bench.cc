// The sequential tests' error rates and costs, measured by simulation: 10,000
// tests at the true value of H0 and 10,000 at H1 for each model, each drawn
// match by match until the test decides or reaches its maximum, decided by
// the functions kickoffd decides with (analysis/sprt.h, as
// orchestrator/sequential.cc calls them after every complete unit).
//
// Head to head (elo0 0, elo1 50 logistic, alpha = beta = 0.05, at most 1,000
// matches): each side scores Poisson goals, 1.5 a match between equal teams
// (minisim's close teams score 0.5-3.8, see README "Reports"), so about a
// quarter of the matches are draws, with a side advantage of 20% more goals
// for the team on the left, which makes the two matches of a pair
// negatively correlated as colours make them in chess. The candidate's
// strength is set so that its expected score is exactly that of elo0 or
// elo1. The pentanomial test counts pairs with the sides swapped; the
// trinomial one the same matches one at a time.
//
// Dependence within a pair (the null study's measured correlation of a
// team's two results in a pair, README "Null tests", put into the model):
// a latent shared by the two matches of a pair, the candidate's strength
// d + e in both, e ~ N(0, sd^2) drawn once a pair. sd is set so that the
// correlation of the candidate's two scores in a pair between equal teams
// is rho (computed exactly, by quadrature over e), and d so that its
// expected score over e is that of elo0 or elo1; rho = 0 is the
// independent model above, with the same random stream.
//
// Common opponents (goals0 0, goals1 0.5, at most 250 units = 1,000
// matches): three opponents in turn; the baseline scores Poisson goals at
// the rates of minisim's Cyrus2017 against Helios2017, Gliders2016 and
// Oxsy2017 (1.0-2.8, 1.5-0.5, 1.3-0.2, README "Reports"), or, for real
// matches, 2.5 a side (the full rcssserver 19 log of helios-base against
// itself in ../shared/data ended 1-4); the candidate's rates are moved so
// that its goal difference is the baseline's plus goals0 or goals1.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "analysis/sprt.h"
#include "bench/headline.h"

namespace {

using kickoff::EloModel;
using kickoff::analysis::EloLlr;
using kickoff::analysis::LlrBounds;
using kickoff::analysis::MeanLlr;
using kickoff::analysis::Moments;
using kickoff::analysis::ScoreCounts;
using kickoff::analysis::ScoreOfElo;
using kickoff::analysis::Verdict;
using kickoff::analysis::VerdictOf;
using kickoff::analysis::WaldBounds;

constexpr int kTests = 10'000;
constexpr double kAlpha = 0.05, kBeta = 0.05;
constexpr int kMaxMatches = 1'000;
constexpr double kGoals = 1.5;     // a side, a match, between equal teams
constexpr double kSideGain = 0.2;  // the left side's extra goals

// P(a Poisson(mean) variable = k), k = 0..n-1.
std::vector<double> PoissonPmf(double mean, int n) {
  std::vector<double> p(static_cast<size_t>(n));
  p[0] = std::exp(-mean);
  for (int k = 1; k < n; ++k) {
    p[static_cast<size_t>(k)] = p[static_cast<size_t>(k - 1)] * mean / k;
  }
  return p;
}

// The candidate's goal rates with strength d, on the left or the right.
std::array<double, 2> Rates(double d, bool left) {
  const double side = left ? 1 + kSideGain : 1 - kSideGain;
  return {kGoals * std::exp(d / 2) * side, kGoals * std::exp(-d / 2) * (2 - side)};
}

// The mean and second moment of the candidate's score in one match
// (win 1, draw 0.5, loss 0) with strength d on one side.
std::array<double, 2> ScoreMoments(double d, bool left) {
  const auto [mine, theirs] = Rates(d, left);
  const std::vector<double> a = PoissonPmf(mine, 40), b = PoissonPmf(theirs, 40);
  double m = 0, m2 = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) {
      const double x = i > j ? 1.0 : i == j ? 0.5 : 0.0;
      m += a[i] * b[j] * x;
      m2 += a[i] * b[j] * x * x;
    }
  }
  return {m, m2};
}

// A pair's shared latent e ~ N(0, sd^2) as quadrature nodes and weights.
struct Latent {
  double sd = 0;
  std::vector<double> e, w;
};
Latent LatentOf(double sd) {
  Latent l;
  l.sd = sd;
  if (sd == 0) {
    l.e = {0};
    l.w = {1};
    return l;
  }
  constexpr int kNodes = 81;  // z from -5 to 5
  double total = 0;
  for (int i = 0; i < kNodes; ++i) {
    const double z = -5 + 10.0 * i / (kNodes - 1);
    l.e.push_back(sd * z);
    l.w.push_back(std::exp(-z * z / 2));
    total += l.w.back();
  }
  for (double& w : l.w) {
    w /= total;
  }
  return l;
}

// The candidate's expected score over a pair of matches with strength d.
double PairScore(double d, const Latent& l) {
  double s = 0;
  for (size_t i = 0; i < l.e.size(); ++i) {
    s += l.w[i] * (ScoreMoments(d + l.e[i], true)[0] + ScoreMoments(d + l.e[i], false)[0]) / 2;
  }
  return s;
}

// The correlation of the candidate's two scores in a pair.
double PairCorrelation(double d, const Latent& l) {
  double ex = 0, ey = 0, exx = 0, eyy = 0, exy = 0;
  for (size_t i = 0; i < l.e.size(); ++i) {
    const auto x = ScoreMoments(d + l.e[i], true), y = ScoreMoments(d + l.e[i], false);
    ex += l.w[i] * x[0], ey += l.w[i] * y[0];
    exx += l.w[i] * x[1], eyy += l.w[i] * y[1];
    exy += l.w[i] * x[0] * y[0];  // independent given e
  }
  return (exy - ex * ey) / std::sqrt((exx - ex * ex) * (eyy - ey * ey));
}

// The latent's sd that gives equal teams a pair correlation of rho.
double SdForCorrelation(double rho) {
  if (rho == 0) {
    return 0;
  }
  double lo = 0, hi = 3;
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2;
    (PairCorrelation(0, LatentOf(mid)) < rho ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

// The strength whose expected score (over the latent) is that of `elo`.
double StrengthOf(double elo, const Latent& l) {
  const double target = ScoreOfElo(elo);
  double lo = -5, hi = 5;
  for (int i = 0; i < 100; ++i) {
    const double mid = (lo + hi) / 2;
    (PairScore(mid, l) < target ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

struct Outcome {
  Verdict verdict = Verdict::kContinue;
  int matches = 0;
};

struct Tally {
  std::vector<Outcome> runs;
  double Rate(Verdict v) const {
    return static_cast<double>(std::count_if(runs.begin(), runs.end(),
                                             [v](const Outcome& o) { return o.verdict == v; })) /
           static_cast<double>(runs.size());
  }
  double MeanMatches() const {
    double sum = 0;
    for (const Outcome& o : runs) {
      sum += o.matches;
    }
    return sum / static_cast<double>(runs.size());
  }
  double P95Matches() const {
    std::vector<int> m;
    for (const Outcome& o : runs) {
      m.push_back(o.matches);
    }
    std::nth_element(m.begin(), m.begin() + static_cast<long>(m.size() * 95 / 100), m.end());
    return m[m.size() * 95 / 100];
  }
};

// One match's score for the candidate, twice (0 loss, 1 draw, 2 win).
int PlayMatch(std::mt19937_64& rng, double d, bool left) {
  const auto [mine, theirs] = Rates(d, left);
  const int a = std::poisson_distribution<int>(mine)(rng);
  const int b = std::poisson_distribution<int>(theirs)(rng);
  return a > b ? 2 : a == b ? 1 : 0;
}

// A pair's latent (none at sd 0: the independent model's stream is kept).
double DrawLatent(std::mt19937_64& rng, double sd) {
  return sd > 0 ? std::normal_distribution<double>(0, sd)(rng) : 0;
}

Outcome HeadToHead(std::mt19937_64& rng, double strength, double sd, bool pairs,
                   const LlrBounds& bounds) {
  ScoreCounts counts(pairs ? 5 : 3, 0);
  Outcome o;
  while (o.matches < kMaxMatches && o.verdict == Verdict::kContinue) {
    const double d = strength + DrawLatent(rng, sd);
    const int first = PlayMatch(rng, d, true);
    if (pairs) {
      ++counts[static_cast<size_t>(first + PlayMatch(rng, d, false))];
      o.matches += 2;
    } else {
      // Single matches on alternating sides (the same matches as the pairs),
      // each counted and tested on its own.
      ++counts[static_cast<size_t>(first)];
      o.verdict = VerdictOf(EloLlr(counts, 0, 50, EloModel::kLogistic), bounds);
      ++o.matches;
      if (o.verdict != Verdict::kContinue) {
        break;
      }
      ++counts[static_cast<size_t>(PlayMatch(rng, d, false))];
      ++o.matches;
    }
    o.verdict = VerdictOf(EloLlr(counts, 0, 50, EloModel::kLogistic), bounds);
  }
  return o;
}

// Rates in percent: 10,000 tests measure a 5% rate to about +-0.43 (95%).
void ReportRates(benchmark::State& state, const Tally& at0, const Tally& at1) {
  state.counters["% false H1 at H0 (alpha 5%)"] = 100 * at0.Rate(Verdict::kH1);
  state.counters["% false H0 at H1 (beta 5%)"] = 100 * at1.Rate(Verdict::kH0);
  state.counters["% no decision at H0"] = 100 * at0.Rate(Verdict::kContinue);
  state.counters["% no decision at H1"] = 100 * at1.Rate(Verdict::kContinue);
  state.counters["matches at H0 (mean)"] = at0.MeanMatches();
  state.counters["matches at H0 (95th percentile)"] = at0.P95Matches();
  state.counters["matches at H1 (mean)"] = at1.MeanMatches();
  state.counters["matches at H1 (95th percentile)"] = at1.P95Matches();
}

void EloTest(benchmark::State& state, bool pairs, double rho = 0) {
  const LlrBounds bounds = WaldBounds(kAlpha, kBeta);
  const Latent latent = LatentOf(SdForCorrelation(rho));
  const double d0 = StrengthOf(0, latent), d1 = StrengthOf(50, latent);
  Tally at0, at1;
  for (auto _ : state) {
    std::mt19937_64 rng(pairs ? 2018 : 2017);
    for (int i = 0; i < kTests; ++i) {
      at0.runs.push_back(HeadToHead(rng, d0, latent.sd, pairs, bounds));
      at1.runs.push_back(HeadToHead(rng, d1, latent.sd, pairs, bounds));
    }
  }
  ReportRates(state, at0, at1);
  // The match model's draw rate, and the correlation of a pair's two
  // scores, between equal teams, as drawn.
  std::mt19937_64 rng(7);
  double draws = 0, sx = 0, sy = 0, sxy = 0, sxx = 0, syy = 0;
  const int n = 200'000;
  for (int i = 0; i < n; ++i) {
    const double d = d0 + DrawLatent(rng, latent.sd);
    const double x = PlayMatch(rng, d, true) / 2.0, y = PlayMatch(rng, d, false) / 2.0;
    draws += (x == 0.5) + (y == 0.5);
    sx += x, sy += y, sxy += x * y, sxx += x * x, syy += y * y;
  }
  const double cov = sxy / n - (sx / n) * (sy / n);
  const double vx = sxx / n - (sx / n) * (sx / n), vy = syy / n - (sy / n) * (sy / n);
  state.counters["% draws in the match model"] = 100 * draws / (2.0 * n);
  state.counters["correlation of a pair's two scores"] = cov / std::sqrt(vx * vy);
  state.counters["sd of the pair's latent"] = latent.sd;
}

void Pentanomial(benchmark::State& state) { EloTest(state, true); }
void Trinomial(benchmark::State& state) { EloTest(state, false); }
BENCHMARK(Pentanomial)->Name("sprt.pentanomial_elo_0_50")->Iterations(1)->UseRealTime();
BENCHMARK(Trinomial)->Name("sprt.trinomial_elo_0_50")->Iterations(1)->UseRealTime();

// The null study's correlation within a pair (cyrus2017: +0.03), the upper
// end of its 95% interval (3,000 pairs: +0.03 + 1.96 / sqrt(3000) = +0.066),
// and a pessimistic +0.1; each for both models.
BENCHMARK_CAPTURE(EloTest, pentanomial_rho_0_03, true, 0.03)
    ->Name("sprt.pentanomial_elo_0_50_pair_correlation_0.03")
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(EloTest, trinomial_rho_0_03, false, 0.03)
    ->Name("sprt.trinomial_elo_0_50_pair_correlation_0.03")
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(EloTest, pentanomial_rho_0_066, true, 0.066)
    ->Name("sprt.pentanomial_elo_0_50_pair_correlation_0.066")
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(EloTest, trinomial_rho_0_066, false, 0.066)
    ->Name("sprt.trinomial_elo_0_50_pair_correlation_0.066")
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(EloTest, pentanomial_rho_0_1, true, 0.1)
    ->Name("sprt.pentanomial_elo_0_50_pair_correlation_0.1")
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK_CAPTURE(EloTest, trinomial_rho_0_1, false, 0.1)
    ->Name("sprt.trinomial_elo_0_50_pair_correlation_0.1")
    ->Iterations(1)
    ->UseRealTime();

struct Opponent {
  double for_rate, against_rate;  // the baseline's goals for and against a match
};

// A unit of the common-opponent test: round r of `o` for both teams, sides
// swapped, the candidate's goal difference moved by `delta` a match.
double CommonUnit(std::mt19937_64& rng, const Opponent& o, double delta) {
  auto goals = [&](double mean) { return std::poisson_distribution<int>(mean)(rng); };
  const double share = delta / (o.for_rate + o.against_rate);
  const double cand_for = o.for_rate * (1 + share), cand_against = o.against_rate * (1 - share);
  double cand = 0, base = 0;
  for (int side = 0; side < 2; ++side) {
    cand += (goals(cand_for) - goals(cand_against)) / 2.0;
    base += (goals(o.for_rate) - goals(o.against_rate)) / 2.0;
  }
  return cand - base;
}

// min_units: the unit the test may decide from (kMeanTestMinUnits as
// kickoffd decides; 1 for the plain test, to show what that rule buys).
void CommonOpponents(benchmark::State& state, const std::vector<Opponent>& opponents,
                     int64_t min_units = kickoff::analysis::kMeanTestMinUnits) {
  const LlrBounds bounds = WaldBounds(kAlpha, kBeta);
  constexpr double kGoals0 = 0, kGoals1 = 0.5;
  constexpr int kMaxUnits = kMaxMatches / 4;
  Tally at0, at1;
  for (auto _ : state) {
    std::mt19937_64 rng(opponents.size() * 31 + 1);
    for (int i = 0; i < 2 * kTests; ++i) {
      const bool h1 = i % 2 == 1;
      Moments m;
      Outcome o;
      for (int u = 0; u < kMaxUnits && o.verdict == Verdict::kContinue; ++u) {
        m.Add(CommonUnit(rng, opponents[static_cast<size_t>(u) % opponents.size()],
                         h1 ? kGoals1 : kGoals0));
        o.matches += 4;
        o.verdict =
            m.n < min_units ? Verdict::kContinue : VerdictOf(MeanLlr(m, kGoals0, kGoals1), bounds);
      }
      (h1 ? at1 : at0).runs.push_back(o);
    }
  }
  ReportRates(state, at0, at1);
}

void CommonMinisim(benchmark::State& state) {
  CommonOpponents(state, {{1.0, 2.8}, {1.5, 0.5}, {1.3, 0.2}});
}
void CommonReal(benchmark::State& state) { CommonOpponents(state, {{2.5, 2.5}}); }
void CommonMinisimFromUnit1(benchmark::State& state) {
  CommonOpponents(state, {{1.0, 2.8}, {1.5, 0.5}, {1.3, 0.2}}, 1);
}
BENCHMARK(CommonMinisimFromUnit1)
    ->Name("sprt.common_opponents_goals_0_0.5_minisim_deciding_from_unit_1")
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(CommonMinisim)
    ->Name("sprt.common_opponents_goals_0_0.5_minisim")
    ->Iterations(1)
    ->UseRealTime();
BENCHMARK(CommonReal)->Name("sprt.common_opponents_goals_0_0.5_real")->Iterations(1)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
