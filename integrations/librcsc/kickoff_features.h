// kickoff_features.h: the receiver model's inputs (dataset-spec.md §3-5: 92,
// 352 or 385 values, in a shard's column order, normalised as the shards
// are) from a plain snapshot of the world as one agent sees it. Part of the
// librcsc kit (integrations/librcsc/README.md); this header needs the C++17
// standard library only, so it is tested against kickoff's extractor without
// librcsc. kickoff_librcsc.h fills a WorldSnapshot from an rcsc::WorldModel.
//
// The snapshot is in the agent's frame, librcsc's: the agent's own team
// ("ours") attacks +x whichever side it plays on. The features of a holder
// are in its team's frame (spec §1.3): for a holder of ours the snapshot is
// taken as it is, ours in slots 1-11; for a holder of theirs every position
// and velocity is turned by 180° and theirs fill slots 1-11. This is what
// the extractor does for a right-side passer, so the values equal the log's
// whichever side the agent and the holder play on. The features depend on
// the holder's team only, never on its uniform number (the holder stays in
// its own slot).
//
// A player the agent does not know (PlayerState::known false) is "missing":
// the sentinel -2 in every entry that depends on it, as in the shards.
//
// Pure functions on values; no state, no I/O; safe from any thread.
#ifndef KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_FEATURES_H_
#define KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_FEATURES_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace kickoff_librcsc {

inline constexpr int kLowFeatureCount = 92;
inline constexpr int kMidFeatureCount = 352;
inline constexpr int kHighFeatureCount = 385;
inline constexpr double kMissingValue = -2.0;
inline constexpr int kTeamSize = 11;
// player_size + kickable_margin + ball_size of the default player type
// (0.3 + 0.7 + 0.085), for a player whose type is not known.
inline constexpr double kDefaultKickableArea = 1.085;

enum class Level { kLow, kMid, kHigh };

// 92, 352 or 385.
inline int FeatureCount(Level level) {
  return level == Level::kLow   ? kLowFeatureCount
         : level == Level::kMid ? kMidFeatureCount
                                : kHighFeatureCount;
}

// "low", "mid", "high" (the names in a model file's `level` line).
inline const char* LevelName(Level level) {
  return level == Level::kLow ? "low" : level == Level::kMid ? "mid" : "high";
}

inline std::optional<Level> ParseLevel(const std::string& name) {
  for (Level l : {Level::kLow, Level::kMid, Level::kHigh}) {
    if (name == LevelName(l)) {
      return l;
    }
  }
  return std::nullopt;
}

enum class Team { kOurs, kTheirs };

struct PlayerState {
  bool known = false;  // false: missing (-2 in its features)
  double x = 0, y = 0, vx = 0, vy = 0;
  double kickable_area = kDefaultKickableArea;  // only FindHolder reads it
};

struct BallState {
  double x = 0, y = 0, vx = 0, vy = 0;
};

// The world in the agent's frame (ours attack +x); index u - 1 is uniform
// number u.
struct WorldSnapshot {
  BallState ball;
  std::array<PlayerState, kTeamSize> ours{}, theirs{};
};

struct Holder {
  Team team = Team::kOurs;
  int unum = 0;  // 1-11
};

using Features = std::array<double, kHighFeatureCount>;
// A receiver model's answer: [u - 1] is the probability that the holder's
// teammate u receives.
using Probabilities = std::array<double, kTeamSize>;

