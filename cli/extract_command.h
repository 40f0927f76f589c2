// `kickoff extract LOG... --team NAME [--team NAME ...] [--level low|mid|high|all]
//  --out DIR [--gzip] [--strict]`: offline extraction of pass samples from
// any game logs (real or minisim) into dataset shards.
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
  std::string out;
  bool gzip = false;
  bool strict = false;
};

// "low", "mid", "high" or "all" (every level, in that order).
Result<std::vector<FeatureLevel>> ParseLevels(const std::string& level);

// Prints one line per log with its samples per team, then a total. A log
// that cannot be read, is damaged in strict mode or lacks a team is reported
// on err and the others go on. Returns 0, 2 when any log was bad input, 1 on
// an I/O failure.
int RunExtract(const ExtractFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace kickoff::cli

#endif  // KICKOFF_CLI_EXTRACT_COMMAND_H_
