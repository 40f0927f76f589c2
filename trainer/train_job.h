// TrainLevel: one training run as `kickoff train` and train tasks do it:
// the shards of a team at one level, the 50,000-sample cap, the split by
// match, the network, the model file, and the metrics (test top-1/top-2,
// the learning curve, confusion, the simple baselines) as JSON.
#ifndef KICKOFF_TRAINER_TRAIN_JOB_H_
#define KICKOFF_TRAINER_TRAIN_JOB_H_

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/enums.h"
#include "core/status.h"
#include "core/train_defaults.h"
#include "trainer/mlp.h"

namespace kickoff::trainer {

struct TrainJob {
  std::string team;  // for the model file and the metrics
  FeatureLevel level = FeatureLevel::kHigh;
  Sampling sampling = Sampling::kPass;  // of the shards (for the metrics)
  std::vector<std::string> shards;
  TrainConfig config;
  int64_t max_samples = train_defaults::kMaxSamples;
  double validation_share = 0.15, test_share = 0.15;
  std::string model_path;  // written when training succeeds
};

// The name of a model and its metrics without the extension: "<team>.<level>"
// for pass samples, "<team>.possession.<level>" for possession samples.
std::string ModelStem(const std::string& team, FeatureLevel level, Sampling sampling);

// Writes the model to job.model_path and returns its metrics. Fewer than
// three matches is InvalidArgument (no split by match is possible).
Result<nlohmann::json> TrainLevel(const TrainJob& job,
                                  const std::function<void(const EpochStats&)>& progress = {});

}  // namespace kickoff::trainer

#endif  // KICKOFF_TRAINER_TRAIN_JOB_H_
