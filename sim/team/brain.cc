#include "sim/team/brain.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "analysis/pass_features.h"

namespace kickoff::sim {
namespace {

constexpr Vec2 kTheirGoal{kPitchHalfLength, 0};
constexpr Vec2 kOurGoal{-kPitchHalfLength, 0};
constexpr int kNoReach = 99;

std::string Fmt(const char* fmt, double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

std::string Fmt(const char* fmt, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, a);
  return buf;
}

bool InOwnPenaltyArea(Vec2 p) {
  return p.x < -kPitchHalfLength + kPenaltyAreaLength && std::abs(p.y) < kPenaltyAreaHalfWidth;
}

Style MakeStyle(const std::string& name, std::initializer_list<Vec2> field, PassRule rule,
                double pass_noise, double dash, double kick_noise, double shoot, double safety,
                bool marking) {
  Style s;
  s.name = name;
  s.formation[0] = {-50, 0};
  size_t i = 1;
  for (Vec2 p : field) {
    s.formation[i++] = p;
  }
  s.rule = rule;
  s.pass_noise = pass_noise;
  s.dash_power = dash;
  s.kick_noise = kick_noise;
  s.shoot_distance = shoot;
  s.safety = safety;
  s.marking = marking;
  return s;
}

// The same team under another name, marking with the receiver model.
Style ModelMarking(Style s, std::string name) {
  s.name = std::move(name);
  s.model_marking = true;
  return s;
}

std::vector<Style> MakeStyles() {
  std::vector<Style> styles = {
      // 4-3-3, plays the ball forward to the most advanced free man.
      MakeStyle("helios2017",
                {{-35, -18},
                 {-37, -6},
                 {-37, 6},
                 {-35, 18},
                 {-20, -12},
                 {-22, 0},
                 {-20, 12},
                 {-5, -18},
                 {-3, 0},
                 {-5, 18}},
                PassRule::kMostAdvanced, 0.08, 100, 2.5, 27, 0.4, false),
      // Compact 4-4-2, short passes to the nearest free man.
      MakeStyle("gliders2016",
                {{-36, -16},
                 {-38, -5},
                 {-38, 5},
                 {-36, 16},
                 {-22, -18},
                 {-24, -6},
                 {-24, 6},
                 {-22, 18},
                 {-8, -5},
                 {-6, 5}},
                PassRule::kNearest, 0.12, 96, 3.5, 25, 0.5, false),
      // 3-5-2 wide, looks for the wings.
      MakeStyle("oxsy2017",
                {{-38, -12},
                 {-40, 0},
                 {-38, 12},
                 {-24, -26},
                 {-26, -9},
                 {-28, 0},
                 {-26, 9},
                 {-24, 26},
                 {-8, -8},
                 {-8, 8}},
                PassRule::kWidest, 0.15, 90, 5.0, 24, 0.4, false),
      // 4-2-3-1, the safest pass with a forward bias; defenders mark.
      MakeStyle("cyrus2017",
                {{-36, -18},
                 {-38, -6},
                 {-38, 6},
                 {-36, 18},
                 {-26, -6},
                 {-26, 6},
                 {-14, -18},
                 {-12, 0},
                 {-14, 18},
                 {-4, 0}},
                PassRule::kSafestForward, 0.12, 94, 4.0, 25, 0.8, true),
  };
  // Cyrus2018: Cyrus2017 whose marking weighs each threat by the opponent's
  // predicted chance of receiving the next pass (with --model).
  styles.push_back(ModelMarking(styles.back(), "cyrus2018"));
  return styles;
}

const std::vector<Style>& Styles() {
  static const std::vector<Style> styles = MakeStyles();
  return styles;
}

}  // namespace

std::optional<Style> FindStyle(const std::string& name) {
  for (const Style& s : Styles()) {
    if (s.name == name) {
      return s;
    }
  }
  return std::nullopt;
}

std::vector<std::string> StyleNames() {
  std::vector<std::string> out;
  for (const Style& s : Styles()) {
    out.push_back(s.name);
  }
  return out;
}

TeamBrain::TeamBrain(Style style, char side, uint64_t seed)
    : style_(std::move(style)), side_(side), rng_(seed * 2654435761ULL + (side == 'l' ? 1 : 2)) {}

double TeamBrain::Uniform() {
  return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);
}

