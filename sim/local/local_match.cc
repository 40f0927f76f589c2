#include "sim/local/local_match.h"

#include <array>

#include "sim/server/protocol.h"
#include "sim/team/world_view.h"

namespace kickoff::sim {
namespace {

// One team as minisim-team plays it: decides once per distinct state, stops
// at time_over.
struct LocalTeam {
  char side;
  TeamBrain brain;
  std::string last_msg;
  std::array<std::string, kTeamSize> cmds;
  bool stopped = false;

  LocalTeam(const Style& style, char s, uint64_t seed) : side(s), brain(style, s, seed) {}

  void Answer(const std::string& msg, World& world) {
    if (stopped) {
      return;
    }
    if (msg != last_msg) {
      WorldView view;
      if (!view.Parse(msg)) {
        return;
      }
      last_msg = msg;
      if (view.mode == PlayMode::kTimeOver) {
        stopped = true;
        return;
      }
      cmds = brain.Decide(view);
    }
    for (int u = 1; u <= kTeamSize; ++u) {
      if (!world.player(side, u).enabled) {
        continue;
      }
      const PlayerDatagram d =
          ParsePlayerDatagram(cmds[static_cast<size_t>(u - 1)] + "(done)", side);
      for (const Command& c : d.commands) {
        world.Queue(side, u, c);
      }
    }
  }
};

}  // namespace

WorldConfig MinisimProfileWorld(int half_time_seconds) {
  WorldConfig w;
  w.half_cycles = half_time_seconds * 10;  // simulator_step 100 ms
  w.extra_half_cycles = 1000;
  w.normal_halves = 2;
  w.extra_halves = 0;  // server::nr_extra_halfs 0
  w.penalty_shoot_outs = false;
  w.auto_mode = true;
  w.connect_wait = 600;
  w.kick_off_wait = 20;
  w.drop_ball_cycles = 100;
  return w;
}

LocalMatchResult PlayLocalMatch(const LocalMatchConfig& config) {
  WorldConfig wc = config.world;
  wc.seed = config.server_seed;
  World world(wc);
  for (char side : {'l', 'r'}) {
    for (int i = 0; i < kTeamSize; ++i) {
      world.Connect(side, i == 0);
    }
  }
  LocalTeam left(config.left, 'l', config.left_seed);
  LocalTeam right(config.right, 'r', config.right_seed);
  std::string msg;
  while (!world.finished()) {
    WriteFullState(world, &msg);
    left.Answer(msg, world);
    right.Answer(msg, world);
    world.Step();
  }
  return {world.score('l'), world.score('r'), world.time(), world.ball().pos};
}

}  // namespace kickoff::sim
