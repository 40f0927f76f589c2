// kickoff_marking.h: the defensive marking of the Cyrus paper (section "Using
// this dataset in Cyrus team"), as pure functions on the kit's WorldSnapshot
// (kickoff_features.h), so that it is tested without librcsc:
//
//   Eq. 1  OpponentScore = x + max(0, 40 - dist(opponent, our goal centre))
//   Eq. 2  OpponentScore = Eq. 1 * (1 + p(unum)), p the receiver model's
//          probability that the opponent holder passes to that opponent.
//
// The opponents are ranked by score, every (opponent, defender) pair gets a
// mark score, and a greedy loop gives the highest-ranked opponent its best
// defender, removes both and repeats.
//
// Frames and signs. The snapshot is in the agent's frame (ours attack +x, our
// goal centre at (-52.5, 0)). The paper's x is the opponent's position in the
// frame where the opponents attack, i.e. towards our goal, so that an
// opponent nearer our goal scores higher; it is measured from the opponents'
// own goal line: x = 52.5 - x_agent, in [0, 105]. Measuring from their goal
// line instead of the centre line shifts every Eq. 1 score by the same 52.5,
// which leaves Eq. 1's ranking as it is, and keeps every score positive, so
// that Eq. 2's factor (1 + p) always raises a likely receiver (a negative
// score multiplied by it would fall).
//
// Mark score of a pair: the distance from the defender's home position (its
// formation position this cycle) to the opponent's mark point; the best
// defender is the nearest, and none farther than MarkingOptions::max_reach
// takes the mark. Home positions, not the defenders' current positions, so
// that every agent, each computing the assignment from its own view, gets the
// same one as far as their views of the opponents agree.
//
// Pure functions on values; no state, no I/O. C++17.
#ifndef KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_MARKING_H_
#define KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_MARKING_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include "integrations/librcsc/kickoff_features.h"

namespace kickoff_librcsc {

struct MarkingOptions {
  // The mark point is this far from the opponent towards our goal centre
  // (goal-side), or on the goal centre when the opponent is nearer.
  double goal_side = 1.5;
  // A defender takes a mark only this close to its home position (m).
  double max_reach = 15.0;
};

struct RankedOpponent {
  int unum = 0;  // 1-11
  double score = 0;
};

// A defender that may mark, with its home position in the agent's frame.
struct Marker {
  int unum = 0;  // 1-11
  double home_x = 0, home_y = 0;
};

struct Mark {
  int defender = 0;     // our unum
  int opponent = 0;     // their unum
  double x = 0, y = 0;  // the mark point, in the agent's frame
};

// Eq. 1 for an opponent at (x, y) of the agent's frame (see the header).
inline double ThreatScore(double x, double y) {
  const double x_attack = detail::kHalfLength - x;
  const double to_our_goal = std::hypot(x + detail::kHalfLength, y);
  return x_attack + std::max(0.0, 40.0 - to_our_goal);
}

// The known opponents of w except `holder` (their unum; 0 for none), by
// Eq. 1, or Eq. 2 with p (p[u - 1] for their player u), highest first, ties
// by the lower unum.
inline std::vector<RankedOpponent> RankOpponents(const WorldSnapshot& w, int holder,
                                                 const std::optional<Probabilities>& p) {
  std::vector<RankedOpponent> ranked;
  for (int u = 1; u <= kTeamSize; ++u) {
    const PlayerState& o = w.theirs[static_cast<size_t>(u - 1)];
    if (!o.known || u == holder) {
      continue;
    }
    double s = ThreatScore(o.x, o.y);
    if (p) {
      s *= 1.0 + (*p)[static_cast<size_t>(u - 1)];
    }
    ranked.push_back({u, s});
  }
  std::stable_sort(
      ranked.begin(), ranked.end(),
      [](const RankedOpponent& a, const RankedOpponent& b) { return a.score > b.score; });
  return ranked;
}

// Where a defender marking opponent o stands (agent's frame).
inline std::pair<double, double> MarkPoint(const PlayerState& o, const MarkingOptions& opt) {
  const double gx = -detail::kHalfLength - o.x;
  const double gy = -o.y;
  const double d = std::hypot(gx, gy);
  if (d <= opt.goal_side) {
    return {-detail::kHalfLength, 0.0};
  }
  return {o.x + gx / d * opt.goal_side, o.y + gy / d * opt.goal_side};
}

// The greedy assignment: in the order of `ranked`, each opponent gets the
// remaining marker whose home position is nearest its mark point (ties: the
// lower unum), if within max_reach; both leave the pool. Opponents no marker
// can reach stay unmarked. At most one mark per defender and per opponent.
inline std::vector<Mark> AssignMarks(const WorldSnapshot& w,
                                     const std::vector<RankedOpponent>& ranked,
                                     std::vector<Marker> markers, const MarkingOptions& opt) {
  std::sort(markers.begin(), markers.end(),
            [](const Marker& a, const Marker& b) { return a.unum < b.unum; });
  std::vector<Mark> marks;
  for (const RankedOpponent& r : ranked) {
    if (markers.empty()) {
      break;
    }
    const PlayerState& o = w.theirs[static_cast<size_t>(r.unum - 1)];
    const auto [mx, my] = MarkPoint(o, opt);
    size_t best = markers.size();
    double best_d = opt.max_reach;
    for (size_t i = 0; i < markers.size(); ++i) {  // by unum: a tie keeps the lower
      const double d = std::hypot(markers[i].home_x - mx, markers[i].home_y - my);
      if (d <= best_d && (best == markers.size() || d < best_d)) {
        best = i;
        best_d = d;
      }
    }
    if (best == markers.size()) {
      continue;
    }
    marks.push_back({markers[best].unum, r.unum, mx, my});
    markers.erase(markers.begin() + static_cast<std::ptrdiff_t>(best));
  }
  return marks;
}

}  // namespace kickoff_librcsc

#endif  // KICKOFF_INTEGRATIONS_LIBRCSC_KICKOFF_MARKING_H_
