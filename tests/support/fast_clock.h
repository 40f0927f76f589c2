// FastClock: a steady clock that runs `speed` times faster than the real
// one, for tests of a worker's several threads at once (its loop, its
// heartbeats, its tasks' deliveries): they all sleep and measure on one
// timeline, as on the real clock, only that a 200 ms backoff takes 8 ms at
// speed 25. FakeClock (fake_launcher.h), which moves only when it is slept
// on, is for one thread at a time: with several, a loop that sleeps while
// another thread works would carry the time past every deadline.
// Thread-safe.
#ifndef KICKOFF_TESTS_SUPPORT_FAST_CLOCK_H_
#define KICKOFF_TESTS_SUPPORT_FAST_CLOCK_H_

#include <chrono>
#include <thread>

#include "core/clock.h"

namespace kickoff::testing {

class FastClock : public SteadyClock {
 public:
  explicit FastClock(int speed) : speed_(speed) {}
  time_point Now() override {
    return origin_ + (std::chrono::steady_clock::now() - origin_) * speed_;
  }
  void SleepFor(std::chrono::milliseconds d) override {
    std::this_thread::sleep_for(std::chrono::duration_cast<std::chrono::microseconds>(d) / speed_);
  }

 private:
  const int speed_;
  const time_point origin_ = std::chrono::steady_clock::now();
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_FAST_CLOCK_H_
