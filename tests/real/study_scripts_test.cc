// The real-stack studies of issue 38 as a user runs them (ctest label `real`):
// scripts/study/features-in-agent.sh on one short fullstate match (the
// features the Cyrus2DBase variant's players compute must be the log's on
// every joined row), and scripts/study/table3-real.sh on a shortened schedule
// through its own kickoffd and worker to a Table 3 with both variants, run a
// second time on the same data directory (it resumes, playing nothing) and
// once with other sizes (refused). Skips, saying why, when the prefix is
// unset.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "tests/support/real_stack.h"
#include "tests/support/subprocess.h"
#include "tests/support/temp_dir.h"

namespace kickoff::testing {
namespace {

using namespace std::chrono_literals;
using ::testing::HasSubstr;

std::map<std::string, std::string> Env() {
  return {{"KICKOFF_BIN", BinaryPath("kickoff").substr(0, BinaryPath("kickoff").rfind('/'))},
          {"KICKOFF_RCSS_PREFIX", RealPrefix()}};
}

class StudyScriptsTest : public CyrusVariantTest {
 protected:
  TempDir dir_;
};

TEST_F(StudyScriptsTest, InFullstateTheAgentsFeaturesAreTheLogsOnEveryJoinedRow) {
  const CommandOutput r = RunCommand({SourcePath("scripts/study/features-in-agent.sh"), "--view",
                                      "fullstate", "--half-time", "20", "--data", dir_.File("f")},
                                     Env(), 600s);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      r.out, m, std::regex(R"(fullstate: \d+ dumped rows \(11 players\), (\d+) joined)")))
      << r.out;
  EXPECT_GE(std::stoll(m[1]), 100) << r.out;
  EXPECT_THAT(r.out, HasSubstr("player positions"));
  EXPECT_THAT(r.out, HasSubstr("free angles"));
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex(R"(in one view only: (\d+) of (\d+))")))
      << r.out;
  EXPECT_EQ(m[1], "0") << r.out;
  std::printf("%s", r.out.c_str());
}

TEST_F(StudyScriptsTest, TheExperimentOnAShortScheduleEndsInTable3AndResumes) {
  const std::string data = dir_.File("study");
  const std::vector<std::string> argv = {SourcePath("scripts/study/table3-real.sh"),
                                         "--phase1",
                                         "4",
                                         "--phase2-max",
                                         "8",
                                         "--half-time",
                                         "30",
                                         "--data",
                                         data};
  const CommandOutput r = RunCommand(argv, Env(), 900s);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  // Phase 1 trained a model per opponent; phase 2 played both variants.
  EXPECT_THAT(r.out, HasSubstr("HeliosBase"));
  EXPECT_THAT(r.out, HasSubstr("Cyrus2DBase"));
  EXPECT_THAT(r.out, HasSubstr("Table 3: cyrus2018-real (candidate) against cyrus2017-real "
                               "(baseline); batch 1 (real-experiment-2018) after training"));
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex(R"(HeliosBase +\S+ – \S+ \(n=2\) +\S+ – \S+ \(n=2\))")))
      << r.out;
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex(R"(Cyrus2DBase +\S+ – \S+ \(n=2\) +\S+ – \S+ \(n=2\))")))
      << r.out;
  EXPECT_THAT(r.out, HasSubstr("The paper's Table 3"));
  EXPECT_THAT(r.out, HasSubstr("common_opponents"));
  // A high-level possession model of each opponent, and the test's own
  // matches only (phase 1 is outside it).
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex(R"(HeliosBase +possession +\d+ .* 0\.\d+ / 0\.\d+)")))
      << r.out;
  EXPECT_TRUE(
      std::regex_search(r.out, std::regex(R"(Cyrus2DBase +possession +\d+ .* 0\.\d+ / 0\.\d+)")))
      << r.out;
  EXPECT_THAT(r.out, HasSubstr("8 in units, 8 played of 8 planned"));

  // Again on the same directory: the study is there, nothing is played again.
  const CommandOutput again = RunCommand(argv, Env(), 300s);
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_THAT(again.err, HasSubstr("resuming batch 1"));
  EXPECT_THAT(again.out, HasSubstr("Table 3: cyrus2018-real"));

  // Other sizes on the same directory are refused, saying why.
  std::vector<std::string> other = argv;
  other[2] = "6";
  const CommandOutput refused = RunCommand(other, Env(), 60s);
  EXPECT_EQ(refused.code, 2);
  EXPECT_THAT(refused.err, HasSubstr("holds a study of other sizes"));
}

}  // namespace
}  // namespace kickoff::testing
