// PossessionDetector: the samples of the public log extractor's rule, the
// `possession` sampling (README "Datasets"; dataset-spec.md §6 names it as
// the alternative to §2.3's pass samples).
//
// The holder of a show record is the first player (l1..l11, then r1..r11)
// within its kickable area of the ball, by distance alone: no command
// counters, no slack. Every play_on record with a holder is a sample of the
// holder's team. Its label is found scanning forward in the same play-on
// segment, skipping the very next record: the first later record with a
// holder decides; a holder of the same team is the label (the holder itself
// included: holds and dribbles label "self"), an opponent drops the sample.
// A segment that ends first (a record in any other playmode, or a
// playmode record that is not play_on) drops it too. Features come from the
// sample's record alone, as for pass samples.
#ifndef KICKOFF_ANALYSIS_POSSESSION_DETECTOR_H_
#define KICKOFF_ANALYSIS_POSSESSION_DETECTOR_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/pass_detector.h"
#include "analysis/rcg_reader.h"

namespace kickoff::analysis {

struct PossessionStats {
  int64_t shows = 0;
  int64_t play_on_shows = 0;
  int64_t held = 0;                  // play_on shows with a holder
  std::array<int64_t, 2> samples{};  // by the holder's side (0 left, 1 right)
  int64_t self_labels = 0;           // samples labelled with their own holder
  int64_t lost = 0;                  // dropped: an opponent held the ball first
  int64_t segment_ended = 0;         // dropped: the play segment ended first
};

// The index (0-21) of the holder of show, by the rule above.
std::optional<size_t> HolderOf(const RcgShow& show, const LogContext& log);

class PossessionDetector : public Sampler {
 public:
  explicit PossessionDetector(Sink sink) : Sampler(std::move(sink)) {}

  void OnShow(const RcgShow& show) override;
  void OnPlayMode(int time, std::string_view mode) override;

  const PossessionStats& stats() const { return stats_; }

 private:
  struct Pending {
    RcgShow show;
    size_t holder = 0;
    int64_t record = 0;  // index of the show record
  };
  void EndSegment();

  PossessionStats stats_;
  bool mode_play_on_ = false;
  // At most two: the samples of the last two records with a holder.
  std::vector<Pending> pending_;
};

}  // namespace kickoff::analysis

#endif  // KICKOFF_ANALYSIS_POSSESSION_DETECTOR_H_
