// PassDetector: finds the pass samples of a game log (dataset-spec.md §2).
//
// It is an RcgHandler: feed it a log with ReadRcg() (or lines with
// ParseRcgLine) and it calls the sink once per sample, in log order, for
// both sides. A touch at record t is read from the command counters between
// record t and t+1 with the spec's distance guards; only records whose
// current playmode is play_on form play segments. A sample is A's kick at t
// (A the only toucher) followed, as the next touch of the segment, by a
// touch of exactly one teammate B != A. Features come from record t alone:
// the detector keeps record t until it knows the next touch, and never reads
// a later record into them.
#ifndef KICKOFF_ANALYSIS_PASS_DETECTOR_H_
#define KICKOFF_ANALYSIS_PASS_DETECTOR_H_

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "analysis/pass_features.h"
#include "analysis/rcg_reader.h"

namespace kickoff::analysis {

// What a sampler reads of a log besides its shows: the kickable area of
// each player type (§2.1) and the teams' names.
class LogContext {
 public:
  void OnServerParam(const std::map<std::string, std::string>& params);
  void OnPlayerType(int id, const std::map<std::string, std::string>& params);
  void OnTeam(const RcgTeam& team);
  // player_size + kickable_margin(type) + ball_size (§2.1).
  double KickableArea(int type) const;
  const std::string& left() const { return left_; }
  const std::string& right() const { return right_; }

 private:
  struct PlayerType {
    double player_size = 0.3;
    double kickable_margin = 0.7;
  };
  double ball_size_ = 0.085;
  std::map<int, PlayerType> types_;
  std::string left_ = "null", right_ = "null";
};

// The state of show in the frame of the team playing on passing_side ('l'
// or 'r'): a 180° rotation for the right side (dataset-spec.md §1.3).
TeamFrame ToTeamFrame(const RcgShow& show, char passing_side);

struct PassSample {
  int cycle = 0;     // time of record t
  char side = 0;     // passing side, 'l' or 'r'
  std::string team;  // passing team's name in the log
  std::string opponent;
  int passer = 0;               // unum of A
  int receiver = 0;             // unum of B (label = receiver - 1)
  double passer_ball_dist = 0;  // metres, at record t
  FeatureVector features{};
};

// The sample of record t whose ball holder is players[holder] (0-21: l1..l11,
// r1..r11) and whose label is players[receiver] of the same side, its
// features from t alone.
PassSample MakeSample(const RcgShow& t, size_t holder, size_t receiver, const LogContext& log);

// What the detector saw, for reports and tests.
struct PassStats {
  int64_t shows = 0;
  int64_t play_on_shows = 0;
  int64_t touches = 0;         // player touches at play_on records
  int64_t kicks = 0;           // of which kicks
  int64_t rejected_kicks = 0;  // kick-counter rises beyond the distance guard
  int64_t rejected_tackles = 0;
  std::array<int64_t, 2> samples{};  // by passing side (0 left, 1 right)
  int64_t intercepted = 0;           // next touch by an opponent
  int64_t self_touches = 0;          // next touch by the kicker again
  int64_t contested = 0;             // dropped: several players touched at once
  int64_t segment_ended = 0;         // dropped: the play segment ended first
};

// What the samplers (this one and analysis/possession_detector.h) share:
// the sink of their samples and what they read of the log besides shows.
class Sampler : public RcgHandler {
 public:
  using Sink = std::function<void(const PassSample&)>;

  void OnServerParam(const std::map<std::string, std::string>& params) override {
    log_.OnServerParam(params);
  }
  void OnPlayerType(int id, const std::map<std::string, std::string>& params) override {
    log_.OnPlayerType(id, params);
  }
  void OnTeam(const RcgTeam& team) override { log_.OnTeam(team); }

  const std::string& left_name() const { return log_.left(); }
  const std::string& right_name() const { return log_.right(); }
  double KickableArea(int type) const { return log_.KickableArea(type); }

 protected:
  explicit Sampler(Sink sink) : sink_(std::move(sink)) {}

  Sink sink_;
  LogContext log_;
};

class PassDetector : public Sampler {
 public:
  explicit PassDetector(Sink sink) : Sampler(std::move(sink)) {}

  void OnShow(const RcgShow& show) override;
  void OnPlayMode(int time, std::string_view mode) override;

  const PassStats& stats() const { return stats_; }

 private:
  struct Touch {
    size_t index;  // 0-21: l1..l11, r1..r11
    bool kick_only;
  };

  void ProcessTouches(const RcgShow& t, const RcgShow& next);

  PassStats stats_;
  bool mode_play_on_ = false;  // the current playmode
  RcgShow prev_;               // record t, once known
  bool prev_play_on_ = false;
  bool have_prev_ = false;
  RcgShow pending_;  // record of the candidate kick
  bool have_pending_ = false;
  size_t pending_passer_ = 0;
};

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_PASS_DETECTOR_H_
