// kickoff_dump.h: the features an agent computed, written as rows with a
// shard's columns (analysis/dataset_writer.cc: `log,cycle,side,team,
// opponent,passer,passer_ball_dist`, the 385 feature columns of level high,
// `receiver,label`) and a shard's number format (fixed, at most six decimals,
// trailing zeros cut, "-0" written "0"), so that a script joins them with the
// extractor's rows of the same match on (cycle, side, passer).
//
// In a dumped row: `log` names the agent ("agent-l7": side and unum of the
// player that computed it), `side`, `team` and `passer` are the holder's
// (its side in the match, its team's name), `passer_ball_dist` the holder's
// distance to the ball as the agent sees it, and `receiver,label` are 0,-1:
// an agent cannot know the receiver of a pass not yet made.
//
// Pure formatting; C++17 standard library only.
#ifndef KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_DUMP_H_
#define KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_DUMP_H_

#include <charconv>
#include <cmath>
#include <string>

#include "integrations/librcsc/kickoff_features.h"

namespace kickoff_librcsc {

// v as a shard writes it.
inline void AppendShardNumber(double v, std::string* out) {
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 6);
  if (ec != std::errc()) {  // |v| beyond 1e57: never a feature; written as is
    out->append(std::to_string(v));
    return;
  }
  char* last = end;
  while (last > buf && last[-1] == '0') {
    --last;
  }
  if (last > buf && last[-1] == '.') {
    --last;
  }
  if (last - buf == 2 && buf[0] == '-' && buf[1] == '0') {
    out->push_back('0');
    return;
  }
  out->append(buf, last);
}

// The header line of a level-high shard (no newline).
inline std::string DumpHeader() {
  std::string h = "log,cycle,side,team,opponent,passer,passer_ball_dist";
  for (const std::string& n : FeatureNames()) {
    h += ',';
    h += n;
  }
  h += ",receiver,label";
  return h;
}

// What a dumped row says besides the features. Team names are rcssserver's
// (1-15 of [A-Za-z0-9_-]), so they need no CSV quoting.
struct DumpRowInfo {
  char agent_side = 'l';  // the agent's side and unum (the `log` column)
  int agent_unum = 0;
  int cycle = 0;
  char holder_side = 'l';
  std::string holder_team, other_team;
  int holder_unum = 0;
  double holder_ball_dist = 0;
};

// One row, with its newline.
inline std::string DumpRow(const DumpRowInfo& info, const Features& f) {
  std::string row = "agent-";
  row += info.agent_side;
  row += std::to_string(info.agent_unum) + ',' + std::to_string(info.cycle) + ',';
  row += info.holder_side;
  row +=
      ',' + info.holder_team + ',' + info.other_team + ',' + std::to_string(info.holder_unum) + ',';
  AppendShardNumber(info.holder_ball_dist, &row);
  for (double v : f) {
    row += ',';
    AppendShardNumber(v, &row);
  }
  row += ",0,-1\n";
  return row;
}

}  // namespace kickoff_librcsc

#endif  // KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_DUMP_H_
