// `kickoff train --team NAME --level low|mid|high|all --data DIR --out DIR
//  [--hidden 256,64] [--epochs 60] [--batch 128] [--patience 10]
//  [--learning-rate 0.001] [--seed 1] [--max-samples 50000]`: offline training
// on the shards in DIR (`*.<NAME>.<level>.csv[.gz]`, as `kickoff extract`
// writes them).
#ifndef KICKOFF_CLI_TRAIN_COMMAND_H_
#define KICKOFF_CLI_TRAIN_COMMAND_H_

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "core/train_defaults.h"

namespace kickoff::cli {

struct TrainFlags {
  std::string team;
  std::string level = "all";
  std::string sampling = "pass";
  std::string data;
  std::string out;
  std::vector<int> hidden{train_defaults::kHidden.begin(), train_defaults::kHidden.end()};
  int epochs = train_defaults::kEpochs;
  int batch = train_defaults::kBatchSize;
  int patience = train_defaults::kPatience;
  double learning_rate = train_defaults::kLearningRate;
  uint64_t seed = train_defaults::kSeed;
  int64_t max_samples = train_defaults::kMaxSamples;
};

// Per level: a progress line per epoch, then the test set's
// `top-1: 0.xxx` and `top-2: 0.xxx` lines, with the baselines; writes
// OUT/<team>.<level>.model and OUT/<team>.<level>.metrics.json. Returns 0,
// 2 on bad input (no shards, bad flags, a bad shard), 1 on an I/O failure.
int RunTrain(const TrainFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_TRAIN_COMMAND_H_
