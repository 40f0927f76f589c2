// SequentialSpec: a batch's "sequential" section, a test that stops the
// batch's matches once their answer is clear (analysis/sprt.h has the
// statistics, orchestrator/sequential.h the bookkeeping).
//
//   "sequential": {"test": "head_to_head", "candidate": "Cyrus2018", "baseline": "Cyrus2017",
//                  "elo0": 0, "elo1": 50, "elo_model": "logistic",   // optional (logistic)
//                  "alpha": 0.05, "beta": 0.05}                       // optional (0.05 each)
//   "sequential": {"test": "common_opponents", "candidate": "Cyrus2018",
//                  "baseline": "Cyrus2017", "goals0": 0, "goals1": 0.5, "alpha": ..., "beta": ...}
//   ... "after_training": true}   // optional (false): the phase the test covers
//
// Head to head, the test plays the matchups between the candidate and the
// baseline; its unit is one round of one of them: a pair of matches with the
// sides swapped (the pentanomial model) when they swap sides, else a single
// match (the trinomial model), and they must all do the same.
//
// Against common opponents, every other team O that plays the candidate must
// play the baseline too, in one matchup each with the same rounds and
// swap_sides; a unit is round r of O for both, valued at the candidate's goal
// difference against O minus the baseline's (per match). Matchups between
// the candidate and the baseline themselves are not in this test.
//
// A test covers the matchups of one phase: those queued at submission, or
// with "after_training": true those played after training (with the fresh
// models, the Table 3 of a study: the phase-1 matchups that built the
// datasets are then outside the test, whoever plays in them). Its maximum
// is the matches of its matchups.
//
// Limits: elo0 < elo1 within +-kMaxSequentialElo, goals0 < goals1 within
// +-kMaxSequentialGoals; bounds far outside any two teams' difference are
// typing errors. Both Elo models take the same range, because both can
// represent every bound in it: a logistic bound is a mean score strictly
// inside (0, 1) (1 - 1e-5 at 2000); a normalised one is a t-value,
// (mean - 1/2) / sigma = nelo ln 10 / 800 per match (5.76 at 2000, and
// sqrt(2) times that for a pair), and every finite t-value is the t-value
// of a distribution with every bin above 0 (mass 1 - e on the top score
// and e / k on each other bin gives t -> infinity as e -> 0, and t is
// continuous), so the likelihood has its maximum under every hypothesis
// and analysis/sprt.h finds it (the wide intervals that used to stop
// fishtest's iteration included, as [0, 300] normalised on pairs).
#ifndef KICKOFF_CORE_SEQUENTIAL_SPEC_H_
#define KICKOFF_CORE_SEQUENTIAL_SPEC_H_

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/enums.h"
#include "core/strict_json.h"

namespace kickoff {

struct MatchupSpec;
struct BatchSpec;

inline constexpr double kMaxSequentialElo = 2000;
inline constexpr double kMaxSequentialGoals = 50;

enum class SequentialTest { kHeadToHead, kCommonOpponents };
std::string_view Name(SequentialTest t);

struct SequentialSpec {
  SequentialTest test = SequentialTest::kHeadToHead;
  std::string candidate;
  std::string baseline;
  double alpha = 0.05;  // the chance of accepting H1 when H0 holds
  double beta = 0.05;   // the chance of accepting H0 when H1 holds
  // Head to head: the candidate's Elo over the baseline under H0 and H1.
  double elo0 = 0;
  double elo1 = 0;
  EloModel elo_model = EloModel::kLogistic;
  // Common opponents: the change in goal difference per match under H0, H1.
  double goals0 = 0;
  double goals1 = 0;
  // The test covers the matchups played after training, not those before.
  bool after_training = false;

  nlohmann::json ToJson() const;
};

// Reads the section at "/sequential" (the checks of the section alone).
SequentialSpec ReadSequential(const nlohmann::json& section, Diagnostics& diag);

// Which matchups make up a test's units.
struct SequentialLayout {
  struct Part {
    std::string opponent;    // head to head: the baseline
    int64_t candidate = -1;  // matchup index; head to head: the matchup
    int64_t baseline = -1;   // matchup index; head to head: -1
  };
  std::vector<Part> parts;
  bool pairs = false;   // the matchups swap sides
  int64_t units = 0;    // planned units
  int64_t matches = 0;  // planned matches
  int64_t matches_per_unit = 0;

  // The part a matchup belongs to, or -1.
  int64_t PartOf(int64_t matchup) const;
};

// The layout of spec.sequential against spec's matchups; problems go to
// diag at "/sequential" (and the layout is then partial).
SequentialLayout LayoutSequential(const BatchSpec& spec, Diagnostics& diag);

}  // namespace kickoff

#endif  // KICKOFF_CORE_SEQUENTIAL_SPEC_H_
