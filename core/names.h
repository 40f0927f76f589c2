// Name rules shared by configs, the store and the worker.
#ifndef KICKOFF_CORE_NAMES_H_
#define KICKOFF_CORE_NAMES_H_

#include <string_view>

namespace kickoff {

// rcssserver accepts team names of 1-15 characters of [A-Za-z0-9_-] from
// every client version (it also takes '+' from some; we do not, so that a
// name is always safe in a file name).
bool IsValidRcssTeamName(std::string_view name);

// Names of registry teams, batches, labels and profiles: 1-64 characters of
// [A-Za-z0-9_.-], not starting with '.' (so never "..", never a path).
bool IsValidConfigName(std::string_view name);

// Artifact and file names chosen by clients: like IsValidConfigName but up to
// 128 characters; never contains '/', NUL or "..", never starts with '.'.
bool IsSafeFileName(std::string_view name);

}  // namespace kickoff

#endif  // KICKOFF_CORE_NAMES_H_
