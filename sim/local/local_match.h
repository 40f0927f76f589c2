// LocalMatch: one minisim match played in one process, without sockets: the
// server's World and two minisim-team TeamBrains, exchanging the protocol's
// messages (sim/server/protocol.h) as the processes do in synch mode.
//
// It plays the game the processes play from the same seeds: the World is
// seeded as minisim seeds it from player::random_seed, each brain as
// minisim-team seeds it from --seed and its side, players connect in the
// processes' order (the left team first, its goalie first), every player
// answers every state before the step, and a team decides once per distinct
// state, as minisim-team does. What the processes add is timing only (a
// reply that misses a synch step, which a loaded machine can cause);
// tests/integration/local_match_test.cc checks that both give the same
// scores. For studies that need thousands of matches (bench/null_bench.cc).
#ifndef KICKOFF_SIM_LOCAL_LOCAL_MATCH_H_
#define KICKOFF_SIM_LOCAL_LOCAL_MATCH_H_

#include <cstdint>
#include <string>

#include "sim/server/world.h"
#include "sim/team/brain.h"

namespace kickoff::sim {

struct LocalMatchConfig {
  Style left;
  Style right;
  uint64_t server_seed = 1;  // minisim's player::random_seed
  uint64_t left_seed = 1;    // the left team's --seed
  uint64_t right_seed = 1;   // the right team's --seed
  WorldConfig world;         // half length, extra time, ... (its seed is server_seed)
};

struct LocalMatchResult {
  int score_l = 0;
  int score_r = 0;
  int cycles = 0;  // the game's clock at time_over
  Vec2 ball;       // where the ball is at time_over
};

// The WorldConfig of configs/servers/minisim.json's options with halves of
// half_time seconds (300: a full match).
WorldConfig MinisimProfileWorld(int half_time_seconds);

LocalMatchResult PlayLocalMatch(const LocalMatchConfig& config);

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_LOCAL_LOCAL_MATCH_H_
