#include "orchestrator/follow_ups.h"

#include <algorithm>
#include <cstdio>

#include "core/match_spec.h"

namespace kickoff::orchestrator {
namespace {

// The self-contained payload of a match task: the match, both teams' registry
// entries, the server profile, the batch's options and limits.
Result<msg::MatchPayload> PayloadOf(const BatchPlan& plan, const MatchSpec& m) {
  const TeamSpec* left = plan.teams.Find(m.left);
  const TeamSpec* right = plan.teams.Find(m.right);
  if (left == nullptr || right == nullptr) {
    return Status::Internal("match " + std::to_string(m.index) + ": team " +
                            (left == nullptr ? m.left : m.right) +
                            " is not in the batch's registry");
  }
  msg::MatchPayload p;
  p.match = m;
  p.left = *left;
  p.right = *right;
  p.server = plan.server;
  p.batch_options = plan.spec.server_options;
  p.limits = plan.spec.limits;
  return p;
}

db::NewTask TaskOf(const BatchPlan& plan, TaskKind kind, int64_t seq,
                   const nlohmann::json& payload) {
  return {kind, seq, plan.spec.priority, payload.dump(), plan.spec.limits.attempts};
}

bool PlaysAfterTraining(const BatchSpec& spec, int64_t matchup) {
  return matchup < 0 || matchup >= static_cast<int64_t>(spec.matchups.size()) ||
         spec.matchups[static_cast<size_t>(matchup)].after_training;
}

const TrainedModel* NewestModel(const std::vector<TrainedModel>& models, const ModelUse& use) {
  const TrainedModel* found = nullptr;
  for (const TrainedModel& m : models) {
    if (m.team == use.team && m.level == use.level && m.sampling == use.sampling) {
      found = &m;
    }
  }
  return found;
}

}  // namespace

Result<std::vector<db::NewTask>> FirstPhaseTasks(const BatchPlan& plan) {
  Diagnostics ignored("spec");  // validated at submission
  const SequentialLayout test = LayoutSequential(plan.spec, ignored);
  std::vector<db::NewTask> tasks;
  for (const MatchSpec& m : ExpandBatch(plan.spec)) {
    if (PlaysAfterTraining(plan.spec, m.matchup)) {
      continue;
    }
    KICKOFF_ASSIGN_OR_RETURN(msg::MatchPayload payload, PayloadOf(plan, m));
    tasks.push_back(TaskOf(plan, TaskKind::kMatch, m.index, payload.ToJson()));
    tasks.back().in_test = test.PartOf(m.matchup) >= 0;
  }
  return tasks;
}

std::optional<db::NewTask> ExtractTaskFor(const BatchPlan& plan, const FinishedMatch& match) {
  const BatchSpec& spec = plan.spec;
  const msg::MatchPayload& mp = match.payload;
  // Matches after training (with models or not) come after the datasets.
  if (!spec.extract || match.outcome != MatchOutcome::kCompleted ||
      PlaysAfterTraining(spec, mp.match.matchup)) {
    return std::nullopt;
  }
  // The teams to extract that play in this match, with the names the game
  // log knows them by.
  msg::ExtractPayload payload;
  for (const std::string& team : spec.extract->teams) {
    for (const TeamSpec* side : {&mp.left, &mp.right}) {
      if (side->name == team) {
        payload.log_names[team] = side->team_name;
      }
    }
    if (payload.log_names.count(team) != 0) {
      payload.teams.push_back(team);
    }
  }
  if (payload.teams.empty()) {
    return std::nullopt;
  }
  char log_id[64];
  std::snprintf(log_id, sizeof log_id, "b%lld-m%05lld", static_cast<long long>(plan.id),
                static_cast<long long>(match.seq));
  payload.match_task = match.task_id;
  payload.artifact = "game.rcg.gz";
  payload.log_id = std::string(log_id) + "-" + mp.match.left + "-vs-" + mp.match.right;
  payload.left = mp.match.left;
  payload.right = mp.match.right;
  payload.levels = spec.extract->levels;
  payload.sampling = spec.extract->sampling;
  return TaskOf(plan, TaskKind::kExtract, match.seq, payload.ToJson());
}

PhaseState PhaseState::Of(const db::Progress& p) {
  auto count = [&](TaskKind k) {
    return Count{p.Total(k), p.Count(k, TaskState::kQueued) + p.Count(k, TaskState::kLeased)};
  };
  return {count(TaskKind::kMatch), count(TaskKind::kExtract), count(TaskKind::kTrain)};
}

std::vector<db::NewTask> TrainingTasks(const BatchPlan& plan, const PhaseState& state) {
  std::vector<db::NewTask> tasks;
  const std::optional<TrainSpec>& train = plan.spec.train;
  if (!train || state.matches.open != 0 || state.extracts.open != 0 || state.trains.total != 0) {
    return tasks;
  }
  // Each sampling the batch extracts is trained (validation makes sure
  // there is an extract section).
  const std::vector<Sampling> samplings =
      plan.spec.extract ? plan.spec.extract->sampling : std::vector<Sampling>{Sampling::kPass};
  for (const std::string& team : train->teams) {
    for (Sampling sampling : samplings) {
      for (FeatureLevel level : train->levels) {
        msg::TrainPayload payload;
        payload.batch = plan.id;
        payload.team = team;
        payload.level = level;
        payload.sampling = sampling;
        payload.hidden = train->hidden;
        payload.epochs = train->epochs;
        payload.seed = train->seed;
        payload.max_samples = train->max_samples;
        tasks.push_back(
            TaskOf(plan, TaskKind::kTrain, static_cast<int64_t>(tasks.size()), payload.ToJson()));
      }
    }
  }
  return tasks;
}

bool AfterTrainingIsDue(const BatchPlan& plan, const PhaseState& state) {
  const int64_t first_phase = plan.spec.MatchesBeforeTraining();
  return first_phase < plan.spec.MatchCount() && state.trains.total > 0 && state.trains.open == 0 &&
         state.matches.total == first_phase;
}

Result<std::vector<db::NewTask>> AfterTrainingTasks(const BatchPlan& plan,
                                                    const std::vector<TrainedModel>& models) {
  Diagnostics ignored("spec");  // validated at submission
  const SequentialLayout test = LayoutSequential(plan.spec, ignored);
  std::vector<db::NewTask> tasks;
  for (const MatchSpec& m : ExpandBatch(plan.spec)) {
    const MatchupSpec& mu = plan.spec.matchups[static_cast<size_t>(m.matchup)];
    if (!mu.after_training) {
      continue;
    }
    KICKOFF_ASSIGN_OR_RETURN(msg::MatchPayload payload, PayloadOf(plan, m));
    bool complete = true;
    for (const auto& [team, use] : mu.models) {
      const TrainedModel* model = NewestModel(models, use);
      if (model == nullptr) {
        complete = false;
        break;
      }
      payload.models[team] = {model->task_id, model->artifact, use.team, use.level, use.sampling};
    }
    if (complete) {
      tasks.push_back(TaskOf(plan, TaskKind::kMatch, m.index, payload.ToJson()));
      tasks.back().in_test = test.PartOf(m.matchup) >= 0;
    }
  }
  return tasks;
}

PlannedMatches Planned(const BatchPlan* plan, bool ended, int64_t queued) {
  PlannedMatches out;
  out.planned = plan != nullptr ? std::max(queued, plan->spec.MatchCount()) : queued;
  (ended ? out.not_played : out.waiting_for_training) = out.planned - queued;
  return out;
}

}  // namespace kickoff::orchestrator
