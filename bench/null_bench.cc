// The null study: A/A batches on minisim, a team against itself under two
// names, to check that the pipeline's matches behave as the statistics
// assume (independent draws, no favoured team or side).
//
// Each batch is what `kickoff run` plays for a head-to-head spec of
// rounds pairs with swap_sides: its matches, seeds and sides come from
// ExpandBatch (core/match_spec.h) with the batch's seed, and each match is
// played by sim/local/local_match.h, the game minisim and two minisim-teams
// play from those seeds (player::random_seed and each team's --seed, as the
// registry's argv passes them), in one process. Batch seeds 1..B, short
// matches (halves of kShortHalf seconds) unless said otherwise.
//
// Sizes (environment): NULL_BENCH_BATCHES (60) batches of NULL_BENCH_ROUNDS
// (50) pairs a style, NULL_BENCH_FULL_PAIRS (100) pairs of full matches,
// NULL_BENCH_SPRT_TESTS (1000) sequential tests. A 600-cycle match costs
// about 0.02 CPU-s and a full one 0.2: on an idle 2-core machine the four
// styles take about 8 minutes and the 1000 tests about 30 (76 matches a test).
//
// Figures per style: the first-listed team's and the left side's points
// with 99% intervals, from all the batches' pairs as `kickoff report null`
// takes them from one batch's (analysis/null_test.h); the overdispersion test: the batches'
// z-scores of the first-listed team's points, squared and summed, against chi-square with B degrees
// of freedom (z from the spread of independent matches, and from that of independent pairs); the
// correlation of the first-listed team's two results within a pair, and of neighbouring rounds'
// pair scores; for short and full matches: draws, goals and the left side's points. Then the
// false-H1 rate of the shipped sequential example, an A/A test (configs/
// matchups/sprt-cyrus2018-vs-cyrus2017.json: Cyrus2018 without a model is
// Cyrus2017; head to head, [0, 50] logistic, alpha = beta = 0.05),
// each test a batch of its own seed decided by orchestrator/sequential.h's
// tracker, the rule kickoffd decides with, on these matches.
#include <benchmark/benchmark.h>

#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "analysis/null_test.h"
#include "analysis/stats.h"
#include "bench/headline.h"
#include "core/batch_spec.h"
#include "core/match_spec.h"
#include "orchestrator/sequential.h"
#include "sim/local/local_match.h"

namespace {

using kickoff::BatchSpec;
using kickoff::MatchSpec;
using kickoff::MatchupSpec;

constexpr int kShortHalf = 30;  // seconds: 300 cycles a half, a tenth of a match

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoi(v) : fallback;
}

// One match of an A/A batch, from the first-listed team's view.
struct AaMatch {
  int64_t round = 0;
  bool first_left = true;
  double first_points = 0;  // 1, 0.5 or 0
  double left_points = 0;
  int goals_l = 0;
  int goals_r = 0;
};

BatchSpec AaSpec(uint64_t seed, int64_t rounds) {
  BatchSpec spec;
  spec.seed = seed;
  MatchupSpec m;
  m.left = "First";
  m.right = "Second";
  m.rounds = rounds;
  m.swap_sides = true;
  spec.matchups.push_back(m);
  return spec;
}

double Points(int own, int opp) { return own > opp ? 1.0 : own == opp ? 0.5 : 0.0; }

AaMatch PlayAa(const kickoff::sim::Style& style, const MatchSpec& m, int half_time) {
  kickoff::sim::LocalMatchConfig c;
  c.left = style;
  c.right = style;
  c.server_seed = m.seed;  // the worker's player::random_seed
  c.left_seed = m.seed;    // the registry's --seed {seed}
  c.right_seed = m.seed;
  c.world = kickoff::sim::MinisimProfileWorld(half_time);
  const kickoff::sim::LocalMatchResult r = kickoff::sim::PlayLocalMatch(c);
  AaMatch a;
  a.round = m.round;
  a.first_left = !m.swapped;
  a.left_points = Points(r.score_l, r.score_r);
  a.first_points = a.first_left ? a.left_points : 1.0 - a.left_points;
  a.goals_l = r.score_l;
  a.goals_r = r.score_r;
  return a;
}

