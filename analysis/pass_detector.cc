#include "analysis/pass_detector.h"

#include <charconv>
#include <cmath>

namespace kickoff::analysis {
namespace {

constexpr double kTouchSlack = 0.1;   // §2.1: the guard's extra 0.1 m
constexpr double kTackleReach = 2.0;  // §2.1: the tackle guard

bool ReadDouble(const std::map<std::string, std::string>& params, const char* key, double* out) {
  auto it = params.find(key);
  if (it == params.end()) {
    return false;
  }
  const std::string& s = it->second;
  double v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) {
    return false;
  }
  *out = v;
  return true;
}

}  // namespace

TeamFrame ToTeamFrame(const RcgShow& show, char passing_side) {
  const double s = passing_side == 'r' ? -1.0 : 1.0;
  TeamFrame f;
  f.ball_x = s * show.ball_x;
  f.ball_y = s * show.ball_y;
  f.ball_vx = s * show.ball_vx;
  f.ball_vy = s * show.ball_vy;
  const size_t own = passing_side == 'r' ? 11 : 0;
  const size_t other = 11 - own;
  for (size_t i = 0; i < 11; ++i) {
    for (auto [from, to] : {std::pair{own + i, i}, std::pair{other + i, 11 + i}}) {
      const RcgPlayer& p = show.players[from];
      Slot& slot = f.slots[to];
      slot.present = p.present();
      if (slot.present) {
        slot.x = s * p.x;
        slot.y = s * p.y;
        slot.vx = s * p.vx;
        slot.vy = s * p.vy;
      }
    }
  }
  return f;
}

void LogContext::OnServerParam(const std::map<std::string, std::string>& params) {
  ReadDouble(params, "ball_size", &ball_size_);
}

void LogContext::OnPlayerType(int id, const std::map<std::string, std::string>& params) {
  PlayerType t;
  ReadDouble(params, "player_size", &t.player_size);
  ReadDouble(params, "kickable_margin", &t.kickable_margin);
  types_[id] = t;
}

double LogContext::KickableArea(int type) const {
  auto it = types_.find(type);
  const PlayerType t = it == types_.end() ? PlayerType{} : it->second;
  return t.player_size + t.kickable_margin + ball_size_;
}

void LogContext::OnTeam(const RcgTeam& team) {
  left_ = team.left;
  right_ = team.right;
}

PassSample MakeSample(const RcgShow& t, size_t holder, size_t receiver, const LogContext& log) {
  const char side = holder < 11 ? 'l' : 'r';
  PassSample s;
  s.cycle = t.time;
  s.side = side;
  s.team = side == 'l' ? log.left() : log.right();
  s.opponent = side == 'l' ? log.right() : log.left();
  s.passer = static_cast<int>(holder % 11) + 1;
  s.receiver = static_cast<int>(receiver % 11) + 1;
  const RcgPlayer& pa = t.players[holder];
  s.passer_ball_dist = std::hypot(pa.x - t.ball_x, pa.y - t.ball_y);
  ComputePassFeatures(ToTeamFrame(t, side), &s.features);
  return s;
}

void PassDetector::OnPlayMode(int /*time*/, std::string_view mode) {
  mode_play_on_ = mode == "play_on";
}

void PassDetector::OnShow(const RcgShow& show) {
  ++stats_.shows;
  const bool play_on = mode_play_on_;
  stats_.play_on_shows += play_on ? 1 : 0;
  if (have_prev_ && prev_play_on_) {
    ProcessTouches(prev_, show);
  }
  if (!play_on && have_pending_) {  // the segment ended before anyone touched the ball
    have_pending_ = false;
    ++stats_.segment_ended;
  }
  prev_ = show;
  prev_play_on_ = play_on;
  have_prev_ = true;
}

void PassDetector::ProcessTouches(const RcgShow& t, const RcgShow& next) {
  std::array<Touch, 22> touches;
  size_t n = 0;
  for (size_t i = 0; i < 22; ++i) {
    const RcgPlayer& p = t.players[i];
    const RcgPlayer& q = next.players[i];
    if (!p.present()) {
      continue;
    }
    const bool kick = q.counters[kRcgKick] > p.counters[kRcgKick];
    const bool tackle = q.counters[kRcgTackle] > p.counters[kRcgTackle];
    const bool catched = q.counters[kRcgCatch] > p.counters[kRcgCatch];
    if (!kick && !tackle && !catched) {
      continue;
    }
    const double d = std::hypot(p.x - t.ball_x, p.y - t.ball_y);
    const bool kick_ok = kick && d <= KickableArea(p.type) + kTouchSlack;
    const bool tackle_ok = tackle && d <= kTackleReach + kTouchSlack;
    stats_.rejected_kicks += kick && !kick_ok ? 1 : 0;
    stats_.rejected_tackles += tackle && !tackle_ok ? 1 : 0;
    if (!kick_ok && !tackle_ok && !catched) {
      continue;
    }
    touches[n++] = {i, kick_ok && !tackle_ok && !catched};
    ++stats_.touches;
    stats_.kicks += kick_ok ? 1 : 0;
  }
  if (n == 0) {
    return;
  }
  if (have_pending_) {
    have_pending_ = false;
    if (n > 1) {
      ++stats_.contested;
    } else if (touches[0].index == pending_passer_) {
      ++stats_.self_touches;
    } else if ((touches[0].index < 11) != (pending_passer_ < 11)) {
      ++stats_.intercepted;
    } else {
      ++stats_.samples[pending_passer_ < 11 ? 0 : 1];
      sink_(MakeSample(pending_, pending_passer_, touches[0].index, log_));
    }
  }
  if (n == 1 && touches[0].kick_only) {
    pending_ = t;
    pending_passer_ = touches[0].index;
    have_pending_ = true;
  }
}

}  // namespace kickoff::analysis
