// Failpoints: named steps of an operation where a test makes the process
// crash, fail with an I/O error or stall, to check what a crash or a fault
// between two steps leaves behind (tests/fault/crash_matrix_test.cc).
//
//   KICKOFF_FAILPOINT("kickoffd.complete.committed");
//
// in a function that returns Status or Result<T>: when the failpoint is armed
// with "error" it returns Status::IoError naming it. KICKOFF_FAILPOINT_VOID is
// the same in a function that returns nothing (an armed "error" returns from
// it), and KICKOFF_FAILPOINT_HIT ignores an "error". A name starts with the program it is in
// ("kickoffd." or "worker."), so that a test knows which process to restart; the crash matrix finds
// every name in the sources, so a new failpoint is covered without editing a test.
//
// Armable in builds with KICKOFF_FAILPOINTS (CMake option, on with the
// tests); in others nothing arms them and each is a branch never taken. Armed
// through the environment when the program starts:
//
//   KICKOFF_FAILPOINTS="NAME=ACTION[@N][,NAME=ACTION[@N]...]"
//
// ACTION is crash (SIGKILL to the process itself, after one line on stderr),
// error (an I/O error, once), or stall:MS (sleeps MS milliseconds, once); @N
// fires at the N-th hit of NAME (default 1). A malformed value ends the
// program at start (exit 2), since a test that meant to inject a fault must
// not run without it. Tests in the same process arm and disarm with Arm() and
// DisarmAll(). Thread-safe.
#ifndef KICKOFF_CORE_FAILPOINT_H_
#define KICKOFF_CORE_FAILPOINT_H_

#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/status.h"

namespace kickoff::failpoint {

enum class Action { kCrash, kError, kStall };

struct Arming {
  Action action = Action::kCrash;
  int64_t nth = 1;       // fires at this hit
  int64_t stall_ms = 0;  // for kStall
};

// Whether this build can arm failpoints.
bool Armable();

// Parses the KICKOFF_FAILPOINTS syntax above into (name, arming) pairs;
// InvalidArgument naming the bad entry.
Result<std::vector<std::pair<std::string, Arming>>> ParseSpec(std::string_view spec);

// Arms `name` (replacing an earlier arming of it); FailedPrecondition in a
// build that cannot. DisarmAll disarms every failpoint and forgets the hits.
Status Arm(const std::string& name, Arming arming);
void DisarmAll();
// How often `name` was reached while any failpoint was armed.
int64_t Hits(const std::string& name);

// Set while any failpoint is armed: until then a failpoint costs one relaxed
// load.
extern std::atomic<bool> g_armed;
inline bool AnyArmed() { return g_armed.load(std::memory_order_relaxed); }

// The failpoint `name` is reached: Ok unless it fires with "error" (crash
// does not return; stall returns Ok after its sleep).
Status Hit(const char* name);

}  // namespace kickoff::failpoint

#define KICKOFF_FAILPOINT(name)                                 \
  do {                                                          \
    if (::kickoff::failpoint::AnyArmed()) {                     \
      KICKOFF_RETURN_IF_ERROR(::kickoff::failpoint::Hit(name)); \
    }                                                           \
  } while (false)
#define KICKOFF_FAILPOINT_VOID(name)                                                 \
  do {                                                                               \
    if (::kickoff::failpoint::AnyArmed() && !::kickoff::failpoint::Hit(name).ok()) { \
      return;                                                                        \
    }                                                                                \
  } while (false)

// Where an error has no way out (a step that cannot fail): crash and stall
// only, an armed "error" is ignored.
#define KICKOFF_FAILPOINT_HIT(name)          \
  do {                                       \
    if (::kickoff::failpoint::AnyArmed()) {  \
      (void)::kickoff::failpoint::Hit(name); \
    }                                        \
  } while (false)

#endif  // KICKOFF_CORE_FAILPOINT_H_
