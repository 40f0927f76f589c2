// RcgScan: a small scanner of text game logs (v5/v6) for tests of the
// simulator: shows (time, ball, each player's state, position and kick
// counter), playmode and team records. Not the project's reader (that is
// analysis/); just enough to check what minisim writes.
#ifndef KICKOFF_TESTS_SUPPORT_RCG_SCAN_H_
#define KICKOFF_TESTS_SUPPORT_RCG_SCAN_H_

#include <array>
#include <string>
#include <vector>

namespace kickoff::testing {

struct ScannedPlayer {
  char side = 0;
  int unum = 0;
  unsigned state = 0;
  double x = 0, y = 0;
  int kicks = 0;
};

struct ScannedShow {
  int time = 0;
  double ball_x = 0, ball_y = 0;
  std::array<ScannedPlayer, 22> players{};
};

struct ScannedLog {
  std::string header;  // "ULG5" / "ULG6"
  std::vector<ScannedShow> shows;
  std::vector<std::pair<int, std::string>> playmodes;
  std::vector<std::string> teams;  // the text of each (team ...) record
  std::vector<std::string> msgs;
  int bad_lines = 0;
};

ScannedLog ScanRcg(const std::string& path);

// Players of `side` ('l' or 'r') with a non-zero state in the show.
int CountPresent(const ScannedShow& show, char side);

// Kick counter rises followed by a rise of a teammate's counter, per side
// (index 0 left, 1 right).
std::array<int, 2> CountPasses(const ScannedLog& log);

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_RCG_SCAN_H_
