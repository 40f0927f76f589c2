// The clocks of kickoff.
//
// NowMs(): the wall clock, in milliseconds since the Unix epoch: what every
// stored timestamp, lease expiry and result timing is measured in.
//
// SteadyClock: the monotonic clock that deadlines and waits are measured on,
// as an interface, so that a test can run a match's hour in no time
// (tests/support/fake_launcher.h has a fake that moves when it is slept on).
#ifndef KICKOFF_CORE_CLOCK_H_
#define KICKOFF_CORE_CLOCK_H_

#include <chrono>
#include <cstdint>
#include <thread>

namespace kickoff {

inline int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class SteadyClock {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  virtual ~SteadyClock() = default;
  virtual time_point Now() = 0;
  virtual void SleepFor(std::chrono::milliseconds d) = 0;

  // std::chrono::steady_clock, and std::this_thread::sleep_for.
  static SteadyClock& Real() {
    struct RealClock : SteadyClock {
      time_point Now() override { return std::chrono::steady_clock::now(); }
      void SleepFor(std::chrono::milliseconds d) override { std::this_thread::sleep_for(d); }
    };
    static RealClock clock;
    return clock;
  }
};

}  // namespace kickoff

#endif  // KICKOFF_CORE_CLOCK_H_
