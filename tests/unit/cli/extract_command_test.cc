#include "cli/extract_command.h"

#include <filesystem>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/rcg_builder.h"
#include "tests/support/temp_dir.h"

namespace kickoff::cli {
namespace {

using kickoff::testing::RcgBuilder;
using kickoff::testing::TempDir;
using ::testing::HasSubstr;

// A log with one LEFT pass (5 to 7).
std::string OnePass() {
  RcgBuilder b;
  b.PlayMode("play_on");
  b.Ball(-10, 0);
  b.AtBall(RcgBuilder::L(5));
  b.Show();
  b.Kick(RcgBuilder::L(5));
  b.Ball(-5, 0, 1, 0);
  b.Show();
  b.Ball(0, 0);
  b.AtBall(RcgBuilder::L(7));
  b.Show();
  b.Kick(RcgBuilder::L(7));
  b.Show();
  return b.text();
}

TEST(ExtractCommandTest, PrintsSamplesPerLogAndATotal) {
  TempDir dir;
  ExtractFlags f;
  f.logs = {dir.Write("a.rcg", OnePass()), dir.Write("b.rcg", OnePass())};
  f.teams = {"LEFT"};
  f.level = "low";
  f.out = dir.File("out");
  std::ostringstream out, err;
  EXPECT_EQ(RunExtract(f, out, err), 0) << err.str();
  EXPECT_THAT(out.str(), HasSubstr(dir.File("a.rcg") + ": LEFT 1 samples (4 shows, 2 kicks,"));
  EXPECT_THAT(out.str(), HasSubstr("total: 2 of 2 logs, LEFT 2 samples -> " + dir.File("out") + "\n"));
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/a.LEFT.low.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/a.LEFT.mid.csv")));
}

TEST(ExtractCommandTest, BadLogsAreReportedAndTheOthersGoOn) {
  TempDir dir;
  ExtractFlags f;
  f.logs = {dir.File("missing.rcg"), dir.Write("good.rcg", OnePass()), dir.Write("text.rcg", "hello\n")};
  f.teams = {"LEFT"};
  f.out = dir.File("out");
  std::ostringstream out, err;
  EXPECT_EQ(RunExtract(f, out, err), 2);
  EXPECT_THAT(err.str(), HasSubstr("missing.rcg"));
  EXPECT_THAT(err.str(), HasSubstr("text.rcg"));
  EXPECT_THAT(out.str(), HasSubstr("total: 1 of 3 logs, LEFT 1 samples"));
  // All three levels of the good log, nothing of the others.
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.File("out"))) {
    EXPECT_THAT(e.path().filename().string(), ::testing::StartsWith("good.LEFT."));
    ++files;
  }
  EXPECT_EQ(files, 3u);
}

TEST(ExtractCommandTest, TeamNotInTheLogAndBadLevelAreBadInput) {
  TempDir dir;
  ExtractFlags f;
  f.logs = {dir.Write("a.rcg", OnePass())};
  f.teams = {"HELIOS"};
  f.out = dir.File("out");
  std::ostringstream out, err;
  EXPECT_EQ(RunExtract(f, out, err), 2);
  EXPECT_THAT(err.str(), HasSubstr("a.rcg: team HELIOS does not play in this log (left LEFT, right RIGHT)"));
  f.level = "top";
  std::ostringstream out2, err2;
  EXPECT_EQ(RunExtract(f, out2, err2), 2);
  EXPECT_THAT(err2.str(), HasSubstr("--level: \"top\" is not one of low, mid, high, all"));
  EXPECT_EQ(ParseLevels("all")->size(), 3u);
  EXPECT_EQ(ParseLevels("mid")->at(0), FeatureLevel::kMid);
}

}  // namespace
}  // namespace kickoff::cli
