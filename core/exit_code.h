// The exit codes of every kickoff command, and the one mapping from a Status:
//   0  done
//   1  the work failed, or the coordinator could not be reached or said no
//      (a match that did not complete, a stale batch, a wrong token)
//   2  bad input: a file or flag that does not read, a batch or team that
//      does not exist
#ifndef KICKOFF_CORE_EXIT_CODE_H_
#define KICKOFF_CORE_EXIT_CODE_H_

#include "core/status.h"

namespace kickoff {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;

inline int ExitCodeFor(const Status& s) {
  switch (s.code()) {
    case StatusCode::kOk:
      return kExitOk;
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
      return kExitBadInput;
    default:
      return kExitFailed;
  }
}

}  // namespace kickoff

#endif  // KICKOFF_CORE_EXIT_CODE_H_
