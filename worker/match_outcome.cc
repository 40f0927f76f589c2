#include "worker/match_outcome.h"

namespace kickoff::worker {
namespace {

bool ElevenASide(const analysis::MatchSummary& s) {
  return s.present_at_start[0] >= 11 && s.present_at_start[1] >= 11 && s.present_at_end[0] >= 11 &&
         s.present_at_end[1] >= 11;
}

Outcome FromTheLog(const OutcomeEvidence& e) {
  if (!e.summary) {
    return {MatchOutcome::kServerFailed, !e.have_game_log      ? "no game log"
                                         : e.log_error.empty() ? "unreadable game log"
                                                               : e.log_error};
  }
  const analysis::MatchSummary& s = *e.summary;
  if (!s.time_over) {
    return {MatchOutcome::kServerFailed,
            "the server stopped at cycle " + std::to_string(s.last_time) + " without time_over"};
  }
  if (!ElevenASide(s)) {
    return {MatchOutcome::kInvalid,
            "players present at kick-off " + std::to_string(s.present_at_start[0]) + "+" +
                std::to_string(s.present_at_start[1]) + ", at the end " +
                std::to_string(s.present_at_end[0]) + "+" + std::to_string(s.present_at_end[1])};
  }
  return {MatchOutcome::kCompleted, ""};
}

}  // namespace

Outcome ClassifyOutcome(const OutcomeEvidence& e) {
  switch (e.stop) {
    case StopReason::kCancelled:
      return {MatchOutcome::kCancelled, "cancelled"};
    case StopReason::kTimeout:
      return {MatchOutcome::kTimeout,
              "no result within the deadline of " + std::to_string(e.deadline.count()) + " s"};
    case StopReason::kStalled:
      return {MatchOutcome::kStalled,
              "the game log did not grow for " + std::to_string(e.stall_after.count()) + " s"};
    case StopReason::kServerExit:
      break;
  }
  if (e.server_stderr.find("Waiting too long for clients") != std::string::npos) {
    return {MatchOutcome::kTeamFailed,
            "a team stopped answering: the server ended the match at cycle " +
                std::to_string(e.summary ? e.summary->last_time : 0)};
  }
  if (e.left_died || e.right_died) {
    const bool left = e.left_died.has_value();
    return {MatchOutcome::kTeamFailed,
            (left ? "left team " + e.left_team : "right team " + e.right_team) +
                " died during the match (" + (left ? e.left_died : e.right_died)->ToString() + ")"};
  }
  if (!e.server_exit || !e.server_exit->exited || e.server_exit->code != 0) {
    return {MatchOutcome::kServerFailed,
            "the server ended with " +
                (e.server_exit ? e.server_exit->ToString() : std::string("no exit status"))};
  }
  return FromTheLog(e);
}

}  // namespace kickoff::worker
