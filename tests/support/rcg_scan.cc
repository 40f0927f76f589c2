#include "tests/support/rcg_scan.h"

#include <cstdio>
#include <cstring>
#include <fstream>

namespace kickoff::testing {
namespace {

bool ParseShow(const std::string& line, ScannedShow* show) {
  const char* p = line.c_str();
  int n = 0;
  if (std::sscanf(p, "(show %d ((b) %lf %lf%n", &show->time, &show->ball_x, &show->ball_y, &n) !=
      3) {
    return false;
  }
  p += n;
  for (auto& pl : show->players) {
    const char* start = std::strstr(p, "((");
    if (start == nullptr) {
      return false;
    }
    char side = 0;
    int unum = 0;
    int type = 0;
    char state[16] = {0};
    if (std::sscanf(start, "((%c %d) %d %15s %lf %lf", &side, &unum, &type, state, &pl.x, &pl.y) !=
        6) {
      return false;
    }
    pl.side = side;
    pl.unum = unum;
    pl.state = static_cast<unsigned>(std::strtoul(state, nullptr, 0));
    const char* c = std::strstr(start, "(c ");
    if (c == nullptr || std::sscanf(c, "(c %d", &pl.kicks) != 1) {
      return false;
    }
    p = c + 3;
  }
  return true;
}

}  // namespace

ScannedLog ScanRcg(const std::string& path) {
  ScannedLog log;
  std::ifstream in(path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      log.header = line;
      first = false;
      continue;
    }
    if (line.rfind("(show ", 0) == 0) {
      ScannedShow s;
      if (ParseShow(line, &s)) {
        log.shows.push_back(s);
      } else {
        ++log.bad_lines;
      }
    } else if (line.rfind("(playmode ", 0) == 0) {
      int t = 0;
      char mode[64] = {0};
      if (std::sscanf(line.c_str(), "(playmode %d %63[^)])", &t, mode) == 2) {
        log.playmodes.emplace_back(t, mode);
      } else {
        ++log.bad_lines;
      }
    } else if (line.rfind("(team ", 0) == 0) {
      log.teams.push_back(line);
    } else if (line.rfind("(msg ", 0) == 0) {
      log.msgs.push_back(line);
    } else if (line.rfind("(server_param", 0) != 0 && line.rfind("(player_param", 0) != 0 &&
               line.rfind("(player_type", 0) != 0) {
      ++log.bad_lines;
    }
  }
  return log;
}

int CountPresent(const ScannedShow& show, char side) {
  int n = 0;
  for (const auto& p : show.players) {
    n += (p.side == side && p.state != 0) ? 1 : 0;
  }
  return n;
}

std::array<int, 2> CountPasses(const ScannedLog& log) {
  std::array<int, 2> passes{};
  int last = -1;  // index 0..21 of the last kicker
  for (size_t i = 1; i < log.shows.size(); ++i) {
    for (int j = 0; j < 22; ++j) {
      if (log.shows[i].players[j].kicks > log.shows[i - 1].players[j].kicks) {
        if (last >= 0 && last != j && (last < 11) == (j < 11)) {
          ++passes[j < 11 ? 0 : 1];
        }
        last = j;
      }
    }
  }
  return passes;
}

}  // namespace kickoff::testing
