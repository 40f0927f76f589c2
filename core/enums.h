// Closed sets shared by every layer: task kinds and states, match outcomes,
// feature levels, Elo models. Each has a fixed name that is what the database and the
// wire store; names are never changed or reused.
#ifndef KICKOFF_CORE_ENUMS_H_
#define KICKOFF_CORE_ENUMS_H_

#include <cstddef>
#include <optional>
#include <string_view>

namespace kickoff {

enum class TaskKind { kMatch, kExtract, kTrain };
// kNotNeeded: a match of a sequential test decided before it was played.
enum class TaskState { kQueued, kLeased, kDone, kFailed, kCancelled, kNotNeeded };
inline constexpr size_t kTaskStateCount = 6;

// How a match ended (architecture.md §6 step 5).
enum class MatchOutcome {
  kCompleted,     // played to time_over with both sides present
  kInvalid,       // finished, but a side was missing players (validity evidence says which)
  kTimeout,       // the wall-clock deadline passed
  kStalled,       // the log stopped growing
  kServerFailed,  // the server exited early or never listened
  kTeamFailed,    // a team process failed to start or to connect
  kSpawnFailed,   // a program could not be started at all
  kCancelled,     // the batch was cancelled or the worker stopped
};

enum class FeatureLevel { kLow, kMid, kHigh };

// How pass samples are drawn from a log (README "Datasets"): kPass, the
// passer's last kick before a team-mate's touch (dataset-spec.md §2.3);
// kPossession, every play_on cycle in which the team holds the ball,
// labelled with its next holder, the holder itself included (the public
// extractor's rule, §6's alternative).
enum class Sampling { kPass, kPossession };

// The Elo scale of a sequential test's bounds (analysis/sprt.h).
enum class EloModel { kLogistic, kNormalized };

std::string_view Name(TaskKind v);
std::string_view Name(TaskState v);
std::string_view Name(MatchOutcome v);
std::string_view Name(FeatureLevel v);
std::string_view Name(EloModel v);
std::string_view Name(Sampling v);

std::optional<TaskKind> ParseTaskKind(std::string_view s);
std::optional<TaskState> ParseTaskState(std::string_view s);
std::optional<MatchOutcome> ParseMatchOutcome(std::string_view s);
std::optional<FeatureLevel> ParseFeatureLevel(std::string_view s);
std::optional<EloModel> ParseEloModel(std::string_view s);
std::optional<Sampling> ParseSampling(std::string_view s);

// done, failed, cancelled and not_needed never change again (but a retry
// of a batch queues its failed tasks anew).
inline bool IsTerminal(TaskState s) {
  return s == TaskState::kDone || s == TaskState::kFailed || s == TaskState::kCancelled ||
         s == TaskState::kNotNeeded;
}

// Number of features of a level: 92, 352, 385 (dataset-spec.md).
int FeatureCount(FeatureLevel level);

}  // namespace kickoff

#endif  // KICKOFF_CORE_ENUMS_H_
