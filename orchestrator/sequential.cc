#include "orchestrator/sequential.h"

#include <string>

#include "core/strict_json.h"

namespace kickoff::orchestrator {
namespace {

using nlohmann::json;

std::optional<analysis::Verdict> ParseVerdict(std::string_view s) {
  if (s == "H0") {
    return analysis::Verdict::kH0;
  }
  if (s == "H1") {
    return analysis::Verdict::kH1;
  }
  return std::nullopt;
}

}  // namespace

json SequentialDecision::ToJson() const {
  return {{"verdict", std::string(analysis::Name(verdict))},
          {"llr", llr},
          {"lower", bounds.lower},
          {"upper", bounds.upper},
          {"units", units},
          {"matches", matches}};
}

Result<SequentialDecision> SequentialDecision::FromJson(const json& j, std::string_view source) {
  Diagnostics diag(std::string{source});
  ObjectReader r(j, "", diag);
  SequentialDecision d;
  std::string verdict;
  if (r.String("verdict", &verdict, true)) {
    if (std::optional<analysis::Verdict> v = ParseVerdict(verdict)) {
      d.verdict = *v;
    } else {
      diag.Add("/verdict", "must be \"H0\" or \"H1\"");
    }
  }
  r.Number("llr", &d.llr, true);
  r.Number("lower", &d.bounds.lower, true);
  r.Number("upper", &d.bounds.upper, true);
  r.Int("units", &d.units, true);
  r.Int("matches", &d.matches, true);
  r.Finish();
  if (!diag.empty()) {
    return diag.ToStatus();
  }
  return d;
}

SequentialTracker::SequentialTracker(const BatchSpec& spec)
    : spec_(*spec.sequential), matchups_(spec.matchups) {
  Diagnostics ignored("spec");  // the spec was validated at submission
  layout_ = LayoutSequential(spec, ignored);
  bounds_ = analysis::WaldBounds(spec_.alpha, spec_.beta);
  counts_.assign(layout_.pairs ? 5 : 3, 0);
  for (const MatchSpec& m : ExpandBatch(spec)) {
    if (layout_.PartOf(m.matchup) >= 0) {
      indexes_.push_back(m.index);
    }
  }
}

int SequentialTracker::SlotOf(const MatchSpec& match, int64_t part) const {
  const SequentialLayout::Part& p = layout_.parts[static_cast<size_t>(part)];
  const int side = match.matchup == p.baseline ? 1 : 0;  // head to head: always 0
  return layout_.pairs ? 2 * side + (match.swapped ? 1 : 0) : side;
}

std::optional<SequentialDecision> SequentialTracker::Add(const MatchSpec& match, int64_t left_goals,
                                                         int64_t right_goals) {
  const int64_t part = layout_.PartOf(match.matchup);
  if (part < 0) {
    return std::nullopt;
  }
  Unit& unit = pending_[{part, match.round}];
  if (unit.slots.empty()) {
    unit.slots.resize(static_cast<size_t>(layout_.matches_per_unit));
  }
  Slot& slot = unit.slots[static_cast<size_t>(SlotOf(match, part))];
  if (slot.filled) {
    return std::nullopt;
  }
  const SequentialLayout::Part& p = layout_.parts[static_cast<size_t>(part)];
  const std::string& own_team = match.matchup == p.baseline ? spec_.baseline : spec_.candidate;
  const bool own_left = match.left == own_team;
  slot = {true, own_left ? left_goals : right_goals, own_left ? right_goals : left_goals};
  ++matches_completed_;
  for (const Slot& s : unit.slots) {
    if (!s.filled) {
      return std::nullopt;
    }
  }
  Count(unit);
  pending_.erase({part, match.round});
  if (decision_) {
    return std::nullopt;
  }
  const double llr = Llr();
  const analysis::Verdict verdict = analysis::VerdictOf(llr, bounds_);
  const bool too_few =
      spec_.test == SequentialTest::kCommonOpponents && units_ < analysis::kMeanTestMinUnits;
  if (verdict == analysis::Verdict::kContinue || too_few) {
    return std::nullopt;
  }
  decision_ = SequentialDecision{verdict, llr, bounds_, units_, units_ * layout_.matches_per_unit};
  return decision_;
}

void SequentialTracker::Count(const Unit& unit) {
  ++units_;
  if (spec_.test == SequentialTest::kHeadToHead) {
    int64_t bin = 0;  // twice the unit's score
    for (const Slot& s : unit.slots) {
      const int64_t score2 = s.own > s.opp ? 2 : s.own == s.opp ? 1 : 0;
      bin += score2;
      (score2 == 2 ? wins_ : score2 == 1 ? draws_ : losses_) += 1;
    }
    ++counts_[static_cast<size_t>(bin)];
    llr_path_.push_back(Llr());
    return;
  }
  // Common opponents: slots [0, half) are the candidate's, the rest the
  // baseline's, all against the same opponent in the same round.
  const size_t half = unit.slots.size() / 2;
  double candidate = 0, baseline = 0;
  for (size_t i = 0; i < unit.slots.size(); ++i) {
    const double gd = static_cast<double>(unit.slots[i].own - unit.slots[i].opp);
    (i < half ? candidate : baseline) += gd / static_cast<double>(half);
  }
  diffs_.Add(candidate - baseline);
  llr_path_.push_back(Llr());
}

double SequentialTracker::Llr() const {
  if (spec_.test == SequentialTest::kHeadToHead) {
    return analysis::EloLlr(counts_, spec_.elo0, spec_.elo1, spec_.elo_model);
  }
  return analysis::MeanLlr(diffs_, spec_.goals0, spec_.goals1);
}

SequentialStatus SequentialTracker::Status() const {
  SequentialStatus s;
  s.test = spec_.test;
  s.bounds = bounds_;
  s.llr = Llr();
  s.units = units_;
  s.units_planned = layout_.units;
  s.matches_counted = units_ * layout_.matches_per_unit;
  s.matches_planned = layout_.matches;
  s.matches_completed = matches_completed_;
  s.counts = counts_;
  s.wins = wins_;
  s.draws = draws_;
  s.losses = losses_;
  s.elo = analysis::EstimateElo(counts_);
  s.diffs = diffs_;
  s.goals = analysis::EstimateMean(diffs_);
  s.decision = decision_;
  s.llr_path = llr_path_;
  return s;
}

}  // namespace kickoff::orchestrator
