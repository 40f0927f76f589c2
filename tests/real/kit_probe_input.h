// The input of tests/real/kit_probe.cc from a real game log: the log's
// server parameters and player types as rcssserver sends them to a player,
// then, for each of its first play_on records, the fullstate message
// (protocol 18) the server would have sent in that cycle. For the kit's
// real test (tests/real/kit_world_model_test.cc) and benchmark
// (bench/kit_bench.cc). Tests only.
#ifndef KICKOFF_TESTS_REAL_KIT_PROBE_INPUT_H_
#define KICKOFF_TESTS_REAL_KIT_PROBE_INPUT_H_

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "analysis/pass_detector.h"
#include "analysis/rcg_reader.h"

namespace kickoff::testing {

inline constexpr uint32_t kGoalieBit = 0x8;
inline constexpr uint32_t kYellowBit = 0x20000;
// The log's parameters, types and first max_shows play_on records.
class LogRecorder : public kickoff::analysis::RcgHandler {
 public:
  explicit LogRecorder(size_t max_shows) : max_shows_(max_shows) {}

  void OnServerParam(const std::map<std::string, std::string>& p) override {
    server = p;
    log.OnServerParam(p);
  }
  void OnPlayerType(int id, const std::map<std::string, std::string>& p) override {
    types[id] = p;
    log.OnPlayerType(id, p);
  }
  void OnTeam(const kickoff::analysis::RcgTeam& t) override { log.OnTeam(t); }
  void OnPlayMode(int, std::string_view mode) override { play_on_ = mode == "play_on"; }
  void OnShow(const kickoff::analysis::RcgShow& show) override {
    if (play_on_ && shows.size() < max_shows_) {
      shows.push_back(show);
    }
  }

  kickoff::analysis::LogContext log;
  std::map<std::string, std::string> server;
  std::map<int, std::map<std::string, std::string>> types;
  std::vector<kickoff::analysis::RcgShow> shows;

 private:
  size_t max_shows_;
  bool play_on_ = false;
};

inline std::string Params(const char* head, const std::map<std::string, std::string>& params,
                          int id) {
  std::string s = std::string("(") + head + " ";
  if (id >= 0) {
    s += "(id " + std::to_string(id) + ")";
  }
  for (const auto& [k, v] : params) {
    if (k != "id") {
      s += "(" + k + " " + v + ")";
    }
  }
  return s + ")";
}

// The fullstate message (protocol 18) rcssserver sends for show.
inline std::string Fullstate(const kickoff::analysis::RcgShow& show) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "(fullstate %d (pmode play_on) (vmode high normal) (count 0 0 0 0 0 0 0 0) "
                "(arm (movable 0) (expires 0) (target 0 0) (count 0)) (score 0 0) "
                "((b) %.17g %.17g %.17g %.17g)",
                show.time, show.ball_x, show.ball_y, show.ball_vx, show.ball_vy);
  std::string s = buf;
  for (const kickoff::analysis::RcgPlayer& p : show.players) {
    if (!p.present()) {
      continue;
    }
    std::snprintf(buf, sizeof buf,
                  " ((p %c %d%s %d) %.17g %.17g %.17g %.17g %.17g %.17g (stamina %g %g %g %g)%s)",
                  p.side, p.unum, (p.state & kGoalieBit) != 0 ? " g" : "", p.type, p.x, p.y, p.vx,
                  p.vy, p.body, p.neck, p.stamina, p.effort, p.recovery, p.capacity,
                  (p.state & kYellowBit) != 0 ? " y" : "");
    s += buf;
  }
  return s + ")";
}

// The smallest field player's unum of side present in every show.
inline int AlwaysPresent(const std::vector<kickoff::analysis::RcgShow>& shows, char side) {
  for (int u = 2; u <= 11; ++u) {
    const size_t i = (side == 'l' ? 0 : 11) + static_cast<size_t>(u - 1);
    if (std::all_of(shows.begin(), shows.end(),
                    [&](const kickoff::analysis::RcgShow& s) { return s.players[i].present(); })) {
      return u;
    }
  }
  return 0;
}

// Reads log_path (its first max_shows play_on records) and writes the
// probe's input to input_path; false when the log cannot be read.
inline bool WriteProbeInput(const std::string& log_path, const std::string& input_path,
                            LogRecorder* r) {
  if (!kickoff::analysis::ReadRcg(log_path, *r, {.strict = true}).ok()) {
    return false;
  }
  std::ofstream input(input_path);
  input << "S " << Params("server_param", r->server, -1) << "\n";
  for (const auto& [id, params] : r->types) {
    input << "T " << Params("player_type", params, id) << "\n";
  }
  for (const kickoff::analysis::RcgShow& show : r->shows) {
    input << "F " << Fullstate(show) << "\n";
  }
  return static_cast<bool>(input.flush());
}

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_REAL_KIT_PROBE_INPUT_H_
