// `kickoff extract LOG... --team NAME [--team NAME ...] [--level low|mid|high|all]
//  [--sampling pass|possession|all] --out DIR [--gzip] [--strict] [--force]`:
// offline extraction of pass (or possession) samples
// from any game logs (real or minisim) into dataset shards. A shard is never
// replaced silently: two logs with one id are refused, and so is a shard that
// exists already unless --force.
#ifndef KICKOFF_CLI_EXTRACT_COMMAND_H_
#define KICKOFF_CLI_EXTRACT_COMMAND_H_

#include <ostream>
#include <string>
#include <vector>

#include "core/enums.h"
#include "core/status.h"

namespace kickoff::cli {

struct ExtractFlags {
  std::vector<std::string> logs;
  std::vector<std::string> teams;  // names as they appear in the logs
  std::string level = "all";
  std::string sampling = "pass";
  std::string out;
  bool gzip = false;
  bool strict = false;
  bool force = false;  // replace existing shards
};

// The id a log's shards and rows carry: a log the coordinator stored
// (DATA/artifacts/TASK/game.rcg.gz) is "task<TASK>", any other its file name
// without .rcg / .rcg.gz.
std::string ShardLogId(const std::string& log_path);

// "low", "mid", "high" or "all" (every level, in that order).
Result<std::vector<FeatureLevel>> ParseLevels(const std::string& level);

// "pass", "possession" or "all" (both, in that order).
Result<std::vector<Sampling>> ParseSamplings(const std::string& sampling);

// Prints one line per log with its samples per team, then a total. A log
// that cannot be read, is damaged in strict mode, lacks a team, shares its id
// with an earlier log or would replace a shard is reported on err and the
// others go on. Returns 0, 2 when any log was bad input, 1 on an I/O failure.
int RunExtract(const ExtractFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_EXTRACT_COMMAND_H_
