// kickoff results: the text, markdown and CSV tables of a batch's results.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/api_commands.h"

namespace kickoff::cli {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using nlohmann::json;

json TwoMatches() {
  return json::parse(R"({"batch": 3, "matches": [
    {"index": 0, "left": "Cyrus2017", "right": "Helios2017", "state": "done", "outcome": "completed",
     "left_score": 2, "right_score": 1, "duration_ms": 2500, "worker": "slurm-41_0-node7",
     "artifacts": [{"name": "game.rcg.gz"}], "task": 11},
    {"index": 1, "left": "Helios2017", "right": "Cyrus2017", "state": "queued", "attempts": 0,
     "artifacts": [], "task": 12}]})");
}

TEST(ResultsFormatTest, TablesSayWhichWorkerPlayedEachMatch) {
  auto text = FormatResults(TwoMatches(), "text");
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  EXPECT_THAT(*text, HasSubstr("worker"));
  EXPECT_THAT(*text, HasSubstr("slurm-41_0-node7"));
  EXPECT_THAT(*text, HasSubstr("2-1"));
  auto md = FormatResults(TwoMatches(), "md");
  ASSERT_TRUE(md.ok());
  EXPECT_THAT(*md, HasSubstr("| slurm-41_0-node7 |"));
  auto csv = FormatResults(TwoMatches(), "csv");
  ASSERT_TRUE(csv.ok());
  EXPECT_THAT(*csv, HasSubstr(",duration_s,log,worker\n"));
  EXPECT_THAT(*csv, HasSubstr(",slurm-41_0-node7\n"));
  EXPECT_THAT(*csv, Not(HasSubstr(",-\n")));  // a match not played yet has an empty worker
  EXPECT_FALSE(FormatResults(TwoMatches(), "xml").ok());
}

}  // namespace
}  // namespace kickoff::cli
