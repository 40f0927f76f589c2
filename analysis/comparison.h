// Comparisons of match results for the reports (Table 3 and batch against
// batch): one team's view of its matches against one opponent, whatever side
// it played on, and the statistics between two such views.
//
// Only completed matches with a score count; the others (invalid, timeout,
// stalled, failed, cancelled, not played) are left out and counted. Wins,
// draws and losses are by the score of regulation and extra time; a
// shoot-out does not turn a draw into a win.
#ifndef KICKOFF_ANALYSIS_COMPARISON_H_
#define KICKOFF_ANALYSIS_COMPARISON_H_

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/stats.h"

namespace kickoff::analysis {

struct MatchRecord {
  std::string left, right;
  std::optional<int> left_score, right_score;
  std::string outcome;  // "completed", "invalid", ..., or "" when not played yet
};

struct TeamView {
  std::string team, opponent;
  int64_t valid = 0;
  std::map<std::string, int64_t> left_out;  // by outcome ("queued" for matches without one)
  std::vector<double> goals_for, goals_against, goal_diff;
  int64_t wins = 0, draws = 0, losses = 0;
  double mean_for = 0, mean_against = 0;
  Summary goal_difference;  // mean with its 95% t interval
  double win_rate = 0;
  Interval win_rate_ci;  // Wilson, 95%
  int64_t LeftOut() const;
};

// team's matches against opponent among records.
TeamView ViewOf(const std::vector<MatchRecord>& records, const std::string& team,
                const std::string& opponent);

// b against a: the difference of the mean goal differences (b - a) with
// Welch's t-test, and of the win rates with a two-proportion z-test.
struct ViewDifference {
  double goal_diff_change = 0;
  TestResult goal_diff_test;
  double win_rate_change = 0;
  TestResult win_rate_test;
};
ViewDifference Difference(const TeamView& a, const TeamView& b);

struct Table3Row {
  std::string opponent;
  TeamView baseline, candidate;
  ViewDifference difference;  // candidate against baseline
};

struct Table3 {
  std::string baseline, candidate;
  std::vector<Table3Row> rows;  // opponents in order of first appearance
};

// Every opponent that either team met (the two teams' own meetings are not a row).
Table3 BuildTable3(const std::vector<MatchRecord>& records, const std::string& baseline,
                   const std::string& candidate);

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_COMPARISON_H_
