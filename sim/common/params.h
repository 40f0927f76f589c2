// The physical and rule constants minisim plays with: rcssserver 19's
// defaults (rcssserver-reference.md §7) for the parts minisim models.
#ifndef KICKOFF_SIM_COMMON_PARAMS_H_
#define KICKOFF_SIM_COMMON_PARAMS_H_

namespace kickoff::sim {

inline constexpr double kPitchHalfLength = 52.5;
inline constexpr double kPitchHalfWidth = 34.0;
inline constexpr double kGoalHalfWidth = 7.01;  // goal_width 14.02
inline constexpr double kPenaltyAreaLength = 16.5;
inline constexpr double kPenaltyAreaHalfWidth = 20.16;
inline constexpr double kCenterCircleRadius = 9.15;

inline constexpr double kBallSize = 0.085;
inline constexpr double kBallDecay = 0.94;
inline constexpr double kBallSpeedMax = 3.0;
inline constexpr double kBallAccelMax = 2.7;
inline constexpr double kBallRand = 0.05;

inline constexpr double kPlayerSize = 0.3;
inline constexpr double kPlayerDecay = 0.4;
inline constexpr double kPlayerSpeedMax = 1.05;
inline constexpr double kPlayerAccelMax = 1.0;
inline constexpr double kPlayerRand = 0.1;
inline constexpr double kInertiaMoment = 5.0;
inline constexpr double kKickableMargin = 0.7;
inline constexpr double kKickableArea = kPlayerSize + kKickableMargin + kBallSize;  // 1.085

inline constexpr double kKickPowerRate = 0.027;
inline constexpr double kKickRand = 0.1;
inline constexpr double kDashPowerRate = 0.006;
inline constexpr double kMaxPower = 100.0;
inline constexpr double kMinPower = -100.0;

inline constexpr double kStaminaMax = 8000.0;
inline constexpr double kStaminaIncMax = 45.0;
inline constexpr double kStaminaCapacity = 130600.0;
inline constexpr double kEffortMax = 1.0;
inline constexpr double kEffortMin = 0.6;
inline constexpr double kRecoverMax = 1.0;

inline constexpr double kCatchableAreaLength = 1.2;
inline constexpr double kCatchableAreaWidth = 1.0;
inline constexpr int kCatchBanCycle = 5;

inline constexpr int kPlayerTypes = 18;
inline constexpr int kTeamSize = 11;

}  // namespace kickoff::sim

#endif  // KICKOFF_SIM_COMMON_PARAMS_H_
