#include "worker/match_outcome.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace kickoff::worker {
namespace {

using ::testing::HasSubstr;

analysis::MatchSummary Played() {
  analysis::MatchSummary s;
  s.time_over = true;
  s.last_time = 6000;
  s.present_at_start = {11, 11};
  s.present_at_end = {11, 11};
  return s;
}

// A match that ended as it should: the server exited 0 with a whole log.
OutcomeEvidence Normal() {
  OutcomeEvidence e;
  e.stop = StopReason::kServerExit;
  e.deadline = std::chrono::seconds(700);
  e.stall_after = std::chrono::seconds(60);
  e.left_team = "Cyrus2018";
  e.right_team = "Helios2017";
  e.server_exit = ProcessExit{true, 0, 0, 30, 1};
  e.have_game_log = true;
  e.summary = Played();
  return e;
}

TEST(ClassifyOutcomeTest, AWholeLogOfElevenASideToTimeOverIsCompleted) {
  const Outcome o = ClassifyOutcome(Normal());
  EXPECT_EQ(o.outcome, MatchOutcome::kCompleted);
  EXPECT_EQ(o.detail, "");
}

TEST(ClassifyOutcomeTest, AStopTheRunnerForcedSaysWhyWhateverTheLogShows) {
  for (auto [stop, outcome, detail] :
       {std::tuple{StopReason::kCancelled, MatchOutcome::kCancelled, "cancelled"},
        std::tuple{StopReason::kTimeout, MatchOutcome::kTimeout,
                   "no result within the deadline of 700 s"},
        std::tuple{StopReason::kStalled, MatchOutcome::kStalled,
                   "the game log did not grow for 60 s"}}) {
    OutcomeEvidence e = Normal();
    e.stop = stop;
    e.left_died = ProcessExit{false, 0, 9};  // not what the match is remembered by
    const Outcome o = ClassifyOutcome(e);
    EXPECT_EQ(o.outcome, outcome);
    EXPECT_EQ(o.detail, detail);
  }
}

TEST(ClassifyOutcomeTest, TheServerGivingUpOnATeamIsATeamFailure) {
  OutcomeEvidence e = Normal();
  e.server_stderr = "...\nWaiting too long for clients\n";
  e.summary->last_time = 1234;
  const Outcome o = ClassifyOutcome(e);
  EXPECT_EQ(o.outcome, MatchOutcome::kTeamFailed);
  EXPECT_EQ(o.detail, "a team stopped answering: the server ended the match at cycle 1234");
}

TEST(ClassifyOutcomeTest, ATeamThatDiedDuringTheMatchIsNamedLeftFirst) {
  OutcomeEvidence e = Normal();
  e.right_died = ProcessExit{false, 0, 11};
  Outcome o = ClassifyOutcome(e);
  EXPECT_EQ(o.outcome, MatchOutcome::kTeamFailed);
  EXPECT_THAT(o.detail, HasSubstr("right team Helios2017 died during the match (signal 11"));
  e.left_died = ProcessExit{true, 3, 0};
  o = ClassifyOutcome(e);
  EXPECT_EQ(o.detail, "left team Cyrus2018 died during the match (exit 3)");
}

TEST(ClassifyOutcomeTest, AServerThatEndedBadlyFailedEvenWithAWholeLog) {
  OutcomeEvidence e = Normal();
  e.server_exit = ProcessExit{false, 0, 6};
  Outcome o = ClassifyOutcome(e);
  EXPECT_EQ(o.outcome, MatchOutcome::kServerFailed);
  EXPECT_THAT(o.detail, HasSubstr("the server ended with signal 6"));
  e.server_exit = ProcessExit{true, 1, 0};
  EXPECT_EQ(ClassifyOutcome(e).detail, "the server ended with exit 1");
  e.server_exit.reset();
  EXPECT_EQ(ClassifyOutcome(e).outcome, MatchOutcome::kServerFailed);
}

TEST(ClassifyOutcomeTest, WithoutAReadableLogTheServerFailedAndTheReasonSaysWhichWay) {
  OutcomeEvidence e = Normal();
  e.summary.reset();
  e.have_game_log = false;
  EXPECT_EQ(ClassifyOutcome(e).detail, "no game log");
  e.have_game_log = true;
  EXPECT_EQ(ClassifyOutcome(e).detail, "unreadable game log");
  e.log_error = "game.rcg line 3: not a show record";
  const Outcome o = ClassifyOutcome(e);
  EXPECT_EQ(o.outcome, MatchOutcome::kServerFailed);
  EXPECT_EQ(o.detail, "game.rcg line 3: not a show record");
}

TEST(ClassifyOutcomeTest, ALogThatStopsBeforeTimeOverIsAServerFailure) {
  OutcomeEvidence e = Normal();
  e.summary->time_over = false;
  e.summary->last_time = 2999;
  const Outcome o = ClassifyOutcome(e);
  EXPECT_EQ(o.outcome, MatchOutcome::kServerFailed);
  EXPECT_EQ(o.detail, "the server stopped at cycle 2999 without time_over");
}

TEST(ClassifyOutcomeTest, FewerThanElevenASideAtKickOffOrAtTheEndIsInvalid) {
  for (auto [start, end] : {std::pair{std::array{10, 11}, std::array{11, 11}},
                            std::pair{std::array{11, 11}, std::array{11, 9}}}) {
    OutcomeEvidence e = Normal();
    e.summary->present_at_start = start;
    e.summary->present_at_end = end;
    const Outcome o = ClassifyOutcome(e);
    EXPECT_EQ(o.outcome, MatchOutcome::kInvalid);
    EXPECT_EQ(o.detail, "players present at kick-off " + std::to_string(start[0]) + "+" +
                            std::to_string(start[1]) + ", at the end " + std::to_string(end[0]) +
                            "+" + std::to_string(end[1]));
  }
}

}  // namespace
}  // namespace kickoff::worker
