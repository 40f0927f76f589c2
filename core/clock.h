// The wall clock, in milliseconds since the Unix epoch: what every stored
// timestamp, lease expiry and result timing of kickoff is measured in.
#ifndef KICKOFF_CORE_CLOCK_H_
#define KICKOFF_CORE_CLOCK_H_

#include <chrono>
#include <cstdint>

namespace kickoff {

inline int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

}  // namespace kickoff

#endif  // KICKOFF_CORE_CLOCK_H_
