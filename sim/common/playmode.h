// rcssserver's play modes (rcssserver-reference.md §4.3), the subset minisim
// uses, with their log names.
#ifndef KICKOFF_SIM_COMMON_PLAYMODE_H_
#define KICKOFF_SIM_COMMON_PLAYMODE_H_

#include <optional>
#include <string_view>

namespace kickoff::sim {

enum class PlayMode {
  kBeforeKickOff,
  kTimeOver,
  kPlayOn,
  kKickOffL,
  kKickOffR,
  kKickInL,
  kKickInR,
  kFreeKickL,
  kFreeKickR,
  kCornerKickL,
  kCornerKickR,
  kGoalKickL,
  kGoalKickR,
  kGoalL,
  kGoalR,
  kPenaltySetupL,
  kPenaltySetupR,
  kPenaltyReadyL,
  kPenaltyReadyR,
  kPenaltyTakenL,
  kPenaltyTakenR,
  kPenaltyMissL,
  kPenaltyMissR,
  kPenaltyScoreL,
  kPenaltyScoreR,
};

std::string_view PlayModeName(PlayMode m);
std::optional<PlayMode> ParsePlayMode(std::string_view name);

// 'l' for modes of the left side, 'r' for the right, 0 for neither.
char PlayModeSide(PlayMode m);

// Set plays: the named side restarts play with a kick.
bool IsSetPlay(PlayMode m);

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_COMMON_PLAYMODE_H_
