#include "core/failpoint.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>

namespace kickoff::failpoint {
namespace {

using ::testing::HasSubstr;

Status Step(int* reached) {
  KICKOFF_FAILPOINT("test.step");
  ++*reached;
  return Status::Ok();
}

void VoidStep(int* reached) {
  KICKOFF_FAILPOINT_VOID("test.void_step");
  ++*reached;
}

class FailpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!Armable()) {
      GTEST_SKIP() << "failpoints are not armable in this build (-DKICKOFF_FAILPOINTS=OFF)";
    }
  }
  void TearDown() override { DisarmAll(); }
};

TEST(FailpointSpecTest, ParsesEveryActionAndRefusesWhatItCannotRead) {
  auto armed = ParseSpec("a.b=crash,c=error@3,,d=stall:250@2");
  ASSERT_TRUE(armed.ok()) << armed.status().ToString();
  ASSERT_EQ(armed->size(), 3u);
  EXPECT_EQ((*armed)[0].first, "a.b");
  EXPECT_EQ((*armed)[0].second.action, Action::kCrash);
  EXPECT_EQ((*armed)[0].second.nth, 1);
  EXPECT_EQ((*armed)[1].second.action, Action::kError);
  EXPECT_EQ((*armed)[1].second.nth, 3);
  EXPECT_EQ((*armed)[2].second.action, Action::kStall);
  EXPECT_EQ((*armed)[2].second.stall_ms, 250);
  EXPECT_EQ((*armed)[2].second.nth, 2);
  for (const char* bad :
       {"a", "=crash", "a=explode", "a=crash@0", "a=crash@x", "a=stall:", "a=stall:1e3"}) {
    auto r = ParseSpec(bad);
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(r.status().message(), HasSubstr(std::string(bad).substr(0, 1))) << bad;
  }
}

TEST_F(FailpointTest, AnErrorFiresOnceAtItsHitAndReturnsFromTheStep) {
  int reached = 0;
  ASSERT_TRUE(Arm("test.step", {Action::kError, 2, 0}).ok());
  EXPECT_TRUE(Step(&reached).ok());
  const Status second = Step(&reached);
  EXPECT_EQ(second.code(), StatusCode::kIoError);
  EXPECT_THAT(second.message(), HasSubstr("failpoint test.step"));
  EXPECT_TRUE(Step(&reached).ok());
  EXPECT_EQ(reached, 2);  // the step after the failpoint did not run at the second hit
  EXPECT_EQ(Hits("test.step"), 3);
}

TEST_F(FailpointTest, AVoidStepReturnsEarlyAndUnarmedFailpointsCountNothingWhenNoneIsArmed) {
  int reached = 0;
  VoidStep(&reached);
  EXPECT_EQ(Hits("test.void_step"), 0);  // nothing armed: not even counted
  ASSERT_TRUE(Arm("test.void_step", {Action::kError, 1, 0}).ok());
  VoidStep(&reached);
  EXPECT_EQ(reached, 1);
  DisarmAll();
  VoidStep(&reached);
  EXPECT_EQ(reached, 2);
}

TEST_F(FailpointTest, ACrashKillsTheProcessWithSigkillAndSaysWhere) {
  EXPECT_EXIT(
      {
        (void)Arm("test.step", {Action::kCrash, 1, 0});
        int reached = 0;
        (void)Step(&reached);
        std::_Exit(0);
      },
      ::testing::KilledBySignal(SIGKILL), "failpoint test.step: crash");
}

}  // namespace
}  // namespace kickoff::failpoint
