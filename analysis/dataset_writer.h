// Dataset shards: the samples of one log, one CSV file per passing team,
// sampling and feature level (README "Datasets").
//
// A shard is `<log>.<team>.<level>.csv` (or `.csv.gz`) for pass samples and
// `<log>.<team>.possession.<level>.csv` for possession samples, so that a
// shard never mixes the two and pass shards keep their names: a header line, then
// one row per sample: `log,cycle,side,team,opponent,passer,passer_ball_dist`,
// the level's feature columns (FeatureNames()), `receiver,label`. Numbers are
// printed with at most 6 decimals, trailing zeros dropped; the sentinel is
// `-2`. Files are written as `.part` and renamed once complete, so a failed
// extraction leaves no shard behind.
#ifndef KICKOFF_ANALYSIS_DATASET_WRITER_H_
#define KICKOFF_ANALYSIS_DATASET_WRITER_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/pass_detector.h"
#include "analysis/possession_detector.h"
#include "core/enums.h"
#include "core/status.h"

namespace kickoff::analysis {

// The id of a log: its file name without directories and without `.rcg` /
// `.rcg.gz`.
std::string LogId(const std::string& path);

std::string ShardFileName(const std::string& log_id, const std::string& team, FeatureLevel level,
                          Sampling sampling, bool gzip);

// The header line of a level's shard (without the newline).
std::string ShardHeader(FeatureLevel level);

// One sample's row at every level: a level's row is the text up to the end
// of its features, then tail (",receiver,label\n"). A level's row is a
// prefix of the next one's up to the features, so they share the text and
// the numbers are formatted once.
struct SampleRow {
  std::string text;
  std::array<size_t, 3> end{};  // of the features of low, mid, high
  std::string tail;
  std::string_view Features(FeatureLevel level) const {
    return std::string_view(text).substr(0, end[static_cast<size_t>(level)]);
  }
};
// Formats the levels up to up_to (those above it are not to be used).
void FormatSampleRow(const std::string& log_id, const PassSample& s, FeatureLevel up_to,
                     SampleRow* row);

// Appends one sample's row (with its newline) to *out.
void AppendShardRow(const std::string& log_id, const PassSample& s, FeatureLevel level,
                    std::string* out);

class ShardWriter {
 public:
  // Creates path + ".part" and writes the header.
  static Result<std::unique_ptr<ShardWriter>> Create(const std::string& path, FeatureLevel level,
                                                     bool gzip);
  ~ShardWriter();  // an unfinished writer removes its .part file
  ShardWriter(const ShardWriter&) = delete;
  ShardWriter& operator=(const ShardWriter&) = delete;

  Status Write(const SampleRow& row);
  // Flushes, closes and renames the .part file to its name.
  Status Finish();
  int64_t samples() const { return samples_; }
  const std::string& path() const { return path_; }

 private:
  ShardWriter(std::string path, FeatureLevel level, bool gzip)
      : path_(std::move(path)), level_(level), gzip_(gzip) {}
  Status Flush();

  std::string path_;
  FeatureLevel level_;
  bool gzip_;
  void* file_ = nullptr;  // FILE* or gzFile
  std::string buf_;
  int64_t samples_ = 0;
  bool finished_ = false;
};

struct ExtractOptions {
  std::vector<std::string> teams;  // names as in the log; empty = both teams
  std::vector<FeatureLevel> levels = {FeatureLevel::kLow, FeatureLevel::kMid, FeatureLevel::kHigh};
  std::vector<Sampling> sampling = {Sampling::kPass};  // distinct; one read gives them all
  std::string out_dir;
  bool gzip = false;
  bool strict = false;  // any damaged line fails the extraction
  std::string log_id;   // the id shards and rows carry; "" = LogId(log_path)
  bool force = false;   // replace shards that exist; without it they are AlreadyExists
};

struct ShardInfo {
  std::string team;
  Sampling sampling = Sampling::kPass;
  FeatureLevel level;
  std::string path;
  int64_t samples = 0;
};

struct ExtractResult {
  std::string log_id;
  std::string left, right;                    // team names in the log
  PassStats stats;                            // of the pass sampling, when asked
  std::optional<PossessionStats> possession;  // when the possession sampling was asked
  std::vector<ShardInfo> shards;  // team-major, then samplings and levels in the order asked
  int64_t damaged_lines = 0;
  std::string first_damage;  // "line N: why"
};

// Reads one log and writes its shards into out_dir (created if needed). A
// requested team that does not play in the log is InvalidArgument naming the
// log and its teams; a shard that exists already is AlreadyExists unless
// force; nothing is left behind on any error.
Result<ExtractResult> ExtractLog(const std::string& log_path, const ExtractOptions& options);

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_DATASET_WRITER_H_
