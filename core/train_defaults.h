// The training defaults, in one place: a batch's `train` section, a train
// task's payload, `kickoff train` and the trainer itself start from them.
#ifndef KICKOFF_CORE_TRAIN_DEFAULTS_H_
#define KICKOFF_CORE_TRAIN_DEFAULTS_H_

#include <array>
#include <cstdint>

namespace kickoff::train_defaults {

inline constexpr std::array<int, 2> kHidden = {256, 64};  // hidden layer widths
inline constexpr int kEpochs = 60;
inline constexpr int kBatchSize = 128;
inline constexpr double kLearningRate = 1e-3;
inline constexpr int kPatience = 10;  // epochs without a better validation top-1 before stopping
inline constexpr int64_t kSeed = 1;
inline constexpr int64_t kMaxSamples = 50'000;  // dataset-spec.md §2.5

}  // namespace kickoff::train_defaults

#endif  // KICKOFF_CORE_TRAIN_DEFAULTS_H_
