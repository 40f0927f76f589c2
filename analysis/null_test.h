// Null tests (A/A tests): a team against itself under another name, in
// pairs of matches with the sides swapped, to check that a setup favours
// neither the team listed first nor the left side (README, "Null tests").
//
// A pair is the unit: the first-listed team's points when it played left and
// when it played right (win 1, draw 0.5, loss 0). Its share of the pair's
// points is (when_left + when_right) / 2, the left side's (when_left + 1 -
// when_right) / 2. Each share is the mean over the pairs, with a normal
// interval at kNullTestLevel from the pairs' sample variance (n - 1): pairs
// are independent of each other, the two matches of a pair need not be,
// which is how fishtest and fastchess take a pentanomial error. A fair
// setup has 0.5 in both intervals; the first-listed team's Elo (95%, from
// the pentanomial counts, EstimateElo) and the correlation of the two
// results within a pair are reported beside them. Pure functions, no state.
#ifndef KICKOFF_ANALYSIS_NULL_TEST_H_
#define KICKOFF_ANALYSIS_NULL_TEST_H_

#include <cstdint>
#include <vector>

#include "analysis/sprt.h"

namespace kickoff::analysis {

// The level of a null test's intervals, and the pairs it needs to say
// anything (fewer give no verdict).
inline constexpr double kNullTestLevel = 0.99;
inline constexpr int64_t kNullTestMinPairs = 10;

// A mean with its two-sided normal interval.
struct MeanInterval {
  int64_t n = 0;
  double mean = 0, low = 0, high = 0;

  bool Contains(double x) const { return low <= x && x <= high; }
};

// The mean of the values summed in m, with the normal interval at `level`
// (in (0, 1)) from their sample variance: mean ± z · s / √n. The mean
// itself for n < 2; all zeros for n = 0.
MeanInterval NormalMeanInterval(const Moments& m, double level);

// Pearson's correlation of pairs (x, y), with the two-sided p of r under no
// correlation (r √n about standard normal). Undefined (r 0, p 1) below 3
// pairs or when x or y does not vary.
class Correlation {
 public:
  void Add(double x, double y);
  int64_t n() const { return n_; }
  bool Defined() const;
  double R() const;
  double P() const;

 private:
  int64_t n_ = 0;
  double sx_ = 0, sy_ = 0, sxy_ = 0, sxx_ = 0, syy_ = 0;
};

// One pair of a null test: the first-listed team's points in each match.
struct PairPoints {
  double when_left = 0.5;
  double when_right = 0.5;
};

enum class NullVerdict { kTooFew, kFair, kBiased };

struct NullTestFigures {
  int64_t pairs = 0;
  int64_t wins = 0, draws = 0, losses = 0;     // the first-listed team's, in the pairs
  ScoreCounts pentanomial = {0, 0, 0, 0, 0};   // its pair scores, LL, LD, DD + WL, WD, WW
  MeanInterval first;                          // its share of the points, kNullTestLevel
  MeanInterval left;                           // the left side's share, kNullTestLevel
  EloEstimate elo;                             // the first-listed team's, 95%
  Correlation within_pair;                     // when_left against when_right
  bool first_outside = false;                  // 0.5 outside `first`
  bool left_outside = false;                   // 0.5 outside `left`
  NullVerdict verdict = NullVerdict::kTooFew;  // kTooFew below kNullTestMinPairs pairs
};

// Points other than 0, 0.5 and 1 are taken as they are (a caller's bug,
// not a crash).
NullTestFigures NullTestOf(const std::vector<PairPoints>& pairs);

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_NULL_TEST_H_
