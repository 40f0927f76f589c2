// WorldView: what a minisim-team player knows each cycle, parsed from the
// server's (fullstate ...) message (grammar in sim/README.md).
#ifndef KICKOFF_SIM_TEAM_WORLD_VIEW_H_
#define KICKOFF_SIM_TEAM_WORLD_VIEW_H_

#include <array>
#include <string>
#include <string_view>

#include "sim/common/geom.h"
#include "sim/common/params.h"
#include "sim/common/playmode.h"

namespace kickoff::sim {

struct SeenPlayer {
  bool present = false;
  bool goalie = false;
  Vec2 pos;
  Vec2 vel;
  double body = 0;  // degrees
  double stamina = kStaminaMax;
};

struct WorldView {
  int time = 0;
  PlayMode mode = PlayMode::kBeforeKickOff;
  int score_l = 0;
  int score_r = 0;
  Vec2 ball;
  Vec2 ball_vel;
  // [0] left side, [1] right side; index unum - 1.
  std::array<std::array<SeenPlayer, kTeamSize>, 2> players{};

  // Parses a fullstate message; false when it is not one.
  bool Parse(std::string_view msg);

  // The same world seen by `side` with its goal at -x: for the right side
  // every position and velocity is turned by 180 degrees.
  WorldView InTeamFrame(char side) const;
};

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_TEAM_WORLD_VIEW_H_
