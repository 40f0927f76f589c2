#include "analysis/rcl_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "tests/support/temp_dir.h"

namespace kickoff::analysis {
namespace {

using kickoff::testing::SourcePath;
using ::testing::HasSubstr;

struct Recorder : RclHandler {
  struct Recv {
    int time, stoppage;
    std::string team;
    int unum;
    bool coach;
    std::string message;
  };
  std::vector<Recv> recvs;
  std::vector<std::string> referee;
  std::vector<std::pair<int64_t, std::string>> damage;
  int kicks = 0;
  void OnRecv(const RclRecv& r) override {
    recvs.push_back(
        {r.time, r.stoppage, std::string(r.team), r.unum, r.coach, std::string(r.message)});
    for (const auto& c : ParseRclCommands(r.message)) {
      kicks += c.name == "kick" ? 1 : 0;
    }
  }
  void OnReferee(int, int, std::string_view m) override { referee.emplace_back(m); }
  void OnDamage(int64_t line, std::string_view what) override {
    damage.emplace_back(line, std::string(what));
  }
};

TEST(RclReaderTest, SendersRefereeAndDamage) {
  Recorder r;
  ASSERT_TRUE(ReadRcl(SourcePath("tests/fixtures/rcg/small.rcl"), r).ok());
  ASSERT_EQ(r.recvs.size(), 5u);
  EXPECT_EQ(r.recvs[0].team, "HELIOS_base");  // split at the last '_'
  EXPECT_EQ(r.recvs[0].unum, 1);
  EXPECT_EQ(r.recvs[0].stoppage, 23);
  EXPECT_TRUE(r.recvs[1].coach);
  EXPECT_EQ(r.recvs[1].team, "HELIOS_base");
  EXPECT_TRUE(r.recvs[2].coach);
  EXPECT_EQ(r.recvs[2].team, "");
  EXPECT_EQ(r.recvs[3].time, 90);
  EXPECT_EQ(r.recvs[3].unum, 10);
  EXPECT_EQ(r.referee, (std::vector<std::string>{"kick_off_l", "goal_l_1"}));
  ASSERT_EQ(r.damage.size(), 1u);
  EXPECT_EQ(r.damage[0].first, 6);
  EXPECT_EQ(r.kicks, 1);
  Recorder strict;
  Status s = ReadRcl(SourcePath("tests/fixtures/rcg/small.rcl"), strict, {.strict = true});
  EXPECT_EQ(s.code(), StatusCode::kCorruption);
  EXPECT_THAT(s.message(), HasSubstr("small.rcl:6: expected 'TIME,STOPPAGE<TAB>...'"));
}

TEST(RclReaderTest, CommandsWithArguments) {
  auto cmds = ParseRclCommands("(kick 100 0.744628)(turn_neck -45)(say \"a (b)\")(done)");
  ASSERT_EQ(cmds.size(), 4u);
  EXPECT_EQ(cmds[0].name, "kick");
  EXPECT_EQ(cmds[0].args, (std::vector<double>{100, 0.744628}));
  EXPECT_EQ(cmds[1].args, (std::vector<double>{-45}));
  EXPECT_EQ(cmds[2].name, "say");
  EXPECT_TRUE(cmds[2].args.empty());
  EXPECT_EQ(cmds[3].name, "done");
}

TEST(RclReaderTest, RealTextLogOfRcssserver19) {
  std::string path = kickoff::testing::SharedData("20261214023140-LEFT_1-vs-RIGHT_4.rcl.gz");
  if (!std::filesystem::exists(path)) {
    GTEST_SKIP() << "no real logs at " << path;
  }
  Recorder r;
  Status s = ReadRcl(path, r, {.strict = true});
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(r.referee.size(), 118u);
  EXPECT_EQ(r.referee.front(), "kick_off_l");
  ASSERT_FALSE(r.recvs.empty());
  EXPECT_EQ(r.recvs[0].message, "(init LEFT (version 18) (goalie))");
  int coach = 0;
  for (const auto& x : r.recvs) {
    coach += x.coach ? 1 : 0;
  }
  EXPECT_EQ(coach, 13906);
  // Kick attempts in the text log are at least the 1321 successful kicks of the game log.
  EXPECT_GE(r.kicks, 1321);
}

}  // namespace
}  // namespace kickoff::analysis
