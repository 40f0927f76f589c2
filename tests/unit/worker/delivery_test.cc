// The delivery's waits on the worker's clock: a completion tried again with
// its backoff, given up after retry_for, a wait cut short by a
// cancellation, the artifact root asked for while kickoffd is away. One
// thread and FakeClock, so each wait is exact and takes no real time; the
// same deliveries inside the worker's loop are worker_loop_test.cc's.
#include "worker/delivery.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/artifact_root.h"
#include "tests/support/fake_coordinator.h"
#include "tests/support/fake_launcher.h"
#include "tests/support/temp_dir.h"

namespace kickoff::worker {
namespace {

using kickoff::testing::FakeClock;
using kickoff::testing::FakeCoordinator;
using kickoff::testing::TempDir;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

// A FakeClock that cancels the task at its n-th sleep, as the heartbeat
// thread would while the delivery waits.
class CancellingClock : public FakeClock {
 public:
  CancellingClock(std::atomic<bool>& cancel, int at) : cancel_(cancel), at_(at) {}
  void SleepFor(std::chrono::milliseconds d) override {
    FakeClock::SleepFor(d);
    if (++sleeps_ == at_) {
      cancel_ = true;
    }
  }

 private:
  std::atomic<bool>& cancel_;
  const int at_;
  int sleeps_ = 0;
};

class DeliveryTest : public ::testing::Test {
 protected:
  DeliveryTest() {
    options_.name = "w1";
    options_.work_dir = dir_.File("work");
    options_.retry_for = 60s;
    options_.clock = &clock_;
    task_.id = 5;
    task_.batch = 1;
    task_.attempt_id = "attempt-5";
  }
  // The time the deliveries waited, on the fake clock.
  std::chrono::milliseconds Waited() {
    return std::chrono::duration_cast<std::chrono::milliseconds>(options_.clock->Now() - start_);
  }
  const msg::Completion done_{"attempt-5", true, "", {}, std::nullopt, {}};

  TempDir dir_;
  FakeCoordinator fake_;
  std::unique_ptr<client::CoordinatorApi> api_ = fake_.Factory()();
  FakeClock clock_;
  WorkerOptions options_;
  RunningTask task_;
  SteadyClock::time_point start_ = clock_.Now();
};

TEST_F(DeliveryTest, ACompletionIsTriedAgainAfter200Then400Then800Ms) {
  fake_.FailNext("complete", 3, Status::Unavailable("connection refused"));
  SendCompletion(*api_, options_, task_, done_);
  EXPECT_EQ(fake_.Calls("complete"), 4);
  EXPECT_EQ(fake_.Completions().size(), 1u);
  EXPECT_EQ(Waited(), 1400ms);
}

TEST_F(DeliveryTest, ACompletionIsGivenUpWhenRetryForHasPassed) {
  fake_.FailNext("complete", 1000, Status::Unavailable("connection refused"));
  SendCompletion(*api_, options_, task_, done_);
  // Tries at 0, 0.2, 0.6, 1.4, 3, 6.2 s, then every 5 s up to 56.2 s: 16.
  EXPECT_EQ(fake_.Calls("complete"), 16);
  EXPECT_TRUE(fake_.Completions().empty());
  EXPECT_EQ(Waited(), 60s);
}

TEST_F(DeliveryTest, ACancellationEndsTheWaitWithinOneStep) {
  CancellingClock cancelling(task_.cancel, 3);  // cancelled 150 ms into the first wait
  options_.clock = &cancelling;
  start_ = cancelling.Now();
  fake_.FailNext("complete", 1000, Status::Unavailable("connection refused"));
  SendCompletion(*api_, options_, task_, done_);
  EXPECT_EQ(fake_.Calls("complete"), 1);
  EXPECT_EQ(Waited(), 150ms);
}

TEST_F(DeliveryTest, TheArtifactRootIsAskedForEvery500MsForAsLongAsAllowed) {
  const std::string root = dir_.File("root");
  fake_.SetArtifactRoot(artifact_root::OpenOrCreate(root).value());
  fake_.FailNext("health", 1000, Status::Unavailable("down"));
  Status s = CheckArtifactRoot(*api_, root, 10s, clock_);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable);
  EXPECT_THAT(s.message(), HasSubstr("asking kickoffd for its artifact root"));
  EXPECT_EQ(fake_.Calls("health"), 21);  // at 0, 0.5, ..., 10 s
  EXPECT_EQ(Waited(), 10s);
}

}  // namespace
}  // namespace kickoff::worker