std::vector<AaMatch> PlayAaBatch(const kickoff::sim::Style& style, uint64_t seed, int64_t rounds,
                                 int half_time) {
  std::vector<AaMatch> out;
  for (const MatchSpec& m : kickoff::ExpandBatch(AaSpec(seed, rounds))) {
    out.push_back(PlayAa(style, m, half_time));
  }
  return out;
}

using kickoff::analysis::Correlation;
using kickoff::analysis::Moments;
using kickoff::analysis::PairPoints;

double ChiSquareP(double x, double dof) {
  return boost::math::cdf(boost::math::complement(boost::math::chi_squared(dof), x));
}

// A/A batches of one style: the bias and dispersion figures, those of
// `kickoff report null` (analysis/null_test.h) over all the batches' pairs.
void AaStudy(benchmark::State& state, const std::string& style_name) {
  const kickoff::sim::Style style = *kickoff::sim::FindStyle(style_name);
  const int batches = EnvInt("NULL_BENCH_BATCHES", 60);
  const int64_t rounds = EnvInt("NULL_BENCH_ROUNDS", 50);
  std::vector<std::vector<AaMatch>> all;
  for (auto _ : state) {
    for (int b = 1; b <= batches; ++b) {
      all.push_back(PlayAaBatch(style, static_cast<uint64_t>(b), rounds, kShortHalf));
    }
  }
  std::vector<PairPoints> pairs;
  Moments match, pair;  // the first-listed team's points per match, and per pair
  Correlation neighbours;
  std::vector<double> batch_first;
  for (const auto& batch : all) {
    Moments bf;
    double previous_pair = -1;
    for (size_t i = 0; i + 1 < batch.size(); i += 2) {
      // ExpandBatch puts the two matches of a round next to each other.
      const AaMatch& a = batch[i].first_left ? batch[i] : batch[i + 1];
      const AaMatch& b = batch[i].first_left ? batch[i + 1] : batch[i];
      pairs.push_back({a.first_points, b.first_points});
      for (const AaMatch* m : {&a, &b}) {
        match.Add(m->first_points);
        bf.Add(m->first_points);
      }
      const double p = (a.first_points + b.first_points) / 2;
      pair.Add(p);
      if (previous_pair >= 0) {
        neighbours.Add(previous_pair, p);
      }
      previous_pair = p;
    }
    batch_first.push_back(bf.Mean());
  }
  // Each batch's z against the spread of independent matches (trinomial)
  // and of independent pairs (pentanomial), around the null's 0.5.
  const double matches = 2.0 * static_cast<double>(rounds);
  double chi_tri = 0, chi_pent = 0;
  for (double f : batch_first) {
    chi_tri += (f - 0.5) * (f - 0.5) / (match.Variance() / matches);
    chi_pent += (f - 0.5) * (f - 0.5) / (pair.Variance() / static_cast<double>(rounds));
  }
  const kickoff::analysis::NullTestFigures f = kickoff::analysis::NullTestOf(pairs);
  const double dof = static_cast<double>(batch_first.size());
  auto& c = state.counters;
  c["batches"] = dof;
  c["matches a batch"] = matches;
  c["% first-listed points"] = 100 * f.first.mean;
  c["% first-listed 99% half-interval (pairs)"] = 100 * (f.first.high - f.first.mean);
  c["% left-side points"] = 100 * f.left.mean;
  c["% left-side 99% half-interval (pairs)"] = 100 * (f.left.high - f.left.mean);
  c["chi2/dof, z of independent matches"] = chi_tri / dof;
  c["p of chi2, independent matches"] = ChiSquareP(chi_tri, dof);
  c["chi2/dof, z of independent pairs"] = chi_pent / dof;
  c["p of chi2, independent pairs"] = ChiSquareP(chi_pent, dof);
  c["correlation within a pair"] = f.within_pair.R();
  c["p of correlation within a pair"] = f.within_pair.P();
  c["correlation of neighbouring rounds"] = neighbours.R();
  c["p of correlation of neighbouring rounds"] = neighbours.P();
}