std::array<std::string, kTeamSize> TeamBrain::Decide(const WorldView& global) {
  v_ = global.InTeamFrame(side_);
  mine_ = &v_.players[side_ == 'l' ? 0 : 1];
  theirs_ = &v_.players[side_ == 'l' ? 1 : 0];
  ComputeIntercepts();
  AssignMarks();
  std::array<std::string, kTeamSize> out;
  for (int u = 1; u <= kTeamSize; ++u) {
    out[static_cast<size_t>(u - 1)] = PlayerCommand(u);
  }
  return out;
}

void TeamBrain::ComputeIntercepts() {
  // Ball positions over the next cycles, without noise.
  std::array<Vec2, 41> ball{};
  Vec2 b = v_.ball;
  Vec2 vel = v_.ball_vel;
  for (Vec2& p : ball) {
    p = b;
    b += vel;
    vel *= kBallDecay;
  }
  auto reach = [&](const SeenPlayer& p) {
    if (!p.present) {
      return kNoReach;
    }
    for (size_t n = 0; n < ball.size(); ++n) {
      double d = std::max(0.0, p.pos.Dist(ball[n]) - kKickableArea + 0.2);
      if (d <= static_cast<double>(n) * 0.95 - 1.0 || d == 0.0) {
        return static_cast<int>(n);
      }
    }
    return kNoReach;
  };
  chaser_ = 0;
  int best = kNoReach + 1;
  for (int u = 1; u <= kTeamSize; ++u) {
    const SeenPlayer& p = (*mine_)[static_cast<size_t>(u - 1)];
    my_reach_[static_cast<size_t>(u - 1)] = reach(p);
    their_reach_[static_cast<size_t>(u - 1)] = reach((*theirs_)[static_cast<size_t>(u - 1)]);
    if (p.goalie && !InOwnPenaltyArea(v_.ball)) {
      continue;
    }
    if (p.present && my_reach_[static_cast<size_t>(u - 1)] < best) {
      best = my_reach_[static_cast<size_t>(u - 1)];
      chaser_ = u;
    }
  }
}

