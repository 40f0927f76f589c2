// The payloads of tasks, as types: what the coordinator writes when it
// enqueues a task (kept in SQLite with the task, sent as LeasedTask::payload)
// and what the worker reads back. A payload is self-contained: the worker
// needs nothing but it (and the artifacts it names) to run the task.
//
// FromJson reads with the strict reader and refuses unknown keys, naming the
// JSON pointer of every problem ("payload: /left/argv: must start with the
// program to run"); ToJson writes the same shape, and the two round-trip.
//
//   match    MatchPayload    (Coordinator::Submit, and the matches after training)
//   extract  ExtractPayload  (one per completed match of a batch with an extract section)
//   train    TrainPayload    (one per team and level, once the batch's datasets are whole)
#ifndef KICKOFF_CORE_TASK_PAYLOADS_H_
#define KICKOFF_CORE_TASK_PAYLOADS_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/batch_spec.h"
#include "core/enums.h"
#include "core/match_spec.h"
#include "core/server_spec.h"
#include "core/status.h"
#include "core/team_spec.h"
#include "core/train_defaults.h"

namespace kickoff::msg {

// A model a team plays with: the artifact of one of the batch's train tasks.
struct ModelRef {
  int64_t task = 0;      // the train task whose artifact it is
  std::string artifact;  // a safe file name
  std::string team;      // the team it was trained on (informative)
  FeatureLevel level = FeatureLevel::kHigh;
  Sampling sampling = Sampling::kPass;  // informative too
};

struct MatchPayload {
  MatchSpec match;
  TeamSpec left, right;         // the teams' registry entries
  ServerSpec server;            // the server profile
  ServerOptions batch_options;  // the batch's overrides of the profile
  LimitsSpec limits;
  std::map<std::string, ModelRef> models;  // by the registry name of the team playing with it

  nlohmann::json ToJson() const;
  static Result<MatchPayload> FromJson(const nlohmann::json& j, std::string_view source);
};

struct ExtractPayload {
  int64_t match_task = 0;
  std::string artifact;            // the match's game log, a safe file name
  std::string log_id;              // names the shards, a safe file name
  std::string left, right;         // the match's teams (registry names)
  std::vector<std::string> teams;  // the teams to extract, each with its name in the log:
  std::map<std::string, std::string> log_names;
  std::vector<FeatureLevel> levels;
  std::vector<Sampling> sampling = {Sampling::kPass};  // distinct, at least one

  nlohmann::json ToJson() const;
  static Result<ExtractPayload> FromJson(const nlohmann::json& j, std::string_view source);
};

struct TrainPayload {
  int64_t batch = 0;  // whose shards it trains on
  std::string team;   // a safe file name
  FeatureLevel level = FeatureLevel::kHigh;
  Sampling sampling = Sampling::kPass;                          // of the shards it trains on
  std::vector<int64_t> hidden{train_defaults::kHidden.begin(),  // layer widths, 1 to 4096
                              train_defaults::kHidden.end()};
  int64_t epochs = train_defaults::kEpochs;  // 1 to kMaxEpochs
  int64_t seed = train_defaults::kSeed;
  int64_t max_samples = train_defaults::kMaxSamples;

  nlohmann::json ToJson() const;
  static Result<TrainPayload> FromJson(const nlohmann::json& j, std::string_view source);
};

}  // namespace kickoff::msg

#endif  // KICKOFF_CORE_TASK_PAYLOADS_H_
