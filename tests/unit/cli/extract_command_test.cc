#include "cli/extract_command.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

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
  EXPECT_THAT(out.str(),
              HasSubstr("total: 2 of 2 logs, LEFT 2 samples -> " + dir.File("out") + "\n"));
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/a.LEFT.low.csv")));
  EXPECT_FALSE(std::filesystem::exists(dir.File("out/a.LEFT.mid.csv")));
}

TEST(ExtractCommandTest, BothSamplingsInOneReadEachInItsOwnShards) {
  TempDir dir;
  ExtractFlags f;
  f.logs = {dir.Write("a.rcg", OnePass())};
  f.teams = {"LEFT"};
  f.level = "low";
  f.sampling = "all";
  f.out = dir.File("out");
  std::ostringstream out, err;
  EXPECT_EQ(RunExtract(f, out, err), 0) << err.str();
  // 5 holds the ball, then 7: the held record before the pass is a possession sample too.
  EXPECT_THAT(out.str(),
              HasSubstr(dir.File("a.rcg") + ": LEFT 1 pass samples, LEFT 1 possession samples ("));
  EXPECT_THAT(out.str(), HasSubstr("; possession: 4 shows, 3 held, 0 labelled with their holder"));
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/a.LEFT.low.csv")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("out/a.LEFT.possession.low.csv")));

  f.sampling = "possession";
  f.out = dir.File("only");
  std::ostringstream out2, err2;
  EXPECT_EQ(RunExtract(f, out2, err2), 0) << err2.str();
  EXPECT_THAT(out2.str(), HasSubstr(": LEFT 1 possession samples (possession: 4 shows"));
  EXPECT_FALSE(std::filesystem::exists(dir.File("only/a.LEFT.low.csv")));

  f.sampling = "every";
  std::ostringstream out3, err3;
  EXPECT_EQ(RunExtract(f, out3, err3), 2);
  EXPECT_EQ(err3.str(),
            "kickoff extract: --sampling: \"every\" is not one of pass, possession, all\n");
}

TEST(ExtractCommandTest, StoredLogsGetAShardEachAndNothingIsReplacedSilently) {
  TempDir dir;
  ExtractFlags f;
  // As the coordinator stores them: DATA/artifacts/TASK/game.rcg(.gz).
  f.logs = {dir.Write("data/artifacts/1/game.rcg", OnePass()),
            dir.Write("data/artifacts/2/game.rcg", OnePass())};
  f.teams = {"LEFT"};
  f.level = "low";
  f.out = dir.File("out");
  std::ostringstream out, err;
  EXPECT_EQ(RunExtract(f, out, err), 0) << err.str();
  for (const char* shard : {"out/task1.LEFT.low.csv", "out/task2.LEFT.low.csv"}) {
    const std::string text = kickoff::testing::ReadFile(dir.File(shard));
    EXPECT_THAT(text, HasSubstr("\n" + std::string(shard).substr(4, 5) + ","))
        << shard;  // the log column
  }
  EXPECT_EQ(ShardLogId("x/artifacts/12/game.rcg.gz"), "task12");
  EXPECT_EQ(ShardLogId("x/artifacts/staging/game.rcg.gz"), "game");
  EXPECT_EQ(ShardLogId("20261214-A_1-vs-B_2.rcg.gz"), "20261214-A_1-vs-B_2");

  // Again into the same directory: refused, the shards untouched.
  const std::string before = kickoff::testing::ReadFile(dir.File("out/task1.LEFT.low.csv"));
  std::ostringstream out2, err2;
  EXPECT_EQ(RunExtract(f, out2, err2), 2);
  EXPECT_THAT(err2.str(), HasSubstr(dir.File("out/task1.LEFT.low.csv") + " exists already"));
  EXPECT_THAT(out2.str(), HasSubstr("total: 0 of 2 logs"));
  EXPECT_EQ(kickoff::testing::ReadFile(dir.File("out/task1.LEFT.low.csv")), before);
  f.force = true;
  std::ostringstream out3, err3;
  EXPECT_EQ(RunExtract(f, out3, err3), 0) << err3.str();

  // Two logs of one name in one run: the second is refused even with --force.
  f.logs = {dir.Write("a/x.rcg", OnePass()), dir.Write("b/x.rcg", OnePass())};
  std::ostringstream out4, err4;
  EXPECT_EQ(RunExtract(f, out4, err4), 2);
  EXPECT_THAT(err4.str(),
              HasSubstr(dir.File("b/x.rcg") + ": its shards would be named x, as those of " +
                        dir.File("a/x.rcg")));
  EXPECT_THAT(out4.str(), HasSubstr("total: 1 of 2 logs"));
}

TEST(ExtractCommandTest, BadLogsAreReportedAndTheOthersGoOn) {
  TempDir dir;
  ExtractFlags f;
  f.logs = {dir.File("missing.rcg"), dir.Write("good.rcg", OnePass()),
            dir.Write("text.rcg", "hello\n")};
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
  EXPECT_THAT(err.str(),
              HasSubstr("a.rcg: team HELIOS does not play in this log (left LEFT, right RIGHT)"));
  f.level = "top";
  std::ostringstream out2, err2;
  EXPECT_EQ(RunExtract(f, out2, err2), 2);
  EXPECT_THAT(err2.str(), HasSubstr("--level: \"top\" is not one of low, mid, high, all"));
  EXPECT_EQ(ParseLevels("all")->size(), 3u);
  EXPECT_EQ(ParseLevels("mid")->at(0), FeatureLevel::kMid);
}

}  // namespace
}  // namespace kickoff::cli
