#include "sim/server/world.h"

#include <algorithm>
#include <cmath>

namespace kickoff::sim {
namespace {

constexpr int kPenaltySetupCycles = 10;
constexpr int kPenaltyReadyCycles = 50;
constexpr int kPenaltyTakenCycles = 150;
constexpr int kPenaltyPauseCycles = 10;
constexpr int kPenaltyKicks = 5;
constexpr int kPenaltyMaxExtraKicks = 5;
constexpr double kPenaltySpotX = 41.5;

double SideSign(char side) { return side == 'l' ? 1.0 : -1.0; }
char Other(char side) { return side == 'l' ? 'r' : 'l'; }

Vec2 Rotate(Vec2 v, double deg) {
  double c = std::cos(deg * kDeg);
  double s = std::sin(deg * kDeg);
  return {v.x * c - v.y * s, v.x * s + v.y * c};
}

Vec2 ParkingSpot(char side, int unum) { return {-3.0 * unum * SideSign(side), -37.0}; }

PlayMode ModeFor(char side, PlayMode left, PlayMode right) { return side == 'l' ? left : right; }

bool IsPenaltyMode(PlayMode m) {
  switch (m) {
    case PlayMode::kPenaltySetupL:
    case PlayMode::kPenaltySetupR:
    case PlayMode::kPenaltyReadyL:
    case PlayMode::kPenaltyReadyR:
    case PlayMode::kPenaltyTakenL:
    case PlayMode::kPenaltyTakenR:
    case PlayMode::kPenaltyMissL:
    case PlayMode::kPenaltyMissR:
    case PlayMode::kPenaltyScoreL:
    case PlayMode::kPenaltyScoreR:
      return true;
    default:
      return false;
  }
}

}  // namespace

World::World(const WorldConfig& config)
    : config_(config),
      rng_(config.seed),
      connect_countdown_(config.connect_wait),
      kick_off_countdown_(config.kick_off_wait) {
  for (size_t i = 0; i < players_.size(); ++i) {
    Player& p = players_[i];
    p.side = i < kTeamSize ? 'l' : 'r';
    p.unum = static_cast<int>(i % kTeamSize) + 1;
    p.pos = ParkingSpot(p.side, p.unum);
    p.body = p.side == 'l' ? 0.0 : 180.0;
  }
}

double World::Noise(double max) {
  if (max <= 0) {
    return 0;
  }
  // Uniform in [-max, max], from the raw generator so that every platform
  // with the same seed draws the same numbers.
  double u = static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
  return (2.0 * u - 1.0) * max;
}

int World::Connect(char side, bool goalie) {
  for (int u = 1; u <= kTeamSize; ++u) {
    Player& p = player(side, u);
    if (p.connected) {
      continue;
    }
    if (goalie) {
      for (int v = 1; v <= kTeamSize; ++v) {
        if (player(side, v).connected && player(side, v).goalie) {
          return 0;  // at most one goalie a side
        }
      }
    }
    p.connected = true;
    p.enabled = true;
    p.goalie = goalie;
    return u;
  }
  return 0;
}

void World::Disable(char side, int unum) {
  Player& p = player(side, unum);
  p.enabled = false;
  p.pos = ParkingSpot(side, unum);
  p.vel = {};
  p.pending = {};
}

int World::connected(char side) const {
  int n = 0;
  for (int u = 1; u <= kTeamSize; ++u) {
    n += player(side, u).enabled ? 1 : 0;
  }
  return n;
}

void World::Queue(char side, int unum, const Command& c) {
  Player& p = player(side, unum);
  if (!p.enabled) {
    return;
  }
  if (c.turn_neck) {
    p.pending.turn_neck = true;
    p.pending.neck = c.neck;
  }
  if (p.pending.body == BodyCommand::kNone && c.body != BodyCommand::kNone) {
    p.pending.body = c.body;
    p.pending.a = c.a;
    p.pending.b = c.b;
  }
}

std::vector<RefereeEvent> World::TakeEvents() {
  std::vector<RefereeEvent> out;
  out.swap(events_);
  return out;
}

void World::Referee(const std::string& text) { events_.push_back({time_, text}); }

void World::ChangeMode(PlayMode m) {
  mode_ = m;
  mode_cycles_ = 0;
  if (m != PlayMode::kGoalL && m != PlayMode::kGoalR) {
    Referee(std::string(PlayModeName(m)));
  }
}

void World::ForceTimeOver() {
  if (mode_ != PlayMode::kTimeOver) {
    ChangeMode(PlayMode::kTimeOver);
  }
}

bool World::AnySideAbsent() const { return connected('l') == 0 || connected('r') == 0; }

void World::Step() {
  if (finished()) {
    return;
  }
  const bool clock_runs =
      mode_ != PlayMode::kBeforeKickOff && mode_ != PlayMode::kGoalL && mode_ != PlayMode::kGoalR;
  if (clock_runs) {
    ++time_;
  } else {
    ++stoppage_;
  }
  for (Player& p : players_) {
    p.flags = 0;
    if (p.catch_ban > 0) {
      --p.catch_ban;
    }
  }
  const PlayMode before = mode_;
  ExecuteCommands();
  if (before != PlayMode::kBeforeKickOff) {
    // Nothing moves, tires or draws noise before a kick-off, so the world at
    // kick-off does not depend on how long the teams took to connect.
    MovePlayers();
    MoveBall();
    Collide();
  }
  ++mode_cycles_;

  if (mode_ == PlayMode::kBeforeKickOff) {
    CheckAutoMode();
  } else if (mode_ == PlayMode::kGoalL || mode_ == PlayMode::kGoalR) {
    if (mode_cycles_ >= config_.goal_pause_cycles) {
      KickOff(mode_ == PlayMode::kGoalL ? 'r' : 'l');
    }
  } else if (IsPenaltyMode(mode_)) {
    CheckPenalty();
  } else if (mode_ == before) {
    CheckBall();
    if (IsSetPlay(mode_) && mode_ == before) {
      CheckSetPlay();
    }
  }
  if (IsSetPlay(mode_)) {
    KeepOpponentsAway();
  }
  CheckTime();
  last_step_logged_ = before != PlayMode::kBeforeKickOff && mode_ != PlayMode::kBeforeKickOff;
}

void World::Turn(Player& p, const Command& c) {
  ++p.counters[kCountTurn];
  double moment = std::clamp(c.a, -180.0, 180.0);
  moment *= 1.0 + Noise(kPlayerRand);
  p.body = NormalizeAngle(p.body + moment / (1.0 + kInertiaMoment * p.vel.Length()));
}

void World::Dash(Player& p, const Command& c) {
  ++p.counters[kCountDash];
  if (mode_ == PlayMode::kGoalL || mode_ == PlayMode::kGoalR) {
    return;
  }
  double power = std::clamp(c.a, kMinPower, kMaxPower);
  double need = std::abs(power);
  if (need > p.stamina + 50.0) {  // extra_stamina
    power = std::copysign(std::max(0.0, p.stamina + 50.0), power);
    need = std::abs(power);
  }
  p.stamina = std::max(0.0, p.stamina - need);
  double dir = std::clamp(c.b, -180.0, 180.0);
  double rate = power < 0 ? 0.6 : 1.0;  // back_dash_rate
  Vec2 accel = Vec2::Polar(std::abs(power) * kDashPowerRate * p.effort * rate,
                           p.body + dir + (power < 0 ? 180.0 : 0.0));
  p.vel += accel.Clamped(kPlayerAccelMax);
}

void World::Kick(Player& p, const Command& c, char setplay_side, StepEffects& fx) {
  double power = std::clamp(c.a, 0.0, kMaxPower);
  double dir = std::clamp(c.b, -180.0, 180.0);
  Vec2 rel = ball_.pos - p.pos;
  double dist = rel.Length();
  bool legal = mode_ == PlayMode::kPlayOn || (setplay_side == p.side);
  if (mode_ == ModeFor(pen_side_, PlayMode::kPenaltyReadyL, PlayMode::kPenaltyReadyR)) {
    legal = p.side == pen_side_ && p.unum == pen_kicker_;
  }
  if (!legal || dist > kKickableArea) {
    p.flags |= kKick | kKickFault;
    return;
  }
  p.flags |= kKick;
  ++p.counters[kCountKick];
  double dir_diff = std::abs(NormalizeAngle(rel.Dir() - p.body));
  double dist_ball = std::max(0.0, dist - kPlayerSize - kBallSize);
  double eff =
      power * kKickPowerRate * (1.0 - 0.25 * dir_diff / 180.0 - 0.25 * dist_ball / kKickableMargin);
  Vec2 accel = Vec2::Polar(eff, p.body + dir);
  double maxrnd = kKickRand * power / kMaxPower *
                  (0.5 + 0.25 * (dist_ball / kKickableMargin + dir_diff / 180.0));
  accel += Vec2{Noise(maxrnd), Noise(maxrnd)};
  fx.ball_accel += accel;
  last_touch_ = p.side;
  if (setplay_side == p.side) {
    fx.setplay_kicked = true;
  }
  if (IsPenaltyMode(mode_)) {
    fx.penalty_kicked = true;
  }
}

void World::Catch(Player& p, const Command& c, StepEffects& fx) {
  ++p.counters[kCountCatch];
  bool in_play = mode_ == PlayMode::kPlayOn ||
                 (mode_ == ModeFor(pen_side_, PlayMode::kPenaltyTakenL, PlayMode::kPenaltyTakenR) &&
                  p.side != pen_side_);
  // The goalie's own penalty area (during penalties: the goal it defends).
  double goal_x = -kPitchHalfLength * SideSign(p.side);
  if (penalty_phase_) {
    goal_x = pen_side_ == 'l' ? kPitchHalfLength : -kPitchHalfLength;
  }
  bool in_area = std::abs(ball_.pos.x - goal_x) <= kPenaltyAreaLength &&
                 std::abs(ball_.pos.y) <= kPenaltyAreaHalfWidth;
  Vec2 rel = Rotate(ball_.pos - p.pos, -(p.body + std::clamp(c.a, -180.0, 180.0)));
  bool reach =
      rel.x >= 0 && rel.x <= kCatchableAreaLength && std::abs(rel.y) <= kCatchableAreaWidth / 2.0;
  if (!p.goalie || !in_play || p.catch_ban > 0 || !in_area || !reach) {
    p.flags |= kCatch | kCatchFault;
    p.catch_ban = kCatchBanCycle;
    return;
  }
  p.flags |= kCatch;
  p.catch_ban = kCatchBanCycle;
  last_touch_ = p.side;
  if (penalty_phase_) {
    ball_.vel = {};
    EndPenalty(false);
    return;
  }
  ball_.pos = p.pos + Vec2::Polar(kPlayerSize + kBallSize + 0.3, p.body);
  ball_.vel = {};
  fx.ball_accel = {};
  Referee(std::string("goalie_catch_ball_") + p.side);
  ChangeMode(ModeFor(p.side, PlayMode::kFreeKickL, PlayMode::kFreeKickR));
}

void World::ExecuteCommands() {
  const bool can_move =
      mode_ == PlayMode::kBeforeKickOff || mode_ == PlayMode::kGoalL || mode_ == PlayMode::kGoalR;
  const bool frozen = mode_ == PlayMode::kBeforeKickOff || mode_ == PlayMode::kTimeOver;
  const char setplay_side = IsSetPlay(mode_) ? PlayModeSide(mode_) : 0;
  StepEffects fx;
  for (Player& p : players_) {
    if (!p.enabled) {
      continue;
    }
    Command c = p.pending;
    p.pending = {};
    if (c.turn_neck && !frozen) {
      p.neck = std::clamp(p.neck + std::clamp(c.neck, -180.0, 180.0), -90.0, 90.0);
      ++p.counters[kCountTurnNeck];
    }
    switch (c.body) {
      case BodyCommand::kNone:
        break;
      case BodyCommand::kMove:
        if (can_move) {
          p.pos = {std::clamp(c.a, -kPitchHalfLength, kPitchHalfLength),
                   std::clamp(c.b, -kPitchHalfWidth, kPitchHalfWidth)};
          p.vel = {};
          ++p.counters[kCountMove];
        }
        break;
      case BodyCommand::kTurn:
        if (!frozen) {
          Turn(p, c);
        }
        break;
      case BodyCommand::kDash:
        if (!frozen) {
          Dash(p, c);
        }
        break;
      case BodyCommand::kKick:
        Kick(p, c, setplay_side, fx);
        break;
      case BodyCommand::kCatch:
        Catch(p, c, fx);
        break;
    }
  }
  if (fx.ball_accel.x != 0 || fx.ball_accel.y != 0) {
    ball_.vel += fx.ball_accel.Clamped(kBallAccelMax);
  }
  if (fx.setplay_kicked && IsSetPlay(mode_)) {
    ChangeMode(PlayMode::kPlayOn);
  }
  if (fx.penalty_kicked &&
      mode_ == ModeFor(pen_side_, PlayMode::kPenaltyReadyL, PlayMode::kPenaltyReadyR)) {
    ChangeMode(ModeFor(pen_side_, PlayMode::kPenaltyTakenL, PlayMode::kPenaltyTakenR));
  }
}

void World::MovePlayers() {
  for (Player& p : players_) {
    if (!p.enabled) {
      continue;
    }
    double speed = p.vel.Length();
    if (speed > 0) {
      p.vel += Vec2{Noise(kPlayerRand * speed), Noise(kPlayerRand * speed)};
    }
    p.vel = p.vel.Clamped(kPlayerSpeedMax);
    p.pos += p.vel;
    p.vel *= kPlayerDecay;
    // Stamina: recover, and let effort follow how tired the player is.
    double inc = std::min(p.recovery * kStaminaIncMax, p.capacity);
    p.stamina = std::min(kStaminaMax, p.stamina + inc);
    p.capacity = std::max(0.0, p.capacity - inc);
    if (p.stamina < 0.3 * kStaminaMax) {
      p.effort = std::max(kEffortMin, p.effort - 0.005);
    } else if (p.stamina > 0.6 * kStaminaMax) {
      p.effort = std::min(kEffortMax, p.effort + 0.01);
    }
  }
}

void World::MoveBall() {
  double speed = ball_.vel.Length();
  if (speed > 0) {
    ball_.vel += Vec2{Noise(kBallRand * speed), Noise(kBallRand * speed)};
  }
  ball_.vel = ball_.vel.Clamped(kBallSpeedMax);
  ball_.pos += ball_.vel;
  ball_.vel *= kBallDecay;
  if (ball_.vel.Length() < 1e-4) {
    ball_.vel = {};
  }
}

void World::Collide() {
  if (mode_ != PlayMode::kPlayOn) {
    return;
  }
  constexpr double kMin = kPlayerSize + kBallSize;
  for (Player& p : players_) {
    if (!p.enabled) {
      continue;
    }
    Vec2 rel = ball_.pos - p.pos;
    double d = rel.Length();
    if (d < kMin) {
      ball_.pos = p.pos + (d > 1e-9 ? rel / d : Vec2{1, 0}) * kMin;
      ball_.vel *= -0.1;
      p.flags |= kBallCollide;
    }
  }
}

void World::CheckAutoMode() {
  if (!config_.auto_mode) {
    return;
  }
  bool all = connected('l') == kTeamSize && connected('r') == kTeamSize;
  if (all || time_ > 0) {
    if (--kick_off_countdown_ <= 0) {
      KickOff(half_ % 2 == 0 ? 'l' : 'r');
    }
  } else if (--connect_countdown_ <= 0) {
    KickOff(half_ % 2 == 0 ? 'l' : 'r');
  }
}

void World::KickOff(char side) {
  if (!started_ || mode_ == PlayMode::kBeforeKickOff) {
    const bool extra = half_ >= config_.normal_halves;
    half_end_ = time_ + (extra ? config_.extra_half_cycles : config_.half_cycles);
  }
  started_ = true;
  ball_ = {};
  PlaceForKickOff(side);
  ChangeMode(ModeFor(side, PlayMode::kKickOffL, PlayMode::kKickOffR));
}

void World::PlaceForKickOff(char kicking_side) {
  for (Player& p : players_) {
    if (!p.enabled) {
      continue;
    }
    p.vel = {};
    // Each side stays in its own half ...
    double own = -SideSign(p.side);
    if (p.pos.x * own < 0) {
      p.pos.x = -p.pos.x;
    }
    if (std::abs(p.pos.x) < 0.1 && p.side != kicking_side) {
      p.pos.x = own * 0.5;
    }
    // ... and the defending side outside the centre circle.
    if (p.side != kicking_side && p.pos.Length() < kCenterCircleRadius) {
      Vec2 dir = p.pos.Length() > 1e-6 ? p.pos.Normalized() : Vec2{own, 0};
      p.pos = dir * kCenterCircleRadius;
    }
  }
}

void World::KeepOpponentsAway() {
  char side = PlayModeSide(mode_);
  for (Player& p : players_) {
    if (!p.enabled || p.side == side) {
      continue;
    }
    Vec2 rel = p.pos - ball_.pos;
    double d = rel.Length();
    if (d < kCenterCircleRadius) {
      Vec2 dir = d > 1e-6 ? rel / d : Vec2{-SideSign(side), 0};
      p.pos = ball_.pos + dir * kCenterCircleRadius;
    }
  }
}

void World::CheckBall() {
  const Vec2 b = ball_.pos;
  const double line_x = kPitchHalfLength + kBallSize;
  const double line_y = kPitchHalfWidth + kBallSize;
  if (std::abs(b.x) > line_x) {
    const char defender = b.x > 0 ? 'r' : 'l';
    const char attacker = Other(defender);
    const double sx = b.x > 0 ? 1.0 : -1.0;
    const double sy = b.y >= 0 ? 1.0 : -1.0;
    if (std::abs(b.y) < kGoalHalfWidth) {
      int& score = attacker == 'l' ? score_l_ : score_r_;
      ++score;
      Referee(std::string("goal_") + attacker + "_" + std::to_string(score));
      ChangeMode(ModeFor(attacker, PlayMode::kGoalL, PlayMode::kGoalR));
      ball_.vel = {};
      return;
    }
    ball_.vel = {};
    if (last_touch_ == attacker) {
      ball_.pos = {sx * (kPitchHalfLength - 5.5), sy * 9.16};
      ChangeMode(ModeFor(defender, PlayMode::kGoalKickL, PlayMode::kGoalKickR));
    } else {
      ball_.pos = {sx * (kPitchHalfLength - 0.5), sy * (kPitchHalfWidth - 0.5)};
      ChangeMode(ModeFor(attacker, PlayMode::kCornerKickL, PlayMode::kCornerKickR));
    }
    return;
  }
  if (std::abs(b.y) > line_y) {
    const char taker = last_touch_ == 'l' ? 'r' : 'l';
    ball_.pos = {std::clamp(b.x, -kPitchHalfLength, kPitchHalfLength),
                 (b.y > 0 ? 1.0 : -1.0) * kPitchHalfWidth};
    ball_.vel = {};
    ChangeMode(ModeFor(taker, PlayMode::kKickInL, PlayMode::kKickInR));
  }
}

void World::CheckSetPlay() {
  // The ball waits at its spot until the kicking side plays it.
  ball_.vel = {};
  if (mode_cycles_ > config_.drop_ball_cycles) {
    Referee("drop_ball");
    ChangeMode(PlayMode::kPlayOn);
  }
}

void World::CheckTime() {
  if (!started_ || penalty_phase_ || mode_ == PlayMode::kBeforeKickOff || finished() ||
      config_.half_cycles <= 0 || time_ < half_end_) {
    return;
  }
  EndHalf();
}

void World::EndHalf() {
  const int played = half_ + 1;
  const int all = config_.normal_halves + config_.extra_halves;
  const bool drawn = score_l_ == score_r_;
  auto finish = [&](const char* call) {
    Referee(call);
    ChangeMode(PlayMode::kTimeOver);
  };
  if (played < config_.normal_halves) {
    Referee("half_time");
  } else if (played == config_.normal_halves) {
    if (!drawn) {
      return finish("time_up");
    }
    if (config_.extra_halves > 0) {
      if (AnySideAbsent()) {
        return finish("time_up_without_a_team");
      }
      Referee("time_extended");
    } else if (config_.penalty_shoot_outs && !AnySideAbsent()) {
      return StartPenalties();
    } else {
      return finish("time_up");
    }
  } else if (played < all) {
    if (!drawn) {
      return finish("time_up");
    }
    Referee("half_time");
  } else {
    if (drawn && config_.penalty_shoot_outs && !AnySideAbsent()) {
      return StartPenalties();
    }
    return finish("time_up");
  }
  half_ = played;
  kick_off_countdown_ = config_.kick_off_wait;
  ball_ = {};
  ChangeMode(PlayMode::kBeforeKickOff);
}

void World::StartPenalties() {
  penalty_phase_ = true;
  pen_side_ = 'l';
  SetupPenalty();
}

void World::SetupPenalty() {
  const PenaltyScore& mine = penalties(pen_side_);
  // Kickers in turn: unum 11, 10, ..., 2, then again.
  pen_kicker_ = kTeamSize - (mine.taken % (kTeamSize - 1));
  const double gx = pen_side_ == 'l' ? kPitchHalfLength : -kPitchHalfLength;
  const double toward = gx > 0 ? 1.0 : -1.0;
  ball_ = {};
  ball_.pos = {toward * kPenaltySpotX, 0};
  int slot = 0;
  for (Player& p : players_) {
    if (!p.enabled) {
      continue;
    }
    p.vel = {};
    if (p.side == pen_side_ && p.unum == pen_kicker_) {
      p.pos = ball_.pos - Vec2{toward * 2.0, 0};
      p.body = toward > 0 ? 0.0 : 180.0;
    } else if (p.side != pen_side_ && p.goalie) {
      p.pos = {gx - toward * 0.5, 0};
      p.body = toward > 0 ? 180.0 : 0.0;
    } else {
      p.pos = Vec2::Polar(kCenterCircleRadius - 1.0, 360.0 * slot / 22.0);
      ++slot;
    }
  }
  ChangeMode(ModeFor(pen_side_, PlayMode::kPenaltySetupL, PlayMode::kPenaltySetupR));
}

void World::CheckPenalty() {
  const char s = pen_side_;
  const double gx = s == 'l' ? kPitchHalfLength : -kPitchHalfLength;
  if (mode_ == ModeFor(s, PlayMode::kPenaltySetupL, PlayMode::kPenaltySetupR)) {
    ball_.vel = {};
    if (mode_cycles_ >= kPenaltySetupCycles) {
      ChangeMode(ModeFor(s, PlayMode::kPenaltyReadyL, PlayMode::kPenaltyReadyR));
    }
  } else if (mode_ == ModeFor(s, PlayMode::kPenaltyReadyL, PlayMode::kPenaltyReadyR)) {
    if (mode_cycles_ >= kPenaltyReadyCycles) {
      EndPenalty(false);
    }
  } else if (mode_ == ModeFor(s, PlayMode::kPenaltyTakenL, PlayMode::kPenaltyTakenR)) {
    const Vec2 b = ball_.pos;
    if (std::abs(b.x) > kPitchHalfLength + kBallSize && b.x * gx > 0 &&
        std::abs(b.y) < kGoalHalfWidth) {
      EndPenalty(true);
    } else if (std::abs(b.x) > kPitchHalfLength + kBallSize || std::abs(b.y) > kPitchHalfWidth ||
               ball_.vel.Length() < 0.05 || ball_.vel.x * gx < 0 ||
               mode_cycles_ >= kPenaltyTakenCycles) {
      EndPenalty(false);
    }
  } else if (mode_cycles_ >= kPenaltyPauseCycles) {  // score or miss shown
    if (PenaltiesDecided()) {
      const int l = pen_l_.scored;
      const int r = pen_r_.scored;
      Referee(l > r ? "penalty_winner_l" : (r > l ? "penalty_winner_r" : "penalty_draw"));
      ChangeMode(PlayMode::kTimeOver);
      return;
    }
    pen_side_ = Other(s);
    SetupPenalty();
  }
}

void World::EndPenalty(bool scored) {
  PenaltyScore& ps = pen_side_ == 'l' ? pen_l_ : pen_r_;
  ++ps.taken;
  if (scored) {
    ++ps.scored;
  }
  ChangeMode(scored ? ModeFor(pen_side_, PlayMode::kPenaltyScoreL, PlayMode::kPenaltyScoreR)
                    : ModeFor(pen_side_, PlayMode::kPenaltyMissL, PlayMode::kPenaltyMissR));
}

bool World::PenaltiesDecided() const {
  const PenaltyScore& l = pen_l_;
  const PenaltyScore& r = pen_r_;
  if (l.taken < kPenaltyKicks || r.taken < kPenaltyKicks) {
    // Decided early when one side cannot catch up with its remaining kicks.
    int left_max = l.scored + (kPenaltyKicks - std::min(l.taken, kPenaltyKicks));
    int right_max = r.scored + (kPenaltyKicks - std::min(r.taken, kPenaltyKicks));
    return left_max < r.scored || right_max < l.scored;
  }
  if (l.taken != r.taken) {
    return false;  // sudden death: both kick in each round
  }
  if (l.scored != r.scored) {
    return true;
  }
  return l.taken >= kPenaltyKicks + kPenaltyMaxExtraKicks;  // a draw after all extra kicks
}

}  // namespace kickoff::sim
