#include "cli/train_command.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "analysis/dataset_writer.h"
#include "tests/support/rcg_builder.h"
#include "tests/support/temp_dir.h"

namespace kickoff::cli {
namespace {

using kickoff::testing::RcgBuilder;
using kickoff::testing::TempDir;
using ::testing::HasSubstr;

// A log of LEFT passing around the same ring of team-mates `passes` times.
std::string Ring(int passes, int shift) {
  RcgBuilder b;
  b.PlayMode("play_on");
  b.Ball(-10, 0);
  int from = 2 + shift % 9;
  b.AtBall(RcgBuilder::L(from));
  b.Show();
  for (int i = 0; i < passes; ++i) {
    const int to = 2 + (from - 2 + 3) % 9;
    b.Kick(RcgBuilder::L(from));
    b.Ball(b.player(RcgBuilder::L(to)).x - 2, b.player(RcgBuilder::L(to)).y, 1, 0);
    b.Show();
    b.AtBall(RcgBuilder::L(to));
    b.Show();
    from = to;
  }
  b.Kick(RcgBuilder::L(from));
  b.Show();
  return b.text();
}

TEST(TrainCommandTest, TrainsAndPrintsTopOneAndTopTwo) {
  TempDir dir;
  analysis::ExtractOptions o;
  o.out_dir = dir.File("shards");
  o.teams = {"LEFT"};
  o.levels = {FeatureLevel::kLow};
  for (int m = 0; m < 5; ++m) {
    ASSERT_TRUE(
        analysis::ExtractLog(dir.Write("m" + std::to_string(m) + ".rcg", Ring(30, m)), o).ok());
  }
  TrainFlags f;
  f.team = "LEFT";
  f.level = "low";
  f.data = dir.File("shards");
  f.out = dir.File("models");
  f.hidden = {16};
  f.epochs = 5;
  std::ostringstream out, err;
  ASSERT_EQ(RunTrain(f, out, err), 0) << err.str();
  EXPECT_THAT(out.str(), HasSubstr("low epoch 1/5: train loss "));
  EXPECT_THAT(out.str(), HasSubstr("low: 150 samples from 5 matches (train "));
  EXPECT_THAT(out.str(),
              ::testing::ContainsRegex(
                  "\ntop-1: [01]\\.[0-9]{3}\ntop-2: [01]\\.[0-9]{3}\nbaselines \\(test\\)"));
  EXPECT_TRUE(std::filesystem::exists(dir.File("models/LEFT.low.model")));
  EXPECT_TRUE(std::filesystem::exists(dir.File("models/LEFT.low.metrics.json")));
}

TEST(TrainCommandTest, MissingShardsAndBadFlagsAreBadInput) {
  TempDir dir;
  TrainFlags f;
  f.team = "LEFT";
  f.level = "high";
  f.data = dir.path();
  f.out = dir.File("models");
  std::ostringstream out, err;
  EXPECT_EQ(RunTrain(f, out, err), 2);
  EXPECT_THAT(
      err.str(),
      HasSubstr(": no pass shards of LEFT at level high (files *.LEFT.high.csv or .csv.gz)"));
  f.epochs = 0;
  std::ostringstream out2, err2;
  EXPECT_EQ(RunTrain(f, out2, err2), 2);
  EXPECT_THAT(err2.str(), HasSubstr("must be positive"));
  // Two matches cannot be split by match.
  analysis::ExtractOptions o;
  o.out_dir = dir.File("two");
  o.levels = {FeatureLevel::kHigh};
  for (int m = 0; m < 2; ++m) {
    ASSERT_TRUE(
        analysis::ExtractLog(dir.Write("m" + std::to_string(m) + ".rcg", Ring(5, m)), o).ok());
  }
  f.epochs = 3;
  f.data = dir.File("two");
  std::ostringstream out3, err3;
  EXPECT_EQ(RunTrain(f, out3, err3), 2);
  EXPECT_THAT(err3.str(), HasSubstr("only 2 matches: a split by match needs at least 3"));
}

}  // namespace
}  // namespace kickoff::cli
