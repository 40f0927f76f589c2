#include "core/enums.h"

#include <array>
#include <utility>

namespace kickoff {
namespace {

template <typename E, size_t N>
std::string_view NameIn(const std::array<std::pair<E, std::string_view>, N>& table, E v) {
  for (const auto& [e, n] : table) {
    if (e == v) {
      return n;
    }
  }
  return "?";
}

template <typename E, size_t N>
std::optional<E> ParseIn(const std::array<std::pair<E, std::string_view>, N>& table,
                         std::string_view s) {
  for (const auto& [e, n] : table) {
    if (n == s) {
      return e;
    }
  }
  return std::nullopt;
}

constexpr std::array<std::pair<TaskKind, std::string_view>, 3> kKinds = {{
    {TaskKind::kMatch, "match"},
    {TaskKind::kExtract, "extract"},
    {TaskKind::kTrain, "train"},
}};
constexpr std::array<std::pair<TaskState, std::string_view>, kTaskStateCount> kStates = {{
    {TaskState::kQueued, "queued"},
    {TaskState::kLeased, "leased"},
    {TaskState::kDone, "done"},
    {TaskState::kFailed, "failed"},
    {TaskState::kCancelled, "cancelled"},
    {TaskState::kNotNeeded, "not_needed"},
}};
constexpr std::array<std::pair<MatchOutcome, std::string_view>, 8> kOutcomes = {{
    {MatchOutcome::kCompleted, "completed"},
    {MatchOutcome::kInvalid, "invalid"},
    {MatchOutcome::kTimeout, "timeout"},
    {MatchOutcome::kStalled, "stalled"},
    {MatchOutcome::kServerFailed, "server_failed"},
    {MatchOutcome::kTeamFailed, "team_failed"},
    {MatchOutcome::kSpawnFailed, "spawn_failed"},
    {MatchOutcome::kCancelled, "cancelled"},
}};
constexpr std::array<std::pair<FeatureLevel, std::string_view>, 3> kLevels = {{
    {FeatureLevel::kLow, "low"},
    {FeatureLevel::kMid, "mid"},
    {FeatureLevel::kHigh, "high"},
}};
constexpr std::array<std::pair<EloModel, std::string_view>, 2> kEloModels = {{
    {EloModel::kLogistic, "logistic"},
    {EloModel::kNormalized, "normalized"},
}};
constexpr std::array<std::pair<Sampling, std::string_view>, 2> kSamplings = {{
    {Sampling::kPass, "pass"},
    {Sampling::kPossession, "possession"},
}};

}  // namespace

std::string_view Name(TaskKind v) { return NameIn(kKinds, v); }
std::string_view Name(TaskState v) { return NameIn(kStates, v); }
std::string_view Name(MatchOutcome v) { return NameIn(kOutcomes, v); }
std::string_view Name(FeatureLevel v) { return NameIn(kLevels, v); }
std::string_view Name(EloModel v) { return NameIn(kEloModels, v); }
std::string_view Name(Sampling v) { return NameIn(kSamplings, v); }

std::optional<TaskKind> ParseTaskKind(std::string_view s) { return ParseIn(kKinds, s); }
std::optional<TaskState> ParseTaskState(std::string_view s) { return ParseIn(kStates, s); }
std::optional<MatchOutcome> ParseMatchOutcome(std::string_view s) { return ParseIn(kOutcomes, s); }
std::optional<FeatureLevel> ParseFeatureLevel(std::string_view s) { return ParseIn(kLevels, s); }
std::optional<EloModel> ParseEloModel(std::string_view s) { return ParseIn(kEloModels, s); }
std::optional<Sampling> ParseSampling(std::string_view s) { return ParseIn(kSamplings, s); }

int FeatureCount(FeatureLevel level) {
  switch (level) {
    case FeatureLevel::kLow:
      return 92;
    case FeatureLevel::kMid:
      return 352;
    case FeatureLevel::kHigh:
      return 385;
  }
  return 0;
}

}  // namespace kickoff
