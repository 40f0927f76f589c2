#include "analysis/possession_detector.h"

#include <cmath>

namespace kickoff::analysis {

std::optional<size_t> HolderOf(const RcgShow& show, const LogContext& log) {
  for (size_t i = 0; i < show.players.size(); ++i) {
    const RcgPlayer& p = show.players[i];
    if (p.present() &&
        std::hypot(p.x - show.ball_x, p.y - show.ball_y) <= log.KickableArea(p.type)) {
      return i;
    }
  }
  return std::nullopt;
}

void PossessionDetector::OnPlayMode(int /*time*/, std::string_view mode) {
  mode_play_on_ = mode == "play_on";
  if (!mode_play_on_) {
    EndSegment();
  }
}

void PossessionDetector::EndSegment() {
  stats_.segment_ended += static_cast<int64_t>(pending_.size());
  pending_.clear();
}

void PossessionDetector::OnShow(const RcgShow& show) {
  const int64_t record = stats_.shows++;
  if (!mode_play_on_) {
    EndSegment();
    return;
  }
  ++stats_.play_on_shows;
  const std::optional<size_t> holder = HolderOf(show, log_);
  if (!holder) {
    return;
  }
  ++stats_.held;
  // This record decides every pending sample but that of the record just
  // before it (the very next record of a sample is skipped).
  size_t kept = 0;
  for (Pending& p : pending_) {
    if (p.record >= record - 1) {
      if (&pending_[kept] != &p) {
        pending_[kept] = p;
      }
      ++kept;
      continue;
    }
    if ((p.holder < 11) != (*holder < 11)) {
      ++stats_.lost;
      continue;
    }
    ++stats_.samples[p.holder < 11 ? 0 : 1];
    stats_.self_labels += p.holder == *holder ? 1 : 0;
    sink_(MakeSample(p.show, p.holder, *holder, log_));
  }
  pending_.resize(kept);
  pending_.push_back({show, *holder, record});
}

}  // namespace kickoff::analysis
