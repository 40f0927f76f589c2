// Sequential tests: stop a comparison of two teams as soon as its answer is
// clear, as chess-engine testing does (fishtest, fastchess).
//
// Head to head, a match scores 1 for the candidate's win, 0.5 for a draw and
// 0 for a loss; two matches with the sides swapped make a pair, scoring 0,
// 0.5, 1, 1.5 or 2. Counts of these unit scores (3 bins for single matches,
// the trinomial model; 5 for pairs, the pentanomial one) are all a test
// needs. EloLlr() is the generalised log-likelihood ratio (GSPRT) of H1
// (Elo = elo1) against H0 (Elo = elo0) with every other parameter of the
// distribution at its maximum-likelihood value under each hypothesis
// (M. Van den Bergh, "support_MLE_multinomial" and "normalized_elo_practical",
// as fishtest's LLRcalc computes it). The test accepts H1 once the LLR
// reaches log((1 - beta) / alpha) and H0 once it falls to
// log(beta / (1 - alpha)) (Wald's bounds).
//
// Against common opponents, a unit is one round of one opponent for both the
// candidate and the baseline, and its value the candidate's goal difference
// minus the baseline's (per match). MeanLlr() is the GSPRT of H1 (mean =
// mu1) against H0 (mean = mu0) on the normal model with the variance unknown:
// (n / 2) log(s0² / s1²), si² the mean squared deviation from mu_i. It
// assumes the units independent, with a distribution close enough to normal
// for the sample sizes the test stops at (goal differences are sums of many
// small chances; see README "Sequential tests").
//
// Zero counts are replaced by 0.001 before an LLR is computed (fishtest's
// regularisation), and before an estimate when the sample has no spread, so
// that one-sided samples give finite figures; past a million units every
// bin counts at least 1e-9 of the units (no probability below what the
// root finding separates in doubles). Pure functions, no state;
// distributions and root finding from Boost.Math.
//
// Nothing here throws, and every figure is finite, for any counts (zeros,
// up to INT64_MAX), any bounds and any moments (tests/fuzz/
// sequential_fuzz.cc): Boost.Math reports through its ignore_error
// policies and every bracket is checked before a root is sought. The
// normalised model's maximum likelihood under a t-value constraint (see
// core/sequential_spec.h for why it exists for every bound the spec takes)
// is fishtest's fixed-point iteration ("normalized_elo_practical" 4.1)
// where that converges, as it does for the narrow intervals fishtest runs;
// from about t = 0.9 (normalised Elo 300 per match, 230 per pair) the
// iteration's first step has no solution, and the maximum is then the best
// stationary point of the likelihood on the constraint, found by a scan of
// the mean (ScanWithTValue in sprt.cc, checked against a brute-force
// search in tests/unit/analysis/sprt_test.cc). Should neither find one
// (never seen in the fuzzing), EloLlr() answers 0: no evidence, so the test
// continues rather than decide on a figure it could not compute.
#ifndef KICKOFF_ANALYSIS_SPRT_H_
#define KICKOFF_ANALYSIS_SPRT_H_

#include <cstdint>
#include <string_view>
#include <vector>

#include "core/enums.h"

namespace kickoff::analysis {

// Counts of unit scores, lowest first: {losses, draws, wins} for single
// matches; {LL, LD, DD + WL, WD, WW} for pairs.
using ScoreCounts = std::vector<int64_t>;

// EloModel (core/enums.h): in logistic Elo a score s is
// 1 / (1 + 10^(-elo / 400)); normalised Elo scales the score's t-value,
// (s - 1/2) / sigma per match, by 800 / ln 10, so that its bounds mean the
// same number of matches whatever the draw rate.

// Wald's bounds for error rates alpha (false H1) and beta (false H0).
struct LlrBounds {
  double lower = 0;  // log(beta / (1 - alpha)): at or below it, H0
  double upper = 0;  // log((1 - beta) / alpha): at or above it, H1
};
LlrBounds WaldBounds(double alpha, double beta);

enum class Verdict { kContinue, kH0, kH1 };
std::string_view Name(Verdict v);
Verdict VerdictOf(double llr, const LlrBounds& bounds);

// The GSPRT log-likelihood ratio of elo1 against elo0 for counts of 3 or 5
// bins (0 when there are none, or a count is negative). Bounds are taken
// within +-kMaxSequentialElo (core/sequential_spec.h), the spec's limit;
// non-finite bounds give 0.
double EloLlr(const ScoreCounts& counts, double elo0, double elo1, EloModel model);

// The Elo difference the counts show, with 95% intervals from the normal
// approximation of the mean score (as fastchess prints them): logistic
// (within +-1000, as fishtest clamps it: a score of 0 or 1 has no finite
// Elo) and normalised, and the likelihood of superiority (the probability
// that the candidate is the stronger).
struct EloEstimate {
  int64_t units = 0;
  double score = 0.5;  // mean score per match, in [0, 1]
  double elo = 0, elo_low = 0, elo_high = 0;
  double nelo = 0, nelo_low = 0, nelo_high = 0;
  double los = 0.5;
};
EloEstimate EstimateElo(const ScoreCounts& counts);

// Running sums of unit values (goal differences).
struct Moments {
  int64_t n = 0;
  double sum = 0;
  double sum_sq = 0;

  void Add(double x) {
    ++n;
    sum += x;
    sum_sq += x * x;
  }
  double Mean() const { return n > 0 ? sum / static_cast<double>(n) : 0; }
  // The mean squared deviation from the mean (divided by n).
  double Variance() const;
};

// The GSPRT log-likelihood ratio of mean mu1 against mu0 (0 for n < 2).
double MeanLlr(const Moments& m, double mu0, double mu1);

// A mean test decides from its 10th unit on: the variance of fewer units is
// too often far below the true one, and the plain test then overshoots its
// error rates (6.9% false H0 and 6.4% false H1 for a nominal 5% in the
// simulation benchmark, bench/sprt_bench.cc, sprt.*_deciding_from_unit_1;
// 5.1% and 5.0% with these 10 units, for 3% more matches).
inline constexpr int64_t kMeanTestMinUnits = 10;

// The mean with its 95% t interval (the mean itself for n < 2).
struct MeanEstimate {
  int64_t n = 0;
  double mean = 0, low = 0, high = 0;
};
MeanEstimate EstimateMean(const Moments& m);

// Logistic Elo of a mean score in (0, 1), and back.
double EloOfScore(double score);
double ScoreOfElo(double elo);

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_SPRT_H_
