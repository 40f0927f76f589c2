// Pass features: the 92 / 352 / 385 values of one pass sample, exactly as
// dataset-spec.md §3-5, computed from the show record in which the passer
// kicks (never a later one).
//
// ComputePassFeatures() fills all 385 values; level L is the first 92, level
// M the first 352 (each level is a prefix of the next). Positions are turned
// into the passing team's frame first (a 180° rotation for a right-side
// pass), so the passing team always attacks +x. A missing player (not listed,
// or state 0) gives the sentinel -2 in every entry that depends on it.
#ifndef KICKOFF_ANALYSIS_PASS_FEATURES_H_
#define KICKOFF_ANALYSIS_PASS_FEATURES_H_

#include <array>
#include <string>
#include <vector>

#include "analysis/rcg_reader.h"
#include "core/enums.h"

namespace kickoff::analysis {

inline constexpr int kLowFeatureCount = 92;
inline constexpr int kMidFeatureCount = 352;
inline constexpr int kHighFeatureCount = 385;
inline constexpr double kMissingValue = -2.0;

using FeatureVector = std::array<double, kHighFeatureCount>;

// The column names of all 385 features in order (`ball_x`, ..., `tm11_min_op_dist`);
// a level's columns are the first FeatureCount(level).
const std::vector<std::string>& FeatureNames();

// The nine reference points of §4.1 in the team frame.
struct Point {
  double x = 0, y = 0;
};
const std::array<Point, 9>& ReferencePoints();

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

// The state of show in the frame of the team playing on passing_side ('l' or 'r').
TeamFrame ToTeamFrame(const RcgShow& show, char passing_side);

void ComputePassFeatures(const TeamFrame& frame, FeatureVector* out);

// Geometry helpers of §1.5, exposed for tests: angles in degrees.
double AngleDeg(double ax, double ay, double bx, double by);  // (-180, 180], 0 when a == b
double WrapDeg(double delta);                                 // into (-180, 180]

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_PASS_FEATURES_H_
