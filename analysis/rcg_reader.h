// RcgReader: a streaming reader of rcssserver text game logs, versions 4, 5
// and 6, plain or gzip-compressed (rcssserver-reference.md §3).
//
// ReadRcg() reads a file line by line and drives an RcgHandler's callbacks
// in file order; memory stays flat however long the log is (one line at a
// time). A damaged line is reported to OnDamage() with its 1-based line
// number and skipped; with strict set, the first damage ends the read with a
// Corruption status instead. A truncated file (a killed server, a cut gzip
// stream) is damage at its last line, not a failure. Not thread-safe; one
// reader per file.
#ifndef KICKOFF_ANALYSIS_RCG_READER_H_
#define KICKOFF_ANALYSIS_RCG_READER_H_

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>

#include "core/status.h"

namespace kickoff::analysis {

// Counter indexes of a show's (c ...) group.
enum RcgCounter {
  kRcgKick = 0,
  kRcgDash,
  kRcgTurn,
  kRcgCatch,
  kRcgMove,
  kRcgTurnNeck,
  kRcgChangeView,
  kRcgSay,
  kRcgTackle,
  kRcgPointTo,
  kRcgAttentionTo,
  kRcgChangeFocus,
  kRcgCounters
};

// Bits of a player's state (rcssserver-reference.md §3.3).
inline constexpr uint32_t kRcgStand = 0x1;  // enabled: on the pitch
inline constexpr uint32_t kRcgDiscard = 0x100;
inline constexpr uint32_t kRcgRedCard = 0x80000;

struct RcgPlayer {
  char side = 0;  // 'l' or 'r'
  int unum = 0;
  int type = 0;
  // 0 when never connected. A player the server disabled (it crashed or
  // left) loses kRcgStand but keeps its card bits, so a booked player that
  // crashed shows 0x40000.
  double x = 0, y = 0, vx = 0, vy = 0;
  double body = 0, neck = 0;
  double stamina = 0, effort = 0, recovery = 0, capacity = 0;
  std::array<int, kRcgCounters> counters{};
  uint32_t state = 0;
  // On the pitch: enabled (kRcgStand), whatever other bits it carries.
  bool present() const { return (state & kRcgStand) != 0; }
  // Sent off by the referee (a red card) or discarded by the trainer: off
  // the pitch, but not missing through a fault of the team's program.
  bool sent_off() const { return !present() && (state & (kRcgDiscard | kRcgRedCard)) != 0; }
};

struct RcgShow {
  int time = 0;
  double ball_x = 0, ball_y = 0, ball_vx = 0, ball_vy = 0;
  std::array<RcgPlayer, 22> players{};  // l1..l11, r1..r11 (by side and unum)
  int player_count = 0;                 // how many the record listed
};

struct RcgTeam {
  int time = 0;
  std::string left, right;  // "null" for an absent team
  int left_score = 0, right_score = 0;
  bool has_penalties = false;
  int left_pen_scored = 0, left_pen_missed = 0, right_pen_scored = 0, right_pen_missed = 0;
};

class RcgHandler {
 public:
  virtual ~RcgHandler() = default;
  virtual void OnHeader(int /*version*/) {}
  virtual void OnServerParam(const std::map<std::string, std::string>& /*params*/) {}
  virtual void OnPlayerParam(const std::map<std::string, std::string>& /*params*/) {}
  virtual void OnPlayerType(int /*id*/, const std::map<std::string, std::string>& /*params*/) {}
  virtual void OnShow(const RcgShow& /*show*/) {}
  virtual void OnPlayMode(int /*time*/, std::string_view /*mode*/) {}
  virtual void OnTeam(const RcgTeam& /*team*/) {}
  virtual void OnMsg(int /*time*/, int /*board*/, std::string_view /*text*/) {}
  virtual void OnDamage(int64_t /*line*/, std::string_view /*what*/) {}
};

struct RcgReadOptions {
  bool strict = false;
};

// Reads path (plain or .gz). NotFound / IoError for an unreadable file;
// InvalidArgument when it is not a text game log (no ULG4/5/6 header);
// Corruption on damage in strict mode. Messages name the file and line.
Status ReadRcg(const std::string& path, RcgHandler& handler, const RcgReadOptions& options = {});

// Parses one line (without its newline) into the handler; false on damage,
// with *what saying why. Exposed for tests and fuzzing.
bool ParseRcgLine(std::string_view line, int version, RcgHandler& handler, std::string* what);

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_RCG_READER_H_
