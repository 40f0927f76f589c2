// The coordinator's side of sequential tests: the tracker of each batch
// (sequential.h), fed by completions and rebuilt from the store after a
// restart, the decision recorded once, and the view of ShowBatch.
#include <algorithm>
#include <tuple>

#include "core/failpoint.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/follow_ups.h"

namespace kickoff::orchestrator {
namespace {

using nlohmann::json;

// A completed match of a batch, as the replay orders it.
struct Completed {
  int64_t finished_at = 0;
  int64_t task = 0;
  MatchSpec match;
  int64_t left = 0, right = 0;
};

// The match of a stored payload (only that part: the rest was checked when
// the task was queued); nullopt when it does not read.
std::optional<MatchSpec> MatchOfPayload(const db::TaskRow& t) {
  Diagnostics diag("stored payload of task " + std::to_string(t.id));
  const json payload = json::parse(t.payload, nullptr, false);
  ObjectReader r(payload, "", diag);
  const json* m = r.Object("match", true);
  if (m == nullptr) {
    return std::nullopt;
  }
  MatchSpec match = ReadMatchSpec(*m, "/match", diag);
  if (!diag.empty()) {
    return std::nullopt;
  }
  return match;
}

std::string ModelOf(const SequentialSpec& s, bool pairs) {
  if (s.test == SequentialTest::kCommonOpponents) {
    return "normal";
  }
  return pairs ? "pentanomial" : "trinomial";
}

}  // namespace

Result<SequentialTracker*> Coordinator::TrackerOf(const db::BatchRow& b, int64_t now_ms) {
  if (auto it = trackers_.find(b.id); it != trackers_.end()) {
    return it->second.get();
  }
  KICKOFF_ASSIGN_OR_RETURN(std::shared_ptr<const BatchPlan> plan, PlanOf(b));
  if (plan == nullptr || !plan->spec.sequential) {
    trackers_[b.id] = nullptr;
    return static_cast<SequentialTracker*>(nullptr);
  }
  auto tracker = std::make_unique<SequentialTracker>(plan->spec);
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> tasks,
                           store_->ListTasks(b.id, TaskKind::kMatch));
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::MatchResultRow> results, store_->ListMatchResults(b.id));
  std::map<int64_t, const db::TaskRow*> task_of;
  for (const db::TaskRow& t : tasks) {
    task_of[t.id] = &t;
  }
  std::vector<Completed> completed;
  for (const db::MatchResultRow& r : results) {
    auto it = task_of.find(r.task_id);
    if (it == task_of.end() || it->second->state != TaskState::kDone ||
        r.outcome != MatchOutcome::kCompleted || !r.left_score || !r.right_score) {
      continue;
    }
    if (std::optional<MatchSpec> m = MatchOfPayload(*it->second)) {
      completed.push_back(
          {it->second->finished_at.value_or(0), r.task_id, *m, *r.left_score, *r.right_score});
    }
  }
  std::sort(completed.begin(), completed.end(), [](const Completed& x, const Completed& y) {
    return std::tie(x.finished_at, x.task) < std::tie(y.finished_at, y.task);
  });
  for (const Completed& c : completed) {
    tracker->Add(c.match, c.left, c.right);
  }
  KICKOFF_ASSIGN_OR_RETURN(std::optional<std::string> stored, store_->GetSequentialDecision(b.id));
  if (stored) {
    KICKOFF_ASSIGN_OR_RETURN(
        SequentialDecision d,
        SequentialDecision::FromJson(json::parse(*stored, nullptr, false),
                                     "stored decision of batch " + std::to_string(b.id)));
    tracker->Restore(d);
  } else if (tracker->decision() && !read_only_) {
    KICKOFF_RETURN_IF_ERROR(
        store_->DecideSequential(b.id, tracker->decision()->ToJson().dump(), now_ms).status());
  }
  SequentialTracker* raw = tracker.get();
  trackers_[b.id] = std::move(tracker);
  return raw;
}

Status Coordinator::TrackSequential(int64_t batch_id, const MatchSpec& match,
                                    const db::MatchResultRow& r, int64_t now_ms) {
  if (r.outcome != MatchOutcome::kCompleted || !r.left_score || !r.right_score) {
    return Status::Ok();
  }
  auto it = trackers_.find(batch_id);
  if (it == trackers_.end()) {
    // Built from the store, this match included (the batch is read once).
    KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
    return TrackerOf(b, now_ms).status();
  }
  SequentialTracker* tracker = it->second.get();
  if (tracker == nullptr) {
    return Status::Ok();  // the batch has no test
  }
  if (std::optional<SequentialDecision> d = tracker->Add(match, *r.left_score, *r.right_score)) {
    KICKOFF_FAILPOINT("kickoffd.sequential.before_decision");
    KICKOFF_RETURN_IF_ERROR(
        store_->DecideSequential(batch_id, d->ToJson().dump(), now_ms).status());
  }
  return Status::Ok();
}

Result<std::optional<msg::SequentialView>> Coordinator::SequentialViewOf(const db::BatchRow& b,
                                                                         int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(SequentialTracker * tracker, TrackerOf(b, now_ms));
  if (tracker == nullptr) {
    return std::optional<msg::SequentialView>();
  }
  KICKOFF_ASSIGN_OR_RETURN(std::shared_ptr<const BatchPlan> plan, PlanOf(b));
  const SequentialSpec& spec = *plan->spec.sequential;
  const SequentialStatus s = tracker->Status();
  msg::SequentialView v;
  v.test = std::string(Name(spec.test));
  v.candidate = spec.candidate;
  v.baseline = spec.baseline;
  v.model = ModelOf(spec, s.counts.size() == 5);
  const bool h2h = spec.test == SequentialTest::kHeadToHead;
  v.elo_model = h2h ? std::string(Name(spec.elo_model)) : "";
  v.h0 = h2h ? spec.elo0 : spec.goals0;
  v.h1 = h2h ? spec.elo1 : spec.goals1;
  v.alpha = spec.alpha;
  v.beta = spec.beta;
  v.llr = s.llr;
  v.llr_path = s.llr_path;
  v.lower = s.bounds.lower;
  v.upper = s.bounds.upper;
  v.units = s.units;
  v.units_planned = s.units_planned;
  v.matches_counted = s.matches_counted;
  v.matches_planned = s.matches_planned;
  v.matches_completed = s.matches_completed;
  v.counts = s.counts;
  v.wins = s.wins;
  v.draws = s.draws;
  v.losses = s.losses;
  v.elo = {s.elo.elo, s.elo.elo_low, s.elo.elo_high};
  v.nelo = {s.elo.nelo, s.elo.nelo_low, s.elo.nelo_high};
  v.los = s.elo.los;
  v.goals = {s.goals.mean, s.goals.low, s.goals.high};
  if (s.decision) {
    v.verdict = std::string(analysis::Name(s.decision->verdict));
    v.decision_llr = s.decision->llr;
    v.decision_units = s.decision->units;
    v.decision_matches = s.decision->matches;
  } else if (b.finished_at || b.cancelled_at) {
    v.verdict = "inconclusive";
  }
  return std::optional<msg::SequentialView>(std::move(v));
}

}  // namespace kickoff::orchestrator
