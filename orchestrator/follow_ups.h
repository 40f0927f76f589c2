// The pipeline's rules, as pure functions: from a batch (its spec, registry
// and server profile) and what has happened to it so far, the tasks to queue.
// Nothing here reads or writes the store; the coordinator reads the state it
// needs, calls these, and queues what they return (Store::EnqueueTasks keeps
// what a batch already has, so planning the same step twice adds nothing).
//
// A batch runs in up to three phases:
//   1. its matches, except those of matchups that play after training
//      (FirstPhaseTasks, at submission);
//   2. one extract task per completed match of phase 1 that has a team to
//      extract, as each result arrives (ExtractTaskFor); one train task per
//      team and level once every match and extraction has ended
//      (TrainingTasks);
//   3. once training has ended, the matches that play after it, each with
//      the newest model of every team that plays with one; a matchup whose
//      model was not trained is left out (AfterTrainingTasks).
#ifndef KICKOFF_ORCHESTRATOR_FOLLOW_UPS_H_
#define KICKOFF_ORCHESTRATOR_FOLLOW_UPS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/batch_spec.h"
#include "core/enums.h"
#include "core/server_spec.h"
#include "core/status.h"
#include "core/task_payloads.h"
#include "core/team_spec.h"
#include "db/store.h"

namespace kickoff::orchestrator {

// What a batch was submitted with, as stored with it.
struct BatchPlan {
  int64_t id = 0;
  BatchSpec spec;
  TeamRegistry teams;
  ServerSpec server;
};

// Phase 1: every match of the batch that does not wait for training (those
// of its sequential test marked in_test).
Result<std::vector<db::NewTask>> FirstPhaseTasks(const BatchPlan& plan);

// A match of the batch whose result has been stored.
struct FinishedMatch {
  int64_t task_id = 0;
  int64_t seq = 0;  // the match's index in the batch
  MatchOutcome outcome = MatchOutcome::kCompleted;
  msg::MatchPayload payload;  // as the task was queued with it
};

// The extract task of one finished match: none when the batch extracts
// nothing, the match did not complete, it played after training, or neither
// of its teams is one to extract.
std::optional<db::NewTask> ExtractTaskFor(const BatchPlan& plan, const FinishedMatch& match);

// What the phases wait for: the tasks of each kind, and how many of them are
// still open (queued or leased).
struct PhaseState {
  struct Count {
    int64_t total = 0;
    int64_t open = 0;
  };
  Count matches, extracts, trains;

  static PhaseState Of(const db::Progress& p);
};

// Phase 2's training: one task per team and level, when the batch trains,
// nothing of phases 1 and 2 is open, and training has not been queued yet.
std::vector<db::NewTask> TrainingTasks(const BatchPlan& plan, const PhaseState& state);

// Whether phase 3 is due: the batch has matches after training, training was
// queued and has ended, and they have not been queued yet.
bool AfterTrainingIsDue(const BatchPlan& plan, const PhaseState& state);

// A model trained by one of the batch's train tasks.
struct TrainedModel {
  int64_t task_id = 0;
  std::string team;
  FeatureLevel level = FeatureLevel::kHigh;
  std::string artifact;  // the file name of the model in the task's artifacts
  Sampling sampling = Sampling::kPass;
};

// Phase 3: the matches after training, each with the newest of `models`
// (later in the list is newer) for every model use of its matchup.
Result<std::vector<db::NewTask>> AfterTrainingTasks(const BatchPlan& plan,
                                                    const std::vector<TrainedModel>& models);

// A batch's matches beyond those queued so far: matches after training are
// queued only once training has ended, and only those whose models were
// trained. Until the batch has ended they wait; once it has, those never
// queued were not played. Without a plan (a spec this version does not
// read) the batch has the matches it has.
struct PlannedMatches {
  int64_t planned = 0;
  int64_t waiting_for_training = 0;
  int64_t not_played = 0;
};
PlannedMatches Planned(const BatchPlan* plan, bool ended, int64_t queued);

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_FOLLOW_UPS_H_
