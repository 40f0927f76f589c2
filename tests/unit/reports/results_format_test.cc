// kickoff results: the text, markdown and CSV tables of a batch's results.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "reports/batch_views.h"

namespace kickoff::reports {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

// A results reply, read as the CLI reads it.
msg::BatchResults Read(const json& j) {
  Result<msg::BatchResults> r = msg::BatchResults::FromJson(j, "results");
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return r.ok() ? *r : msg::BatchResults{};
}

msg::BatchResults TwoMatches() {
  return Read(json::parse(R"({"batch": 3, "matches": [
    {"index": 0, "left": "Cyrus2017", "right": "Helios2017", "state": "done", "outcome": "completed",
     "left_score": 2, "right_score": 1, "duration_ms": 2500, "worker": "slurm-41_0-node7",
     "artifacts": [{"name": "game.rcg.gz"}], "task": 11},
    {"index": 1, "left": "Helios2017", "right": "Cyrus2017", "state": "queued", "attempts": 0,
     "artifacts": [], "task": 12}]})"));
}

TEST(ResultsFormatTest, TablesSayWhichWorkerPlayedEachMatch) {
  const Report report = ResultsReport(TwoMatches());
  const std::string text = Render(report, Format::kText);
  EXPECT_THAT(text, HasSubstr("worker"));
  EXPECT_THAT(text, HasSubstr("slurm-41_0-node7"));
  EXPECT_THAT(text, HasSubstr("2-1"));
  EXPECT_THAT(text, HasSubstr(" artifacts/11/game.rcg.gz "));  // where the coordinator keeps it
  EXPECT_THAT(Render(report, Format::kMarkdown), HasSubstr("| slurm-41_0-node7 |"));
  const std::string csv = Render(report, Format::kCsv);
  EXPECT_THAT(csv, HasSubstr(",duration_s,log,worker,reason\n"));
  EXPECT_THAT(csv, HasSubstr(",slurm-41_0-node7,\n"));  // completed: no reason
  EXPECT_THAT(csv, Not(HasSubstr(",-\n")));  // a match not played yet has an empty worker
  // json: each row whole, as the coordinator sent it.
  const json rows = json::parse(Render(report, Format::kJson));
  ASSERT_TRUE(rows.is_array());
  EXPECT_EQ(rows, json::array({msg::BatchResults::RowJson(TwoMatches().matches[0]),
                               msg::BatchResults::RowJson(TwoMatches().matches[1])}));
}

msg::BatchResults FourEndings() {
  return Read(json::parse(R"({"batch": 1, "matches": [
    {"index": 0, "left": "A", "right": "B", "state": "done", "outcome": "completed",
     "left_score": 1, "right_score": 0, "artifacts": [], "task": 1},
    {"index": 1, "left": "B", "right": "A", "state": "done", "outcome": "invalid",
     "detail": "players present at kick-off 11+11, at the end 10+11", "artifacts": [], "task": 2},
    {"index": 2, "left": "A", "right": "B", "state": "failed", "outcome": "server_failed",
     "detail": "the server exited before it listened (exit 127): rcssserver: error while loading shared libraries: librcssclangparser.so.18\nmore",
     "error": "server_failed: ...", "artifacts": [], "task": 3},
    {"index": 3, "left": "B", "right": "A", "state": "failed", "outcome": "server_failed",
     "detail": "the server exited before it listened (exit 127): rcssserver: error while loading shared libraries: librcssclangparser.so.18",
     "artifacts": [], "task": 4},
    {"index": 4, "left": "A", "right": "B", "state": "failed", "error": "lease expired 3 times",
     "artifacts": [], "task": 5},
    {"index": 5, "left": "B", "right": "A", "state": "queued", "artifacts": [], "task": 6}]})"));
}

TEST(ResultsFormatTest, TheEndOfABatchCountsOutcomesAndGivesEachDistinctReasonOnce) {
  EXPECT_EQ(
      OutcomeSummary(FourEndings()),
      "outcomes: 1 completed, 1 failed, 1 invalid, 2 server_failed\n"
      "  failed (1 match): lease expired 3 times\n"
      "  invalid (1 match): players present at kick-off 11+11, at the end 10+11\n"
      "  server_failed (2 matches): the server exited before it listened (exit 127): rcssserver: "
      "error while loading shared libraries: librcssclangparser.so.18\n");
  EXPECT_EQ(OutcomeSummary(Read(json::parse(R"({"matches": []})"))), "");
}

TEST(ResultsFormatTest, EveryTableHasAShortReasonForMatchesThatDidNotComplete) {
  const Report report = ResultsReport(FourEndings());
  const std::string text = Render(report, Format::kText);
  EXPECT_THAT(text, HasSubstr("reason"));
  EXPECT_THAT(text, HasSubstr("players present at kick-off 11+11, at the end 10+11"));
  EXPECT_THAT(text, HasSubstr("the server exited before it listened (exit 127): rcssserv..."));
  EXPECT_THAT(text, HasSubstr("lease expired 3 times"));
  const std::string csv = Render(report, Format::kCsv);
  EXPECT_THAT(csv, HasSubstr(",\"players present at kick-off 11+11, at the end 10+11\"\n"));
  EXPECT_THAT(csv, Not(HasSubstr("more")));  // the first line only
}

TEST(ResultsFormatTest, AResultsReplyTheCliCannotReadIsNamedByPointer) {
  json bad = json::parse(R"({"matches": [
    {"task": 1, "index": 0, "state": "done", "left": "A", "right": "B", "outcome": "completed",
     "left_score": 2, "right_score": null},
    {"task": "2", "index": 1, "state": "done", "left": "A", "right": "B", "artifacts": 3}]})");
  EXPECT_EQ(msg::BatchResults::FromJson(bad, "the batch's results").status().message(),
            "the batch's results: /matches/0: \"left_score\" and \"right_score\" come together\n"
            "the batch's results: /matches/1/task: must be a positive integer\n"
            "the batch's results: /matches/1/artifacts: must be an array");
}