namespace detail {

inline constexpr double kHalfLength = 52.5;
inline constexpr double kHalfWidth = 34.0;
inline constexpr double kDistanceScale = 123.0;
inline constexpr double kBallSpeedScale = 3.0;
inline constexpr double kPlayerSpeedScale = 1.5;
inline constexpr double kPi = 3.141592653589793;

inline double Nx(double x) { return (x + kHalfLength) / (2 * kHalfLength); }
inline double Ny(double y) { return (y + kHalfWidth) / (2 * kHalfWidth); }
inline double Nbv(double v) { return (v + kBallSpeedScale) / (2 * kBallSpeedScale); }
inline double Npv(double v) { return (v + kPlayerSpeedScale) / (2 * kPlayerSpeedScale); }
inline double Nd(double d) { return d / kDistanceScale; }
inline double Na(double deg) { return (deg + 180.0) / 360.0; }
inline double Nf(double deg) { return deg / 180.0; }

inline double Dist(double ax, double ay, double bx, double by) {
  return std::hypot(bx - ax, by - ay);
}

// ang(a -> b) in degrees, (-180, 180], 0 when a == b (spec §1.5).
inline double AngleDeg(double ax, double ay, double bx, double by) {
  const double dx = bx - ax;
  const double dy = by - ay;
  if (dx == 0 && dy == 0) {
    return 0;
  }
  const double deg = std::atan2(dy, dx) * (180.0 / kPi);
  return deg <= -180.0 ? deg + 360.0 : deg;
}

// An angle difference wrapped into (-180, 180].
inline double WrapDeg(double delta) {
  double d = std::fmod(delta + 180.0, 360.0);
  if (d < 0) {
    d += 360.0;
  }
  d -= 180.0;
  return d <= -180.0 ? d + 360.0 : d;
}

struct Point {
  double x, y;
};

// The nine reference points of spec §4.1, in the passing team's frame.
inline const std::array<Point, 9>& ReferencePoints() {
  static const std::array<Point, 9> points = {{{0, 0},
                                               {kHalfLength, 0},
                                               {-kHalfLength, 0},
                                               {41.5, 0},
                                               {-41.5, 0},
                                               {kHalfLength, -kHalfWidth},
                                               {kHalfLength, kHalfWidth},
                                               {-kHalfLength, -kHalfWidth},
                                               {-kHalfLength, kHalfWidth}}};
  return points;
}

// The 22 slots and the ball in the passing team's frame.
struct Frame {
  BallState ball;
  std::array<PlayerState, 2 * kTeamSize> slots{};
};

inline Frame FrameOf(const WorldSnapshot& w, Team passing) {
  const double s = passing == Team::kOurs ? 1.0 : -1.0;
  Frame f;
  f.ball = {s * w.ball.x, s * w.ball.y, s * w.ball.vx, s * w.ball.vy};
  const auto& first = passing == Team::kOurs ? w.ours : w.theirs;
  const auto& second = passing == Team::kOurs ? w.theirs : w.ours;
  for (size_t i = 0; i < static_cast<size_t>(kTeamSize); ++i) {
    for (auto [from, to] : {std::make_pair(&first[i], i), std::make_pair(&second[i], i + 11)}) {
      PlayerState& p = f.slots[to];
      p.known = from->known;
      if (p.known) {
        p.x = s * from->x;
        p.y = s * from->y;
        p.vx = s * from->vx;
        p.vy = s * from->vy;
      }
    }
  }
  return f;
}

inline void LowFeatures(const Frame& f, Features& v) {
  v[0] = Nx(f.ball.x);
  v[1] = Ny(f.ball.y);
  v[2] = Nbv(f.ball.vx);
  v[3] = Nbv(f.ball.vy);
  for (size_t j = 0; j < 22; ++j) {
    const PlayerState& p = f.slots[j];
    v[4 + 2 * j] = p.known ? Nx(p.x) : kMissingValue;
    v[5 + 2 * j] = p.known ? Ny(p.y) : kMissingValue;
    v[48 + 2 * j] = p.known ? Npv(p.vx) : kMissingValue;
    v[49 + 2 * j] = p.known ? Npv(p.vy) : kMissingValue;
  }
}

// Level M's 260 values; ball_dist / ball_ang of each slot into the arrays.
inline void MidFeatures(const Frame& f, Features& v, std::array<double, 22>& ball_dist,
                        std::array<double, 22>& ball_ang) {
  const auto& pts = ReferencePoints();
  for (size_t k = 0; k < 9; ++k) {
    v[92 + k] = Nd(Dist(f.ball.x, f.ball.y, pts[k].x, pts[k].y));
    v[101 + k] = Na(AngleDeg(f.ball.x, f.ball.y, pts[k].x, pts[k].y));
  }
  for (size_t j = 0; j < 22; ++j) {
    const PlayerState& p = f.slots[j];
    if (p.known) {
      ball_dist[j] = Dist(f.ball.x, f.ball.y, p.x, p.y);
      ball_ang[j] = AngleDeg(f.ball.x, f.ball.y, p.x, p.y);
    }
    v[110 + j] = p.known ? Nd(ball_dist[j]) : kMissingValue;
    v[132 + j] = p.known ? Na(ball_ang[j]) : kMissingValue;
    for (size_t k = 0; k < 9; ++k) {
      v[154 + 9 * j + k] = p.known ? Nd(Dist(p.x, p.y, pts[k].x, pts[k].y)) : kMissingValue;
    }
  }
}

// Level H's 33 values (teammates only): free angle, nearest teammate,
// nearest opponent.
inline void HighFeatures(const Frame& f, Features& v, const std::array<double, 22>& ball_dist,
                         const std::array<double, 22>& ball_ang) {
  const auto& sl = f.slots;
  for (size_t i = 0; i < 11; ++i) {
    const PlayerState& p = sl[i];
    if (!p.known) {
      v[352 + i] = v[363 + i] = v[374 + i] = kMissingValue;
      continue;
    }
    double alpha = 180.0;
    double min_tm = std::numeric_limits<double>::infinity();
    double min_op = std::numeric_limits<double>::infinity();
    for (size_t o = 11; o < 22; ++o) {
      if (!sl[o].known) {
        continue;
      }
      if (ball_dist[o] <= ball_dist[i]) {
        alpha = std::min(alpha, std::fabs(WrapDeg(ball_ang[i] - ball_ang[o])));
      }
      min_op = std::min(min_op, Dist(p.x, p.y, sl[o].x, sl[o].y));
    }
    for (size_t j = 0; j < 11; ++j) {
      if (j != i && sl[j].known) {
        min_tm = std::min(min_tm, Dist(p.x, p.y, sl[j].x, sl[j].y));
      }
    }
    v[352 + i] = Nf(alpha);
    v[363 + i] = std::isinf(min_tm) ? kMissingValue : Nd(min_tm);
    v[374 + i] = std::isinf(min_op) ? kMissingValue : Nd(min_op);
  }
}

inline std::string SlotName(size_t slot) {  // 0-based
  char buf[8];
  std::snprintf(buf, sizeof buf, "%s%02d", slot < 11 ? "tm" : "op",
                static_cast<int>(slot % 11 + 1));
  return buf;
}

inline std::vector<std::string> MakeNames() {
  std::vector<std::string> n;
  n.reserve(kHighFeatureCount);
  for (const char* b : {"ball_x", "ball_y", "ball_vx", "ball_vy"}) {
    n.emplace_back(b);
  }
  for (const char* prefix : {"_", "_v"}) {  // positions, then velocities
    for (size_t j = 0; j < 22; ++j) {
      n.push_back(SlotName(j) + prefix + "x");
      n.push_back(SlotName(j) + prefix + "y");
    }
  }
  for (const char* what : {"_dist", "_ang"}) {
    for (int k = 1; k <= 9; ++k) {
      n.push_back("ball_pt" + std::to_string(k) + what);
    }
  }
  for (const char* what : {"_dist", "_ang"}) {
    for (size_t j = 0; j < 22; ++j) {
      n.push_back("ball_" + SlotName(j) + what);
    }
  }
  for (size_t j = 0; j < 22; ++j) {
    for (int k = 1; k <= 9; ++k) {
      n.push_back(SlotName(j) + "_pt" + std::to_string(k) + "_dist");
    }
  }
  for (const char* what : {"_free_angle", "_min_tm_dist", "_min_op_dist"}) {
    for (size_t i = 0; i < 11; ++i) {
      n.push_back(SlotName(i) + what);
    }
  }
  return n;
}

}  // namespace detail

