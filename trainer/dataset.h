// Training data: dataset shards (analysis/dataset_writer.h) read back into
// one in-memory table of one level, the 50,000-sample cap of
// dataset-spec.md §2.5, and the train/validation/test split by match.
#ifndef KICKOFF_TRAINER_DATASET_H_
#define KICKOFF_TRAINER_DATASET_H_

#include <cstdint>
#include <string>
#include <vector>

#include "core/enums.h"
#include "core/status.h"

namespace kickoff::trainer {

inline constexpr int kClasses = 11;

struct Dataset {
  int features = 0;
  std::vector<float> x;           // row-major: rows() x features
  std::vector<int> label;         // 0..10 (receiver - 1)
  std::vector<int> passer;        // uniform number 1..11
  std::vector<int> group;         // index into logs: the match of the sample
  std::vector<std::string> logs;  // log ids

  int64_t rows() const { return static_cast<int64_t>(label.size()); }
  const float* row(int64_t i) const { return x.data() + i * features; }
};

// The shards of dir for a team, level and sampling: files named
// `*.<team>.<level>.csv` (pass) or `*.<team>.possession.<level>.csv`, or
// `.csv.gz`, sorted by name.
Result<std::vector<std::string>> FindShards(const std::string& dir, const std::string& team,
                                            FeatureLevel level,
                                            Sampling sampling = Sampling::kPass);

// Reads shards of one level. Each must have that level's exact header; a bad
// row is an error naming the file and line. An empty list is InvalidArgument.
Result<Dataset> LoadShards(const std::vector<std::string>& paths, FeatureLevel level);

// Keeps at most max_rows rows, drawn uniformly without replacement with the
// seed (rows keep their order). No-op when there are fewer.
void Subsample(Dataset* d, int64_t max_rows, uint64_t seed);

struct Split {
  std::vector<int64_t> train, validation, test;  // row indexes
  std::vector<int> train_logs, validation_logs, test_logs;
};

// Assigns whole matches (never single samples) to the three parts, shuffled
// with the seed: about validation_share and test_share of the matches, at
// least one match each when there are three or more.
Split SplitByMatch(const Dataset& d, double validation_share, double test_share, uint64_t seed);

}  // namespace kickoff::trainer

#endif  // KICKOFF_TRAINER_DATASET_H_
