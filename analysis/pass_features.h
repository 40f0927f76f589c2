// Pass features: the 92 / 352 / 385 values of one pass sample, exactly as
// dataset-spec.md §3-5, from the state in which the passer kicks.
//
// ComputePassFeatures() fills all 385 values; level L is the first 92, level
// M the first 352 (each level is a prefix of the next). The state comes in
// the passing team's frame (TeamFrame: the passing team attacks +x; for a
// right-side pass every position and velocity is turned by 180°). A missing
// player gives the sentinel -2 in every entry that depends on it.
//
// Standalone: this header uses the C++ standard library only, so that a team
// program can compute the features its model was trained on (minisim-team
// does, with trainer/predict.h). The extractor builds TeamFrames from game
// logs (analysis/pass_detector.h).
#ifndef KICKOFF_ANALYSIS_PASS_FEATURES_H_
#define KICKOFF_ANALYSIS_PASS_FEATURES_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

namespace kickoff::analysis {

inline constexpr int kLowFeatureCount = 92;
inline constexpr int kMidFeatureCount = 352;
inline constexpr int kHighFeatureCount = 385;
inline constexpr double kMissingValue = -2.0;

using FeatureVector = std::array<double, kHighFeatureCount>;

// The nine reference points of §4.1 in the team frame.
struct Point {
  double x = 0, y = 0;
};

// One player slot after the frame transform (§1.4): slots 0-10 the passing
// team's unums 1-11, slots 11-21 the other team's.
struct Slot {
  bool present = false;
  double x = 0, y = 0, vx = 0, vy = 0;
};

struct TeamFrame {
  double ball_x = 0, ball_y = 0, ball_vx = 0, ball_vy = 0;
  std::array<Slot, 22> slots{};
};

namespace detail {

constexpr double kHalfLength = 52.5;
constexpr double kHalfWidth = 34.0;
constexpr double kDistanceScale = 123.0;
constexpr double kBallSpeedScale = 3.0;
constexpr double kPlayerSpeedScale = 1.5;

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

inline std::string SlotName(int slot) {  // 0-based slot
  char buf[8];
  std::snprintf(buf, sizeof buf, "%s%02d", slot < 11 ? "tm" : "op", slot % 11 + 1);
  return buf;
}

inline std::vector<std::string> MakeNames() {
  std::vector<std::string> n;
  n.reserve(kHighFeatureCount);
  for (const char* b : {"ball_x", "ball_y", "ball_vx", "ball_vy"}) {
    n.emplace_back(b);
  }
  for (int j = 0; j < 22; ++j) {
    n.push_back(SlotName(j) + "_x");
    n.push_back(SlotName(j) + "_y");
  }
  for (int j = 0; j < 22; ++j) {
    n.push_back(SlotName(j) + "_vx");
    n.push_back(SlotName(j) + "_vy");
  }
  for (int k = 1; k <= 9; ++k) {
    n.push_back("ball_pt" + std::to_string(k) + "_dist");
  }
  for (int k = 1; k <= 9; ++k) {
    n.push_back("ball_pt" + std::to_string(k) + "_ang");
  }
  for (int j = 0; j < 22; ++j) {
    n.push_back("ball_" + SlotName(j) + "_dist");
  }
  for (int j = 0; j < 22; ++j) {
    n.push_back("ball_" + SlotName(j) + "_ang");
  }
  for (int j = 0; j < 22; ++j) {
    for (int k = 1; k <= 9; ++k) {
      n.push_back(SlotName(j) + "_pt" + std::to_string(k) + "_dist");
    }
  }
  for (const char* suffix : {"_free_angle", "_min_tm_dist", "_min_op_dist"}) {
    for (int i = 0; i < 11; ++i) {
      n.push_back(SlotName(i) + suffix);
    }
  }
  return n;
}

}  // namespace detail

// The column names of all 385 features in order (`ball_x`, ..., `tm11_min_op_dist`);
// a level's columns are the first 92, 352 or 385.
inline const std::vector<std::string>& FeatureNames() {
  static const std::vector<std::string> names = detail::MakeNames();
  return names;
}

// The nine reference points of §4.1.
inline const std::array<Point, 9>& ReferencePoints() {
  static const std::array<Point, 9> points = {{{0, 0},
                                               {detail::kHalfLength, 0},
                                               {-detail::kHalfLength, 0},
                                               {41.5, 0},
                                               {-41.5, 0},
                                               {detail::kHalfLength, -detail::kHalfWidth},
                                               {detail::kHalfLength, detail::kHalfWidth},
                                               {-detail::kHalfLength, -detail::kHalfWidth},
                                               {-detail::kHalfLength, detail::kHalfWidth}}};
  return points;
}

// Geometry helpers of §1.5, in degrees: the direction from a to b in
// (-180, 180] (0 when a == b), and an angle difference wrapped into (-180, 180].
inline double AngleDeg(double ax, double ay, double bx, double by) {
  const double dx = bx - ax;
  const double dy = by - ay;
  if (dx == 0 && dy == 0) {
    return 0;
  }
  double deg = std::atan2(dy, dx) * (180.0 / std::numbers::pi);
  return deg <= -180.0 ? deg + 360.0 : deg;
}

inline double WrapDeg(double delta) {
  double d = std::fmod(delta + 180.0, 360.0);
  if (d < 0) {
    d += 360.0;
  }
  d -= 180.0;  // [-180, 180)
  return d <= -180.0 ? d + 360.0 : d;
}

// All 385 features of the state f into *out.
inline void ComputePassFeatures(const TeamFrame& f, FeatureVector* out) {
  using namespace detail;
  FeatureVector& v = *out;
  const auto& pts = ReferencePoints();
  const auto& sl = f.slots;
  // Level L.
  v[0] = Nx(f.ball_x);
  v[1] = Ny(f.ball_y);
  v[2] = Nbv(f.ball_vx);
  v[3] = Nbv(f.ball_vy);
  for (size_t j = 0; j < 22; ++j) {
    const Slot& p = sl[j];
    v[4 + 2 * j] = p.present ? Nx(p.x) : kMissingValue;
    v[5 + 2 * j] = p.present ? Ny(p.y) : kMissingValue;
    v[48 + 2 * j] = p.present ? Npv(p.vx) : kMissingValue;
    v[49 + 2 * j] = p.present ? Npv(p.vy) : kMissingValue;
  }
  // Level M.
  for (size_t k = 0; k < 9; ++k) {
    v[92 + k] = Nd(Dist(f.ball_x, f.ball_y, pts[k].x, pts[k].y));
    v[101 + k] = Na(AngleDeg(f.ball_x, f.ball_y, pts[k].x, pts[k].y));
  }
  std::array<double, 22> ball_dist{};
  std::array<double, 22> ball_ang{};
  for (size_t j = 0; j < 22; ++j) {
    const Slot& p = sl[j];
    if (p.present) {
      ball_dist[j] = Dist(f.ball_x, f.ball_y, p.x, p.y);
      ball_ang[j] = AngleDeg(f.ball_x, f.ball_y, p.x, p.y);
    }
    v[110 + j] = p.present ? Nd(ball_dist[j]) : kMissingValue;
    v[132 + j] = p.present ? Na(ball_ang[j]) : kMissingValue;
    for (size_t k = 0; k < 9; ++k) {
      v[154 + 9 * j + k] = p.present ? Nd(Dist(p.x, p.y, pts[k].x, pts[k].y)) : kMissingValue;
    }
  }
  // Level H, teammates only.
  for (size_t i = 0; i < 11; ++i) {
    const Slot& p = sl[i];
    if (!p.present) {
      v[352 + i] = v[363 + i] = v[374 + i] = kMissingValue;
      continue;
    }
    double alpha = 180.0;
    double min_tm = std::numeric_limits<double>::infinity();
    double min_op = std::numeric_limits<double>::infinity();
    for (size_t o = 11; o < 22; ++o) {
      if (!sl[o].present) {
        continue;
      }
      if (ball_dist[o] <= ball_dist[i]) {
        alpha = std::min(alpha, std::fabs(WrapDeg(ball_ang[i] - ball_ang[o])));
      }
      min_op = std::min(min_op, Dist(p.x, p.y, sl[o].x, sl[o].y));
    }
    for (size_t j = 0; j < 11; ++j) {
      if (j != i && sl[j].present) {
        min_tm = std::min(min_tm, Dist(p.x, p.y, sl[j].x, sl[j].y));
      }
    }
    v[352 + i] = Nf(alpha);
    v[363 + i] = std::isinf(min_tm) ? kMissingValue : Nd(min_tm);
    v[374 + i] = std::isinf(min_op) ? kMissingValue : Nd(min_op);
  }
}

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_PASS_FEATURES_H_
