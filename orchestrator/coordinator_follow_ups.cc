// The coordinator's follow-ups: what a completion queues after it (the
// rules are follow_ups.h), what a crash or a failure after a commit left
// out, planned again (coordinator.h, pending_follow_ups).
#include <spdlog/spdlog.h>

#include <exception>
#include <map>
#include <set>

#include "core/failpoint.h"
#include "orchestrator/coordinator.h"
#include "orchestrator/follow_ups.h"
#include "orchestrator/stored_payload.h"

namespace kickoff::orchestrator {
namespace {

// What `plan` returns, or its exception as an internal error: after a
// commit, a failure must be kept, not thrown to the request.
template <typename F>
Status Guarded(F plan) {
  try {
    return plan();
  } catch (const std::exception& e) {
    return Status::Internal(std::string("exception: ") + e.what());
  } catch (...) {
    return Status::Internal("exception of an unknown type");
  }
}

}  // namespace

void Coordinator::AfterCommit(const db::TaskRow& task, const db::Completion& c, TaskState next,
                              const std::vector<FinishedMatch>& finished, int64_t now_ms) {
  const Status s = Guarded([&]() -> Status {
    if (follow_up_fault_) {
      KICKOFF_RETURN_IF_ERROR(follow_up_fault_(task.batch_id));
    }
    if (next == TaskState::kDone && c.match_result && !finished.empty()) {
      KICKOFF_FAILPOINT("kickoffd.sequential.before_count");
      KICKOFF_RETURN_IF_ERROR(
          TrackSequential(task.batch_id, finished.front().payload.match, *c.match_result, now_ms));
    }
    KICKOFF_FAILPOINT("kickoffd.follow_ups.before_plan");
    return PlanFollowUps(task.batch_id, finished, now_ms);
  });
  if (!s.ok()) {
    // The test may have counted part of this completion: it is rebuilt from
    // the store, where the completion is.
    trackers_.erase(task.batch_id);
    pending_follow_ups_.insert(task.batch_id);
    spdlog::error(
        "kickoffd: the completion of task {} is stored, but not yet what follows from it in batch "
        "{} (planned again at the next completion or lease check): {}",
        task.id, task.batch_id, s.message());
  }
}

void Coordinator::RetryPendingFollowUps(int64_t now_ms) {
  for (auto it = pending_follow_ups_.begin(); it != pending_follow_ups_.end();) {
    const int64_t batch_id = *it;
    trackers_.erase(batch_id);
    const Status s = Guarded([&]() -> Status {
      if (follow_up_fault_) {
        KICKOFF_RETURN_IF_ERROR(follow_up_fault_(batch_id));
      }
      // The decision first, whatever the batch's state (RecoverFollowUps
      // looks at running batches only), then the follow-ups.
      KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
      KICKOFF_RETURN_IF_ERROR(TrackerOf(b, now_ms).status());
      return RecoverFollowUps(batch_id, now_ms);
    });
    if (s.ok()) {
      spdlog::info("kickoffd: the follow-ups of batch {} are planned", batch_id);
      it = pending_follow_ups_.erase(it);
    } else {
      trackers_.erase(batch_id);
      spdlog::warn("kickoffd: the follow-ups of batch {} failed again: {}", batch_id, s.message());
      ++it;
    }
  }
}

Result<bool> Coordinator::TrainingMayBeDue(int64_t batch_id) {
  // Training waits for every match and extract task; the matches after it
  // wait for training to have been queued. While a match or extract task is
  // open and no train task exists (a completion in the middle of phase 1,
  // nearly all of them), neither is due: two or three indexed lookups then,
  // not a count of every task of the batch.
  for (TaskKind kind : {TaskKind::kMatch, TaskKind::kExtract}) {
    KICKOFF_ASSIGN_OR_RETURN(bool open, store_->HasTask(batch_id, kind, true));
    if (open) {
      KICKOFF_ASSIGN_OR_RETURN(bool trained, store_->HasTask(batch_id, TaskKind::kTrain, false));
      return trained;
    }
  }
  return true;
}

Status Coordinator::PlanFollowUps(int64_t batch_id, const std::vector<FinishedMatch>& finished,
                                  int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(std::shared_ptr<const BatchPlan> plan, PlanOf(b));
  if (b.cancelled_at || plan == nullptr || (!plan->spec.extract && !plan->spec.train)) {
    return Status::Ok();
  }
  std::vector<db::NewTask> add;
  for (const FinishedMatch& m : finished) {
    if (std::optional<db::NewTask> t = ExtractTaskFor(*plan, m)) {
      add.push_back(*std::move(t));
    }
  }
  if (!add.empty()) {
    KICKOFF_RETURN_IF_ERROR(store_->EnqueueTasks(batch_id, add, now_ms).status());
  }
  if (!plan->spec.train) {
    return Status::Ok();
  }
  KICKOFF_ASSIGN_OR_RETURN(bool may_be_due, TrainingMayBeDue(batch_id));
  if (!may_be_due) {
    return Status::Ok();
  }
  KICKOFF_ASSIGN_OR_RETURN(db::Progress p, store_->GetProgress(batch_id));
  const PhaseState state = PhaseState::Of(p);
  if (std::vector<db::NewTask> train = TrainingTasks(*plan, state); !train.empty()) {
    KICKOFF_RETURN_IF_ERROR(store_->EnqueueTasks(batch_id, train, now_ms).status());
  }
  if (!AfterTrainingIsDue(*plan, state)) {
    return Status::Ok();
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ModelRow> rows, store_->ListModels(std::nullopt));
  std::vector<TrainedModel> models;
  for (const db::ModelRow& row : rows) {
    if (row.batch_id == batch_id) {
      models.push_back({row.task_id, row.team, row.level, row.path.substr(row.path.rfind('/') + 1),
                        row.sampling});
    }
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::NewTask> later, AfterTrainingTasks(*plan, models));
  if (!later.empty()) {
    KICKOFF_RETURN_IF_ERROR(store_->EnqueueTasks(batch_id, later, now_ms).status());
  }
  return Status::Ok();
}

Status Coordinator::RecoverFollowUps(int64_t batch_id, int64_t now_ms) {
  // A decision of the batch's sequential test that was not recorded.
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  if (!b.finished_at && !b.cancelled_at) {
    KICKOFF_RETURN_IF_ERROR(TrackerOf(b, now_ms).status());
  }
  // Every completed match without its extract task, then the phases.
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> extracts,
                           store_->ListTasks(batch_id, TaskKind::kExtract));
  std::set<int64_t> have;
  for (const db::TaskRow& t : extracts) {
    have.insert(t.seq);
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::MatchResultRow> results,
                           store_->ListMatchResults(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> matches,
                           store_->ListTasks(batch_id, TaskKind::kMatch));
  std::map<int64_t, const db::TaskRow*> match_of;
  for (const db::TaskRow& m : matches) {
    match_of[m.id] = &m;
  }
  std::vector<FinishedMatch> finished;
  for (const db::MatchResultRow& r : results) {
    auto it = match_of.find(r.task_id);
    if (r.outcome != MatchOutcome::kCompleted || it == match_of.end() ||
        have.count(it->second->seq) != 0) {
      continue;
    }
    Result<msg::MatchPayload> payload = StoredPayload<msg::MatchPayload>(*it->second);
    if (payload.ok()) {  // else not a match this version wrote: nothing to extract from it
      finished.push_back({r.task_id, it->second->seq, r.outcome, *std::move(payload)});
    }
  }
  return PlanFollowUps(batch_id, finished, now_ms);
}

}  // namespace kickoff::orchestrator