void AaCyrus2017(benchmark::State& s) { AaStudy(s, "cyrus2017"); }
void AaHelios2017(benchmark::State& s) { AaStudy(s, "helios2017"); }
void AaGliders2016(benchmark::State& s) { AaStudy(s, "gliders2016"); }
void AaOxsy2017(benchmark::State& s) { AaStudy(s, "oxsy2017"); }
BENCHMARK(AaCyrus2017)->Name("null.aa_cyrus2017")->Iterations(1)->UseRealTime();
BENCHMARK(AaHelios2017)->Name("null.aa_helios2017")->Iterations(1)->UseRealTime();
BENCHMARK(AaGliders2016)->Name("null.aa_gliders2016")->Iterations(1)->UseRealTime();
BENCHMARK(AaOxsy2017)->Name("null.aa_oxsy2017")->Iterations(1)->UseRealTime();

// Short against full matches of Cyrus2017 against itself: how the result
// statistics that the tests see change with the length.
void MatchLength(benchmark::State& state, int half_time, int pairs) {
  const kickoff::sim::Style style = *kickoff::sim::FindStyle("cyrus2017");
  Moments draws, goals, left;
  for (auto _ : state) {
    for (const AaMatch& m : PlayAaBatch(style, 7, pairs, half_time)) {
      draws.Add(m.goals_l == m.goals_r ? 1 : 0);
      goals.Add(m.goals_l + m.goals_r);
      left.Add(m.left_points);
    }
  }
  auto& c = state.counters;
  c["matches"] = static_cast<double>(draws.n);
  c["% draws"] = 100 * draws.Mean();
  c["goals a match"] = goals.Mean();
  c["% left-side points"] = 100 * left.Mean();
  const kickoff::analysis::MeanInterval l = NormalMeanInterval(left, 0.99);
  c["% left-side 99% half-interval"] = 100 * (l.high - l.mean);
}

void ShortMatches(benchmark::State& s) { MatchLength(s, kShortHalf, 1000); }
void FullMatches(benchmark::State& s) { MatchLength(s, 300, EnvInt("NULL_BENCH_FULL_PAIRS", 100)); }
BENCHMARK(ShortMatches)->Name("null.cyrus2017_short_matches")->Iterations(1)->UseRealTime();
BENCHMARK(FullMatches)->Name("null.cyrus2017_full_matches")->Iterations(1)->UseRealTime();

// The shipped A/A sequential test, many times: each a batch of its own seed
// played match by match in the batch's order until the tracker decides.
void SequentialAa(benchmark::State& state) {
  const int tests = EnvInt("NULL_BENCH_SPRT_TESTS", 1000);
  auto spec = kickoff::LoadBatchSpec(KICKOFF_SOURCE_DIR
                                     "/configs/matchups/sprt-cyrus2018-vs-cyrus2017.json");
  if (!spec.ok()) {
    state.SkipWithError(spec.status().ToString().c_str());
    return;
  }
  const kickoff::sim::Style style = *kickoff::sim::FindStyle("cyrus2017");
  int h1 = 0, h0 = 0;
  double matches = 0;
  for (auto _ : state) {
    for (int t = 1; t <= tests; ++t) {
      BatchSpec s = *spec;
      s.seed = 100000 + static_cast<uint64_t>(t);
      kickoff::orchestrator::SequentialTracker tracker(s);
      for (const MatchSpec& m : kickoff::ExpandBatch(s)) {
        const AaMatch a = PlayAa(style, m, kShortHalf);
        ++matches;
        if (auto d = tracker.Add(m, a.goals_l, a.goals_r)) {
          (d->verdict == kickoff::analysis::Verdict::kH1 ? h1 : h0) += 1;
          break;
        }
      }
    }
  }
  const double n = tests, p = h1 / n;
  auto& c = state.counters;
  c["tests"] = n;
  const kickoff::analysis::Interval wilson = kickoff::analysis::Wilson(h1, tests);
  c["% false H1 (alpha 5%)"] = 100 * p;
  c["% false H1, 95% interval low"] = 100 * wilson.low;
  c["% false H1, 95% interval high"] = 100 * wilson.high;
  c["% H0"] = 100 * h0 / n;
  c["matches a test (mean)"] = matches / n;
}
BENCHMARK(SequentialAa)->Name("null.sequential_aa_cyrus2017")->Iterations(1)->UseRealTime();

}  // namespace

KICKOFF_BENCHMARK_MAIN();
