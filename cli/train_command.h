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

namespace kickoff::cli {

struct TrainFlags {
  std::string team;
  std::string level = "all";
  std::string data;
  std::string out;
  std::vector<int> hidden = {256, 64};
  int epochs = 60;
  int batch = 128;
  int patience = 10;
  double learning_rate = 1e-3;
  uint64_t seed = 1;
  int64_t max_samples = 50'000;
};

// Per level: a progress line per epoch, then the test set's
// `top-1: 0.xxx` and `top-2: 0.xxx` lines, with the baselines; writes
// OUT/<team>.<level>.model and OUT/<team>.<level>.metrics.json. Returns 0,
// 2 on bad input (no shards, bad flags, a bad shard), 1 on an I/O failure.
int RunTrain(const TrainFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_TRAIN_COMMAND_H_