void TeamBrain::AssignMarks() {
  marks_.clear();
  if (!style_.marking) {
    return;
  }
  int ours = *std::min_element(my_reach_.begin(), my_reach_.end());
  int theirs = *std::min_element(their_reach_.begin(), their_reach_.end());
  bool defending = v_.mode == PlayMode::kPlayOn && theirs < ours && v_.ball.x < 15;
  if (!defending) {
    return;
  }
  // Opponents by threat: how far they have come and how close to our goal
  // they are; each gets the nearest free defender, the worst threat first.
  std::vector<std::pair<double, int>> threats;
  const std::array<double, kTeamSize> p =
      uses_model() ? PassProbabilities() : std::array<double, kTeamSize>{};
  for (int u = 1; u <= kTeamSize; ++u) {
    const SeenPlayer& o = (*theirs_)[static_cast<size_t>(u - 1)];
    if (!o.present || o.goalie) {
      continue;
    }
    // x as the opponent attacks (towards our goal), plus nearness to our goal.
    double score = -o.pos.x + std::max(0.0, 40.0 - o.pos.Dist(kOurGoal));
    if (uses_model()) {
      score *= 1.0 + p[static_cast<size_t>(u - 1)];
    }
    threats.emplace_back(score, u);
  }
  std::sort(threats.begin(), threats.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<int> defenders;
  for (int u = 2; u <= kTeamSize; ++u) {
    const SeenPlayer& d = (*mine_)[static_cast<size_t>(u - 1)];
    if (d.present && u != chaser_ && style_.formation[static_cast<size_t>(u - 1)].x < -20) {
      defenders.push_back(u);
    }
  }
  for (const auto& [score, opp] : threats) {
    if (defenders.empty()) {
      break;
    }
    const Vec2 op = (*theirs_)[static_cast<size_t>(opp - 1)].pos;
    auto best = std::min_element(defenders.begin(), defenders.end(), [&](int a, int b) {
      return (*mine_)[static_cast<size_t>(a - 1)].pos.Dist(op) <
             (*mine_)[static_cast<size_t>(b - 1)].pos.Dist(op);
    });
    marks_.push_back({*best, opp});
    defenders.erase(best);
  }
}

std::array<double, kTeamSize> TeamBrain::PassProbabilities() const {
  std::array<double, kTeamSize> p{};
  if (model_ == nullptr || mine_ == nullptr) {
    return p;
  }
  // The opponents' frame: ours turned by 180°, their players in slots 1-11.
  kickoff::analysis::TeamFrame f;
  f.ball_x = -v_.ball.x;
  f.ball_y = -v_.ball.y;
  f.ball_vx = -v_.ball_vel.x;
  f.ball_vy = -v_.ball_vel.y;
  for (size_t i = 0; i < static_cast<size_t>(kTeamSize); ++i) {
    for (auto [who, slot] : {std::pair{theirs_, i}, std::pair{mine_, i + 11}}) {
      const SeenPlayer& pl = (*who)[i];
      f.slots[slot] = {pl.present, -pl.pos.x, -pl.pos.y, -pl.vel.x, -pl.vel.y};
    }
  }
  kickoff::analysis::FeatureVector all;
  kickoff::analysis::ComputePassFeatures(f, &all);
  std::vector<float> x(all.begin(), all.begin() + model_->inputs());
  const auto probs = model_->Predict(x);
  for (size_t k = 0; k < p.size(); ++k) {
    p[k] = probs[k];
  }
  return p;
}

Vec2 TeamBrain::Position(int unum) const {
  const Vec2 base = style_.formation[static_cast<size_t>(unum - 1)];
  if (unum == 1) {
    double reach = v_.ball.x < -36 ? 0.3 : 0.15;
    return {-50.5, std::clamp(v_.ball.y * reach, -5.0, 5.0)};
  }
  double x = base.x + 0.75 * v_.ball.x + 14.0;
  double lo = base.x < -30 ? -48.0 : -45.0;
  double hi = base.x < -30 ? 10.0 : 45.0;
  x = std::clamp(x, lo, std::min(hi, v_.ball.x + 25.0));
  double y = std::clamp(base.y * 0.85 + v_.ball.y * 0.2, -32.0, 32.0);
  return {x, y};
}

Vec2 TeamBrain::KickOffPosition(int unum, bool we_kick) const {
  if (unum == kTeamSize) {
    return we_kick ? Vec2{-0.3, 0} : Vec2{-10.5, 0};
  }
  const Vec2 base = style_.formation[static_cast<size_t>(unum - 1)];
  return {std::min(-1.0, base.x * 0.8), base.y};
}

std::string TeamBrain::GoTo(const SeenPlayer& me, Vec2 target, double power, double tolerance) {
  Vec2 rel = target - me.pos;
  double d = rel.Length();
  if (d < tolerance) {
    // In place: face the ball.
    double diff = NormalizeAngle((v_.ball - me.pos).Dir() - me.body);
    if (std::abs(diff) > 30) {
      return Fmt("(turn %.2f)",
                 std::clamp(diff * (1 + kInertiaMoment * me.vel.Length()), -180.0, 180.0));
    }
    return "";
  }
  double diff = NormalizeAngle(rel.Dir() - me.body);
  double threshold = d < 2 ? 60 : (d < 8 ? 25 : 12);
  if (std::abs(diff) > threshold) {
    return Fmt("(turn %.2f)",
               std::clamp(diff * (1 + kInertiaMoment * me.vel.Length()), -180.0, 180.0));
  }
  if (me.stamina < 2500) {
    power *= 0.5;
  }
  if (d < 1.5) {
    power *= std::max(0.3, d / 1.5);
  }
  return Fmt("(dash %.2f)", power);
}

std::string TeamBrain::KickTo(const SeenPlayer& me, Vec2 target, double end_speed,
                              double max_power) {
  Vec2 rel = target - v_.ball;
  double d = rel.Length();
  double v0 = std::min(kBallSpeedMax, end_speed + d * (1.0 - kBallDecay));
  double aim = rel.Dir() + (2.0 * Uniform() - 1.0) * style_.kick_noise;
  Vec2 accel = Vec2::Polar(v0, aim) - v_.ball_vel;
  Vec2 to_ball = v_.ball - me.pos;
  double dir_diff = std::abs(NormalizeAngle(to_ball.Dir() - me.body));
  double dist_ball = std::max(0.0, to_ball.Length() - kPlayerSize - kBallSize);
  double rate =
      kKickPowerRate * (1.0 - 0.25 * dir_diff / 180.0 - 0.25 * dist_ball / kKickableMargin);
  double power = std::min(max_power, accel.Length() / std::max(rate, 1e-3));
  double dir = NormalizeAngle(accel.Dir() - me.body);
  return Fmt("(kick %.2f %.2f)", power, dir);
}

// Long on purpose (about 100 lines): the ball holder's whole decision, one
// rule after the other in the order they are tried (pass, dribble, clear),
// reads best in one piece; each rule is a few lines.
std::string TeamBrain::WithBall(int unum, bool set_play) {
  const SeenPlayer& me = (*mine_)[static_cast<size_t>(unum - 1)];
  const bool kick_off = v_.mode == PlayMode::kKickOffL || v_.mode == PlayMode::kKickOffR;
  if (!kick_off && v_.ball.Dist(kTheirGoal) < style_.shoot_distance) {
    const SeenPlayer& keeper = (*theirs_)[0];
    double y = keeper.present && keeper.pos.y > 0 ? -5.5 : 5.5;
    return KickTo(me, {kPitchHalfLength + 3, y}, 2.5);
  }
  struct Option {
    int unum;
    Vec2 target;
    double length;
    double margin;
  };
  std::vector<Option> safe;
  auto consider = [&](int u, Vec2 target) {
    Vec2 rel = target - v_.ball;
    double length = rel.Length();
    if (length < 4 || length > 38 || target.x < v_.ball.x - 15 || std::abs(target.y) > 33 ||
        target.x > 50) {
      return;
    }
    Vec2 dir = rel / length;
    double margin = std::numeric_limits<double>::infinity();
    for (const SeenPlayer& o : *theirs_) {
      if (!o.present) {
        continue;
      }
      Vec2 ob = o.pos - v_.ball;
      double along = std::clamp(ob.x * dir.x + ob.y * dir.y, 0.0, length);
      double perp = o.pos.Dist(v_.ball + dir * along);
      double ball_time = along / 2.0;
      double opp_time = std::max(0.0, perp - 1.0) / 0.9;
      margin = std::min(margin, opp_time - ball_time);
    }
    if (margin > style_.safety) {
      safe.push_back({u, target, length, margin});
    }
  };
  for (int u = 2; u <= kTeamSize; ++u) {
    const SeenPlayer& r = (*mine_)[static_cast<size_t>(u - 1)];
    if (u == unum || !r.present) {
      continue;
    }
    consider(u, r.pos + r.vel * 3.0);
    if (r.pos.x > v_.ball.x + 3) {
      consider(u, r.pos + Vec2{5.0, 0.0});  // into the space in front of him
    }
  }
  double nearest = std::numeric_limits<double>::infinity();
  Vec2 nearest_pos;
  for (const SeenPlayer& o : *theirs_) {
    if (o.present && o.pos.Dist(v_.ball) < nearest) {
      nearest = o.pos.Dist(v_.ball);
      nearest_pos = o.pos;
    }
  }
  const bool pressed = nearest < 4.0;
  if (!safe.empty()) {
    const Option* pick = &safe[0];
    if (Uniform() < style_.pass_noise) {
      pick = &safe[static_cast<size_t>(Uniform() * static_cast<double>(safe.size())) % safe.size()];
    } else {
      auto value = [&](const Option& o) {
        switch (style_.rule) {
          case PassRule::kMostAdvanced:
            return o.target.x;
          case PassRule::kNearest:
            return -o.length;
          case PassRule::kWidest:
            return std::abs(o.target.y) + 0.2 * (o.target.x - v_.ball.x);
          case PassRule::kSafestForward:
            return std::min(o.margin, 6.0) + 0.15 * (o.target.x - v_.ball.x);
        }
        return 0.0;
      };
      for (const Option& o : safe) {
        if (value(o) > value(*pick)) {
          pick = &o;
        }
      }
    }
    // Unpressed, a player keeps the ball going forward when the pass would
    // not gain ground; otherwise the ball moves on.
    if (set_play || pressed || pick->target.x > v_.ball.x - 3.0 || Uniform() < 0.5) {
      return KickTo(me, pick->target, 0.9);
    }
  }
  // No pass: clear from the back or from a set play, else dribble.
  if (set_play || (pressed && v_.ball.x < -15)) {
    return KickTo(me, {std::min(v_.ball.x + 40, 45.0), v_.ball.y > 0 ? 25.0 : -25.0}, 1.0);
  }
  double angle = NormalizeAngle((kTheirGoal - v_.ball).Dir()) * 0.5;
  if (nearest < 7.0) {
    double to_opp = NormalizeAngle((nearest_pos - v_.ball).Dir() - angle);
    if (std::abs(to_opp) < 60) {
      angle += to_opp > 0 ? -50.0 : 50.0;
    }
  }
  if (std::abs(v_.ball.y) > 28) {
    angle = v_.ball.y > 0 ? -30.0 : 30.0;
  }
  return KickTo(me, v_.ball + Vec2::Polar(5.0, angle), 0.9);
}

std::string TeamBrain::Penalty(int unum) {
  const SeenPlayer& me = (*mine_)[static_cast<size_t>(unum - 1)];
  const char taker = PlayModeSide(v_.mode);
  const bool ready = v_.mode == PlayMode::kPenaltyReadyL || v_.mode == PlayMode::kPenaltyReadyR;
  const bool taken = v_.mode == PlayMode::kPenaltyTakenL || v_.mode == PlayMode::kPenaltyTakenR;
  if (taker == side_) {
    // Our kick: the player the referee put at the spot shoots.
    if (!ready || me.goalie || unum != chaser_) {
      return "";
    }
    if (me.pos.Dist(v_.ball) <= kKickableArea - 0.05) {
      double y = Uniform() < 0.5 ? -5.5 : 5.5;
      return KickTo(me, {kPitchHalfLength + 3, y}, 2.5);
    }
    return GoTo(me, v_.ball, 60, 0.5);
  }
  if (!me.goalie || !(ready || taken)) {
    return "";
  }
  // Their kick at our goal: stay on the line, catch what comes.
  if (me.pos.Dist(v_.ball) < kCatchableAreaLength) {
    return Fmt("(catch %.2f)", NormalizeAngle((v_.ball - me.pos).Dir() - me.body));
  }
  double y = std::clamp(v_.ball.y + v_.ball_vel.y * 4.0, -6.0, 6.0);
  return GoTo(me, {-51.5, y}, 100, 0.3);
}

std::string TeamBrain::PlayerCommand(int unum) {
  const SeenPlayer& me = (*mine_)[static_cast<size_t>(unum - 1)];
  if (!me.present) {
    return "";
  }
  const PlayMode mode = v_.mode;
  const char mode_side = PlayModeSide(mode);
  switch (mode) {
    case PlayMode::kTimeOver:
      return "";
    case PlayMode::kBeforeKickOff:
    case PlayMode::kGoalL:
    case PlayMode::kGoalR: {
      bool we_kick;
      if (mode == PlayMode::kBeforeKickOff) {
        bool left_kicks = (v_.time / 3000) % 2 == 0;  // kick_off_l in even halves
        we_kick = left_kicks == (side_ == 'l');
      } else {
        we_kick = mode_side != side_;  // the side that conceded kicks off
      }
      Vec2 target = KickOffPosition(unum, we_kick);
      if (me.pos.Dist(target) > 0.5) {
        return Fmt("(move %.2f %.2f)", target.x, target.y);
      }
      return "";
    }
    default:
      break;
  }
  if (mode_side != 0 && !IsSetPlay(mode) && mode != PlayMode::kPlayOn) {
    return Penalty(unum);
  }

  const bool ours = IsSetPlay(mode) && mode_side == side_;
  const bool theirs = IsSetPlay(mode) && mode_side != side_;
  const double ball_dist = me.pos.Dist(v_.ball);
  if (me.goalie && mode == PlayMode::kPlayOn && InOwnPenaltyArea(v_.ball) &&
      ball_dist < kCatchableAreaLength && v_.ball_vel.Length() > 0.2) {
    return Fmt("(catch %.2f)", NormalizeAngle((v_.ball - me.pos).Dir() - me.body));
  }
  if (ball_dist <= kKickableArea - 0.05 && (mode == PlayMode::kPlayOn || ours)) {
    return WithBall(unum, ours);
  }
  if (theirs) {
    return GoTo(me, Position(unum), style_.dash_power * 0.8, 1.5);
  }
  if (unum == chaser_) {
    int n = std::min(my_reach_[static_cast<size_t>(unum - 1)], 40);
    Vec2 b = v_.ball;
    Vec2 vel = v_.ball_vel;
    for (int i = 0; i < n && !ours; ++i) {
      b += vel;
      vel *= kBallDecay;
    }
    return GoTo(me, b, style_.dash_power, 0.4);
  }
  for (const MarkAssignment& m : marks_) {
    if (m.defender == unum) {
      const Vec2 op = (*theirs_)[static_cast<size_t>(m.opponent - 1)].pos;
      return GoTo(me, op + (kOurGoal - op).Normalized() * 1.5, style_.dash_power, 0.8);
    }
  }
  return GoTo(me, Position(unum), style_.dash_power * 0.7, 1.5);
}

}  // namespace kickoff::sim
