#include "analysis/match_summary.h"

#include <algorithm>

namespace kickoff::analysis {

void SummaryBuilder::OnShow(const RcgShow& show) {
  std::array<int, 2> present{};
  for (size_t i = 0; i < show.players.size(); ++i) {
    const RcgPlayer& p = show.players[i];
    const size_t side = i < 11 ? 0 : 1;
    present[side] += p.present() || p.sent_off() ? 1 : 0;
    if (have_prev_) {
      const RcgPlayer& q = prev_.players[i];
      if (p.counters[kRcgKick] > q.counters[kRcgKick]) {
        s_.kicks[side] += p.counters[kRcgKick] - q.counters[kRcgKick];
      }
      if (p.counters[kRcgTackle] > q.counters[kRcgTackle]) {
        s_.tackles[side] += p.counters[kRcgTackle] - q.counters[kRcgTackle];
      }
      if (p.counters[kRcgCatch] > q.counters[kRcgCatch]) {
        s_.catches[side] += p.counters[kRcgCatch] - q.counters[kRcgCatch];
      }
    }
  }
  if (s_.shows == 0) {
    s_.present_at_start = present;
    s_.min_present = present;
    s_.first_time = show.time;
  }
  for (size_t side = 0; side < 2; ++side) {
    s_.min_present[side] = std::min(s_.min_present[side], present[side]);
  }
  s_.present_at_end = present;
  s_.last_time = show.time;
  ++s_.shows;
  prev_ = show;
  have_prev_ = true;
}

void SummaryBuilder::OnPlayMode(int /*time*/, std::string_view mode) {
  if (mode == "time_over") {
    s_.time_over = true;
  }
}

void SummaryBuilder::OnTeam(const RcgTeam& t) {
  s_.left_name = t.left;
  s_.right_name = t.right;
  s_.left_score = t.left_score;
  s_.right_score = t.right_score;
  s_.has_penalties = t.has_penalties;
  if (t.has_penalties) {
    s_.left_pen_scored = t.left_pen_scored;
    s_.right_pen_scored = t.right_pen_scored;
    s_.left_pen_taken = t.left_pen_scored + t.left_pen_missed;
    s_.right_pen_taken = t.right_pen_scored + t.right_pen_missed;
  }
}

void SummaryBuilder::OnDamage(int64_t line, std::string_view what) {
  if (s_.damaged_lines++ == 0) {
    s_.first_damage = "line " + std::to_string(line) + ": " + std::string(what);
  }
}

Result<MatchSummary> SummarizeRcg(const std::string& path) {
  SummaryBuilder b;
  KICKOFF_RETURN_IF_ERROR(ReadRcg(path, b));
  return b.summary();
}

}  // namespace kickoff::analysis
