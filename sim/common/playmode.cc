#include "sim/common/playmode.h"

#include <array>
#include <utility>

namespace kickoff::sim {
namespace {

constexpr std::array<std::pair<PlayMode, std::string_view>, 25> kNames = {{
    {PlayMode::kBeforeKickOff, "before_kick_off"},
    {PlayMode::kTimeOver, "time_over"},
    {PlayMode::kPlayOn, "play_on"},
    {PlayMode::kKickOffL, "kick_off_l"},
    {PlayMode::kKickOffR, "kick_off_r"},
    {PlayMode::kKickInL, "kick_in_l"},
    {PlayMode::kKickInR, "kick_in_r"},
    {PlayMode::kFreeKickL, "free_kick_l"},
    {PlayMode::kFreeKickR, "free_kick_r"},
    {PlayMode::kCornerKickL, "corner_kick_l"},
    {PlayMode::kCornerKickR, "corner_kick_r"},
    {PlayMode::kGoalKickL, "goal_kick_l"},
    {PlayMode::kGoalKickR, "goal_kick_r"},
    {PlayMode::kGoalL, "goal_l"},
    {PlayMode::kGoalR, "goal_r"},
    {PlayMode::kPenaltySetupL, "penalty_setup_l"},
    {PlayMode::kPenaltySetupR, "penalty_setup_r"},
    {PlayMode::kPenaltyReadyL, "penalty_ready_l"},
    {PlayMode::kPenaltyReadyR, "penalty_ready_r"},
    {PlayMode::kPenaltyTakenL, "penalty_taken_l"},
    {PlayMode::kPenaltyTakenR, "penalty_taken_r"},
    {PlayMode::kPenaltyMissL, "penalty_miss_l"},
    {PlayMode::kPenaltyMissR, "penalty_miss_r"},
    {PlayMode::kPenaltyScoreL, "penalty_score_l"},
    {PlayMode::kPenaltyScoreR, "penalty_score_r"},
}};

}  // namespace

std::string_view PlayModeName(PlayMode m) {
  for (const auto& [mode, name] : kNames) {
    if (mode == m) {
      return name;
    }
  }
  return "unknown";
}

std::optional<PlayMode> ParsePlayMode(std::string_view name) {
  for (const auto& [mode, n] : kNames) {
    if (n == name) {
      return mode;
    }
  }
  return std::nullopt;
}

char PlayModeSide(PlayMode m) {
  std::string_view n = PlayModeName(m);
  if (n.size() > 2 && n[n.size() - 2] == '_') {
    char c = n.back();
    if (c == 'l' || c == 'r') {
      return c;
    }
  }
  return 0;
}

bool IsSetPlay(PlayMode m) {
  switch (m) {
    case PlayMode::kKickOffL:
    case PlayMode::kKickOffR:
    case PlayMode::kKickInL:
    case PlayMode::kKickInR:
    case PlayMode::kFreeKickL:
    case PlayMode::kFreeKickR:
    case PlayMode::kCornerKickL:
    case PlayMode::kCornerKickR:
    case PlayMode::kGoalKickL:
    case PlayMode::kGoalKickR:
      return true;
    default:
      return false;
  }
}

}  // namespace kickoff::sim
