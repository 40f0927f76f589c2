// What a match that got as far as kick-off came to: the outcome and its
// reason, from the evidence the runner collected once every process was
// gone. Pure: MatchRunner gathers the evidence, this decides, and the rules
// are tested on their own (match_outcome_test.cc).
//
// The order of the rules is the order of trust: a stop the runner forced
// (cancel, deadline, stall) says why the match ended; then what the server
// said (it gave up waiting for a team), a team that died, the server's own
// exit, and last the game log (read whole, played to time_over, eleven a
// side at kick-off and at the end).
#ifndef KICKOFF_WORKER_MATCH_OUTCOME_H_
#define KICKOFF_WORKER_MATCH_OUTCOME_H_

#include <chrono>
#include <optional>
#include <string>

#include "analysis/match_summary.h"
#include "core/enums.h"
#include "worker/process.h"

namespace kickoff::worker {

// Why the runner stopped watching a match.
enum class StopReason {
  kServerExit,  // the server exited (the normal end)
  kTimeout,     // the wall-clock deadline passed
  kStalled,     // the game log stopped growing after kick-off
  kCancelled,   // the task was cancelled or the worker is stopping
};

struct OutcomeEvidence {
  StopReason stop = StopReason::kServerExit;
  std::chrono::seconds deadline{0};     // the match's, for the reason
  std::chrono::seconds stall_after{0};  // likewise
  std::string left_team, right_team;    // registry names, for the reason
  // A team whose command ended while the match ran, but by a clean exit of
  // a team that detaches: what it ended with.
  std::optional<ProcessExit> left_died, right_died;
  std::optional<ProcessExit> server_exit;  // none: it was still there when stopped
  std::string server_stderr;               // its end
  bool have_game_log = false;              // a game log was found
  // The game log read to its end; none when it could not be read (why in
  // log_error).
  std::optional<analysis::MatchSummary> summary;
  std::string log_error;
};

struct Outcome {
  MatchOutcome outcome = MatchOutcome::kCompleted;
  std::string detail;  // empty for completed
};

Outcome ClassifyOutcome(const OutcomeEvidence& e);

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_MATCH_OUTCOME_H_
