#include "analysis/comparison.h"

#include <algorithm>

namespace kickoff::analysis {

int64_t TeamView::LeftOut() const {
  int64_t n = 0;
  for (const auto& [outcome, k] : left_out) {
    n += k;
  }
  return n;
}

TeamView ViewOf(const std::vector<MatchRecord>& records, const std::string& team,
                const std::string& opponent) {
  TeamView v;
  v.team = team;
  v.opponent = opponent;
  for (const MatchRecord& r : records) {
    const bool on_left = r.left == team && r.right == opponent;
    const bool on_right = r.right == team && r.left == opponent;
    if (!on_left && !on_right) {
      continue;
    }
    if (r.outcome != "completed" || !r.left_score || !r.right_score) {
      ++v.left_out[r.outcome.empty() ? "not played" : r.outcome];
      continue;
    }
    const int gf = on_left ? *r.left_score : *r.right_score;
    const int ga = on_left ? *r.right_score : *r.left_score;
    v.goals_for.push_back(gf);
    v.goals_against.push_back(ga);
    v.goal_diff.push_back(gf - ga);
    (gf > ga ? v.wins : gf == ga ? v.draws : v.losses) += 1;
  }
  v.valid = static_cast<int64_t>(v.goal_diff.size());
  v.mean_for = Summarise(v.goals_for).mean;
  v.mean_against = Summarise(v.goals_against).mean;
  v.goal_difference = Summarise(v.goal_diff);
  v.win_rate = v.valid > 0 ? static_cast<double>(v.wins) / static_cast<double>(v.valid) : 0;
  v.win_rate_ci = Wilson(v.wins, v.valid);
  return v;
}

ViewDifference Difference(const TeamView& a, const TeamView& b) {
  ViewDifference d;
  d.goal_diff_change = b.goal_difference.mean - a.goal_difference.mean;
  d.goal_diff_test = WelchT(b.goal_diff, a.goal_diff);
  d.win_rate_change = b.win_rate - a.win_rate;
  d.win_rate_test = TwoProportionZ(b.wins, b.valid, a.wins, a.valid);
  return d;
}

Table3 BuildTable3(const std::vector<MatchRecord>& records, const std::string& baseline,
                   const std::string& candidate) {
  Table3 t;
  t.baseline = baseline;
  t.candidate = candidate;
  std::vector<std::string> opponents;
  auto add = [&](const std::string& o) {
    if (o != baseline && o != candidate &&
        std::find(opponents.begin(), opponents.end(), o) == opponents.end()) {
      opponents.push_back(o);
    }
  };
  for (const MatchRecord& r : records) {
    if (r.left == baseline || r.left == candidate) {
      add(r.right);
    }
    if (r.right == baseline || r.right == candidate) {
      add(r.left);
    }
  }
  for (const std::string& o : opponents) {
    Table3Row row;
    row.opponent = o;
    row.baseline = ViewOf(records, baseline, o);
    row.candidate = ViewOf(records, candidate, o);
    row.difference = Difference(row.baseline, row.candidate);
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace kickoff::analysis
