// MatchSummary: what a worker needs from a finished match's game log: the
// final score and penalty scores (last team record), whether time_over was
// reached, the players present per side at kick-off and at the end, and the
// kicks, tackles and catches seen through the command counters.
#ifndef KICKOFF_ANALYSIS_MATCH_SUMMARY_H_
#define KICKOFF_ANALYSIS_MATCH_SUMMARY_H_

#include <array>
#include <string>

#include "analysis/rcg_reader.h"
#include "core/status.h"

namespace kickoff::analysis {

struct MatchSummary {
  int version = 0;
  std::string left_name, right_name;  // from the team records ("null" = absent)
  int left_score = 0, right_score = 0;
  bool has_penalties = false;
  int left_pen_scored = 0, right_pen_scored = 0, left_pen_taken = 0, right_pen_taken = 0;
  bool time_over = false;
  int shows = 0;
  int first_time = 0, last_time = 0;
  // Index 0 left, 1 right. A player counts as present when it is on the
  // pitch or was sent off (RcgPlayer::sent_off): a red card is football, a
  // crashed program is not.
  std::array<int, 2> present_at_start{};  // in the first show
  std::array<int, 2> present_at_end{};    // in the last show
  std::array<int, 2> min_present{};       // fewest in any show
  std::array<int, 2> kicks{}, tackles{}, catches{};
  int64_t damaged_lines = 0;
  std::string first_damage;
};

// Reads a log into a summary; same errors as ReadRcg.
Result<MatchSummary> SummarizeRcg(const std::string& path);

// The handler behind SummarizeRcg, for reads that do more at the same time.
class SummaryBuilder : public RcgHandler {
 public:
  void OnHeader(int version) override { s_.version = version; }
  void OnShow(const RcgShow& show) override;
  void OnPlayMode(int time, std::string_view mode) override;
  void OnTeam(const RcgTeam& team) override;
  void OnDamage(int64_t line, std::string_view what) override;
  const MatchSummary& summary() const { return s_; }

 private:
  MatchSummary s_;
  RcgShow prev_;
  bool have_prev_ = false;
};

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_MATCH_SUMMARY_H_