// The 385 column names in a shard's order (`ball_x` ... `tm11_min_op_dist`);
// a level's columns are the first FeatureCount(level).
inline const std::vector<std::string>& FeatureNames() {
  static const std::vector<std::string> names = detail::MakeNames();
  return names;
}

// All 385 features of the world w for a ball holder of team `passing` into
// *out (a level's values are its first FeatureCount(level)).
inline void ComputeFeatures(const WorldSnapshot& w, Team passing, Features* out) {
  const detail::Frame f = detail::FrameOf(w, passing);
  std::array<double, 22> ball_dist{};
  std::array<double, 22> ball_ang{};
  detail::LowFeatures(f, *out);
  detail::MidFeatures(f, *out, ball_dist, ball_ang);
  detail::HighFeatures(f, *out, ball_dist, ball_ang);
}

// The holder of the ball by the extractor's possession rule
// (analysis/possession_detector.cc, HolderOf): the first known player,
// left team's 1..11 then right team's 1..11, within its kickable area of the
// ball (distance alone, no slack). our_side_left says which team is the
// log's left one. nullopt when nobody is that close.
inline std::optional<Holder> FindHolder(const WorldSnapshot& w, bool our_side_left) {
  for (Team t :
       {our_side_left ? Team::kOurs : Team::kTheirs, our_side_left ? Team::kTheirs : Team::kOurs}) {
    const auto& team = t == Team::kOurs ? w.ours : w.theirs;
    for (size_t i = 0; i < team.size(); ++i) {
      const PlayerState& p = team[i];
      if (p.known && std::hypot(p.x - w.ball.x, p.y - w.ball.y) <= p.kickable_area) {
        return Holder{t, static_cast<int>(i) + 1};
      }
    }
  }
  return std::nullopt;
}

}  // namespace kickoff_librcsc

#endif  // KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_FEATURES_H_
