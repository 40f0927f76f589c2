// RclReader: a streaming reader of rcssserver text logs (.rcl), plain or
// gzip (rcssserver-reference.md §4): `T,S<TAB>Recv SENDER: MESSAGE` for what
// clients sent and `T,S<TAB>(referee MSG)` for the referee.
//
// The sender is split at its last '_' (team names may contain '_'):
// "HELIOS_base_7" is team HELIOS_base, player 7; "LEFT_Coach" is LEFT's
// online coach; a bare "Coach" is the trainer. Damage is reported with its
// line number and skipped, or ends the read in strict mode. Memory is flat.
#ifndef KICKOFF_ANALYSIS_RCL_READER_H_
#define KICKOFF_ANALYSIS_RCL_READER_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/rcg_reader.h"
#include "core/status.h"

namespace kickoff::analysis {

struct RclRecv {
  int time = 0;
  int stoppage = 0;
  std::string_view team;  // "" for the trainer
  int unum = 0;           // 0 for a coach or the trainer
  bool coach = false;     // the online coach (TEAM_Coach) or the trainer (Coach)
  std::string_view message;
};

class RclHandler {
 public:
  virtual ~RclHandler() = default;
  virtual void OnRecv(const RclRecv& /*recv*/) {}
  virtual void OnReferee(int /*time*/, int /*stoppage*/, std::string_view /*message*/) {}
  virtual void OnDamage(int64_t /*line*/, std::string_view /*what*/) {}
};

Status ReadRcl(const std::string& path, RclHandler& handler, const RcgReadOptions& options = {});

// Parses one line (without its newline); false on damage, with *what saying why.
bool ParseRclLine(std::string_view line, RclHandler& handler, std::string* what);

// A command found in a message, e.g. (kick 100 -30) -> {"kick", {100, -30}}.
struct RclCommand {
  std::string_view name;
  std::vector<double> args;  // the numeric arguments, in order
};

// The top-level commands of a client message ("(kick 100 0.7)(turn_neck -45)").
std::vector<RclCommand> ParseRclCommands(std::string_view message);

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_RCL_READER_H_
