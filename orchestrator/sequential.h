// The bookkeeping of a batch's sequential test (core/sequential_spec.h):
// which completed matches make a unit, the test's statistics after each
// unit in the order units complete, and the decision, taken the first time
// the LLR reaches a bound. Pure: the coordinator feeds it the batch's
// completed matches (live as they complete, or replayed from the store in
// the order they completed after a restart) and stores the decision.
//
// A unit is complete once every one of its matches has completed (outcome
// completed; invalid and failed matches leave it incomplete until a retry
// completes them). Units completed after the decision still count in
// Status() (the report shows every match played) but the decision keeps
// the units it was taken on. A common-opponent test decides from its
// analysis::kMeanTestMinUnits-th unit on.
#ifndef KICKOFF_ORCHESTRATOR_SEQUENTIAL_H_
#define KICKOFF_ORCHESTRATOR_SEQUENTIAL_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <utility>
#include <vector>

#include "analysis/sprt.h"
#include "core/batch_spec.h"
#include "core/match_spec.h"
#include "core/status.h"

namespace kickoff::orchestrator {

// What a test decided, once: H0 or H1, on how many units.
struct SequentialDecision {
  analysis::Verdict verdict = analysis::Verdict::kContinue;
  double llr = 0;
  analysis::LlrBounds bounds;
  int64_t units = 0;
  int64_t matches = 0;  // the matches of those units

  nlohmann::json ToJson() const;
  static Result<SequentialDecision> FromJson(const nlohmann::json& j, std::string_view source);
};

// The test as it stands.
struct SequentialStatus {
  SequentialTest test = SequentialTest::kHeadToHead;
  analysis::LlrBounds bounds;
  double llr = 0;
  int64_t units = 0;          // complete units counted
  int64_t units_planned = 0;  // at most
  int64_t matches_counted = 0;
  int64_t matches_planned = 0;
  int64_t matches_completed = 0;  // the test's matches added, in units or not
  // Head to head: counts of unit scores (3 or 5 bins) and match results.
  analysis::ScoreCounts counts;
  int64_t wins = 0, draws = 0, losses = 0;
  analysis::EloEstimate elo;
  // Common opponents: the units' goal differences.
  analysis::Moments diffs;
  analysis::MeanEstimate goals;
  std::optional<SequentialDecision> decision;
  // The LLR after each counted unit, in the order they completed.
  std::vector<double> llr_path;
};

class SequentialTracker {
 public:
  // spec.sequential must be set and valid for spec.
  explicit SequentialTracker(const BatchSpec& spec);

  // A completed match of the batch and its score. Returns the decision when
  // it is taken now (at most once); matches outside the test, and a match
  // added twice, change nothing.
  std::optional<SequentialDecision> Add(const MatchSpec& match, int64_t left_goals,
                                        int64_t right_goals);

  // A decision stored before (it stands, whatever the replay finds).
  void Restore(const SequentialDecision& decision) { decision_ = decision; }
  const std::optional<SequentialDecision>& decision() const { return decision_; }

  SequentialStatus Status() const;

  // The indexes of the test's matches: those a decision stops.
  const std::vector<int64_t>& MatchIndexes() const { return indexes_; }

 private:
  struct Slot {
    bool filled = false;
    int64_t own = 0;  // goals of the candidate (or baseline) in this match
    int64_t opp = 0;
  };
  struct Unit {
    std::vector<Slot> slots;
  };
  // The slot of a match in its unit (-1: not in the test).
  int SlotOf(const MatchSpec& match, int64_t part) const;
  void Count(const Unit& unit);
  double Llr() const;

  SequentialSpec spec_;
  SequentialLayout layout_;
  std::vector<MatchupSpec> matchups_;
  std::vector<int64_t> indexes_;
  analysis::LlrBounds bounds_;
  std::map<std::pair<int64_t, int64_t>, Unit> pending_;  // by (part, round)
  int64_t units_ = 0;
  int64_t matches_completed_ = 0;
  analysis::ScoreCounts counts_;
  int64_t wins_ = 0, draws_ = 0, losses_ = 0;
  analysis::Moments diffs_;
  std::vector<double> llr_path_;
  std::optional<SequentialDecision> decision_;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_SEQUENTIAL_H_