TEST(ResultsFormatTest, ThePairingTableFitsLongTeamNames) {
  const msg::BatchResults results = Read(json::parse(R"({"matches": [
    {"task": 1, "index": 0, "state": "done", "left": "Cyrus2DBase", "right": "HeliosBaseOpponent",
     "outcome": "completed", "left_score": 2, "right_score": 1},
    {"task": 2, "index": 1, "state": "done", "left": "HeliosBaseOpponent", "right": "Cyrus2DBase",
     "outcome": "completed", "left_score": 0, "right_score": 0}]})"));
  EXPECT_EQ(SummaryTable(results),
            "team          opponent             matches   for - against   W-D-L\n"
            "Cyrus2DBase   HeliosBaseOpponent   2         1.00 - 0.50     1-1-0\n");
}

// Matches after training count in the total while they wait, and are named
// when the batch ended without them.
TEST(ResultsFormatTest, TheProgressLineCountsMatchesAfterTraining) {
  json b = json::parse(R"({"id": 4, "name": "exp", "state": "running",
    "matches": {"total": 2, "done": 2, "failed": 0, "cancelled": 0, "planned": 3,
                "waiting_for_training": 1, "not_played": 0},
    "matches_per_hour": null, "eta_seconds": null,
    "tasks": {"match": {"queued": 0, "leased": 0, "done": 2, "failed": 0, "cancelled": 0},
              "extract": {"queued": 0, "leased": 0, "done": 2, "failed": 0, "cancelled": 0},
              "train": {"queued": 0, "leased": 1, "done": 0, "failed": 0, "cancelled": 0}}})");
  auto line = [](const json& status) {
    Result<msg::BatchStatus> read = msg::BatchStatus::FromJson(status, "status");
    return read.ok() ? ProgressLine(*read) : read.status().message();
  };
  EXPECT_EQ(line(b),
            "exp #4: 2/3 done, 0 failed, 0 running, 1 wait for training, extract 2/2, train 0/1");
  b["state"] = "finished";
  b["matches"]["waiting_for_training"] = 0;
  b["matches"]["not_played"] = 1;
  b["tasks"]["train"]["leased"] = 0;
  b["tasks"]["train"]["failed"] = 1;
  EXPECT_THAT(
      line(b),
      HasSubstr("2/3 done, 0 failed, 0 running, 1 not played (their models were not trained)"));
  b["state"] = "cancelled";
  EXPECT_THAT(line(b), HasSubstr("1 not played (cancelled before training ended)"));
  // A coordinator from before "planned": done/total as it was.
  b["matches"].erase("planned");
  EXPECT_THAT(line(b), HasSubstr("exp #4: 2/2 done"));
  // What the CLI cannot read is named, not guessed at.
  b["matches"]["done"] = "2";
  b["state"] = "paused";
  EXPECT_EQ(line(b),
            "status: /state: must be running, finished or cancelled, not \"paused\"\n"
            "status: /matches/done: must be an integer, not string");
}

// A sequential test on the progress line while it runs, its verdict once
// decided, and the line `status` and `watch` end with.
TEST(ResultsFormatTest, TheProgressLineShowsTheSequentialTest) {
  msg::BatchStatus b;
  b.id = 9;
  b.name = "sprt";
  b.state = "running";
  b.matches.total = b.matches.planned = 60;
  b.matches.done = 10;
  msg::SequentialView v;
  v.test = "head_to_head";
  v.llr = 1.234;
  v.lower = -2.944;
  v.upper = 2.944;
  v.units = 5;
  v.units_planned = 30;
  v.matches_counted = 10;
  v.matches_planned = 60;
  v.elo = {120.4, 30.2, 220.9};
  b.sequential = v;
  EXPECT_EQ(ProgressLine(b),
            "sprt #9: 10/60 done, 0 failed, 0 running, LLR 1.23 [-2.94, 2.94] after 5/30 units, "
            "Elo +120 [+30, +221]");
  EXPECT_EQ(SequentialLine(v),
            "sequential: 10 of 60 matches in 5 of 30 units, LLR 1.23 in [-2.94, 2.94], Elo "
            "+120.4 [+30.2, +220.9]");
  b.state = "finished";
  b.matches.done = 25;
  b.matches.not_needed = 35;
  b.sequential->verdict = "H1";
  b.sequential->decision_llr = 2.96;
  b.sequential->decision_matches = 24;
  EXPECT_EQ(ProgressLine(b),
            "sprt #9: 25/60 done, 0 failed, 0 running, 35 not needed, H1 accepted");
  EXPECT_EQ(SequentialLine(*b.sequential), "H1 accepted after 24 of 60 matches (LLR 2.96 >= 2.94)");
  b.sequential->verdict = "H0";
  b.sequential->decision_llr = -2.95;
  EXPECT_EQ(SequentialLine(*b.sequential),
            "H0 accepted after 24 of 60 matches (LLR -2.95 <= -2.94)");
  b.sequential->verdict = "inconclusive";
  b.sequential->test = "common_opponents";
  b.sequential->goals = {0.25, -0.1, 0.6};
  EXPECT_EQ(SequentialLine(*b.sequential),
            "inconclusive: no decision after 10 of 60 matches in 5 of 30 units, LLR 1.23 in "
            "[-2.94, 2.94], goal difference +0.25 [-0.10, +0.60] per match");
}

}  // namespace
}  // namespace kickoff::reports
