// World: minisim's simulation of one match, after rcssserver's model:
// physics (dash, turn, kick, catch, move; decays, speed and acceleration
// limits, seeded noise), the referee (kick-off, half time, goals, kick-ins,
// corners, goal kicks, free kicks after a catch, time over, extra time and
// a penalty shoot-out), and the auto_mode start-up counters.
//
// Pure and deterministic: no sockets, no clock, no files. The server feeds it
// each cycle's commands (the first body command of a player wins, as in
// rcssserver) and calls Step(); the same seed and commands give the same
// world. Not thread-safe; owned by the Server.
#ifndef KICKOFF_SIM_SERVER_WORLD_H_
#define KICKOFF_SIM_SERVER_WORLD_H_

#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "sim/common/geom.h"
#include "sim/common/params.h"
#include "sim/common/playmode.h"

namespace kickoff::sim {

// rcssserver's player state bits (rcssserver-reference.md §3.3).
enum PlayerFlag : uint32_t {
  kStand = 0x1,
  kKick = 0x2,
  kKickFault = 0x4,
  kGoalie = 0x8,
  kCatch = 0x10,
  kCatchFault = 0x20,
  kBallCollide = 0x400,
};

// Indexes into Player::counters, in the order of the log's (c ...) group.
enum Counter {
  kCountKick = 0,
  kCountDash,
  kCountTurn,
  kCountCatch,
  kCountMove,
  kCountTurnNeck,
  kCountChangeView,
  kCountSay,
  kCountTackle,
  kCountPointTo,
  kCountAttentionTo,
  kCountChangeFocus,
  kCounterCount,
};

enum class BodyCommand { kNone, kMove, kDash, kTurn, kKick, kCatch };

struct Command {
  BodyCommand body = BodyCommand::kNone;
  double a = 0;  // move x, dash power, turn moment, kick power, catch direction
  double b = 0;  // move y, dash direction, kick direction
  bool turn_neck = false;
  double neck = 0;
};

struct Player {
  bool connected = false;  // ever initialised
  bool enabled = false;    // connected and not dropped out
  char side = 'l';
  int unum = 0;
  bool goalie = false;
  int type = 0;
  Vec2 pos;
  Vec2 vel;
  double body = 0;
  double neck = 0;
  double stamina = kStaminaMax;
  double effort = kEffortMax;
  double recovery = kRecoverMax;
  double capacity = kStaminaCapacity;
  uint32_t flags = 0;  // this cycle's state bits (without kStand/kGoalie)
  std::array<int, kCounterCount> counters{};
  Command pending;
  int catch_ban = 0;
};

struct Ball {
  Vec2 pos;
  Vec2 vel;
};

struct WorldConfig {
  int half_cycles = 3000;        // half_time * 10; <= 0: no limit
  int extra_half_cycles = 1000;  // extra_half_time * 10
  int normal_halves = 2;
  int extra_halves = 2;
  bool penalty_shoot_outs = true;
  bool auto_mode = true;
  int connect_wait = 300;
  int kick_off_wait = 100;
  int drop_ball_cycles = 100;
  int goal_pause_cycles = 50;
  uint64_t seed = 1;
};

// A referee call for the text log, at the time it was made.
struct RefereeEvent {
  int time;
  std::string text;
};

struct PenaltyScore {
  int taken = 0;
  int scored = 0;
};

class World {
 public:
  explicit World(const WorldConfig& config);

  // Adds a player; returns its unum (1-11, in connection order), or 0 when
  // the side is full. The first player of a side may be the goalie.
  int Connect(char side, bool goalie);
  // The player leaves or crashed: disabled and parked off the pitch.
  void Disable(char side, int unum);

  Player& player(char side, int unum) { return players_[Index(side, unum)]; }
  const Player& player(char side, int unum) const { return players_[Index(side, unum)]; }
  const std::array<Player, 2 * kTeamSize>& players() const { return players_; }
  const Ball& ball() const { return ball_; }

  // Queues a command for this cycle. A second body command in one cycle is
  // ignored (rcssserver executes the first one received).
  void Queue(char side, int unum, const Command& c);

  // Advances one simulation step.
  void Step();

  int time() const { return time_; }
  int stoppage() const { return stoppage_; }
  PlayMode mode() const { return mode_; }
  int score(char side) const { return side == 'l' ? score_l_ : score_r_; }
  const PenaltyScore& penalties(char side) const { return side == 'l' ? pen_l_ : pen_r_; }
  bool penalties_taken() const { return pen_l_.taken + pen_r_.taken > 0; }
  bool finished() const { return mode_ == PlayMode::kTimeOver; }
  // True from the first kick-off on.
  bool started() const { return started_; }
  // Whether the last step is one the game log records: rcssserver writes no
  // records for steps in before_kick_off, nor for the step that ends in it.
  bool last_step_logged() const { return last_step_logged_; }
  int connected(char side) const;

  // Calls made since the last call (for the text log).
  std::vector<RefereeEvent> TakeEvents();

  // Ends the match now (a signal, or synch-mode clients that stopped).
  void ForceTimeOver();

 private:
  static size_t Index(char side, int unum) { return (side == 'l' ? 0 : kTeamSize) + unum - 1; }
  double Noise(double max);
  void ChangeMode(PlayMode m);
  void Referee(const std::string& text);
  // What a step's commands do to the ball and the play mode, gathered.
  struct StepEffects {
    Vec2 ball_accel;
    bool setplay_kicked = false;
    bool penalty_kicked = false;
  };
  void Turn(Player& p, const Command& c);
  void Dash(Player& p, const Command& c);
  void Kick(Player& p, const Command& c, char setplay_side, StepEffects& fx);
  void Catch(Player& p, const Command& c, StepEffects& fx);
  void ExecuteCommands();
  void MovePlayers();
  void MoveBall();
  void Collide();
  void CheckAutoMode();
  void CheckBall();
  void CheckSetPlay();
  void CheckTime();
  void KickOff(char side);
  void PlaceForKickOff(char kicking_side);
  void KeepOpponentsAway();
  void EndHalf();
  void StartPenalties();
  void SetupPenalty();
  void CheckPenalty();
  void EndPenalty(bool scored);
  bool PenaltiesDecided() const;
  bool AnySideAbsent() const;

  WorldConfig config_;
  std::mt19937_64 rng_;
  std::array<Player, 2 * kTeamSize> players_;
  Ball ball_;
  int time_ = 0;
  int stoppage_ = 0;
  PlayMode mode_ = PlayMode::kBeforeKickOff;
  int mode_cycles_ = 0;  // steps spent in the current mode
  int score_l_ = 0;
  int score_r_ = 0;
  int half_ = 0;      // halves started so far
  int half_end_ = 0;  // time at which the current half ends
  bool started_ = false;
  bool penalty_phase_ = false;
  PenaltyScore pen_l_;
  PenaltyScore pen_r_;
  char pen_side_ = 'l';  // side taking the current penalty
  int pen_kicker_ = 0;
  int connect_countdown_;
  int kick_off_countdown_;
  char last_touch_ = 0;
  bool last_step_logged_ = false;
  std::vector<RefereeEvent> events_;
};

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_SERVER_WORLD_H_
