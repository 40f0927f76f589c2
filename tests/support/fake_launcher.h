// FakeLauncher: a ProcessLauncher whose processes are scripts, run on a
// FakeClock, for tests of the match runner's phases and outcomes without
// starting a server or a team (ninja's FakeCommandRunner; the real-process
// tests in tests/integration stay beside these).
//
// A script is chosen by the role the runner gives the process ("server",
// "left", "right": the name of its stdout file); each role has a list of
// scripts used in turn, the last one again and again. A fake process:
//   - runs on_start when it is launched (writes the run directory's files:
//     a server's logs/incomplete.rcg, a team's line in the text log);
//   - exits with `exit` once the clock has passed `runs_for` (never without
//     it), running on_exit just before (a server renames its logs);
//   - is killed by SIGKILL, and by SIGTERM unless it ignores it (exit
//     "signal N", on_exit not run);
//   - holds its ports while it runs when it `listens`.
// The clock moves only when the runner sleeps on it, so a match's ten
// minutes pass at once.
#ifndef KICKOFF_TESTS_SUPPORT_FAKE_LAUNCHER_H_
#define KICKOFF_TESTS_SUPPORT_FAKE_LAUNCHER_H_

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/clock.h"
#include "worker/process.h"

namespace kickoff::testing {

class FakeClock : public SteadyClock {
 public:
  time_point Now() override { return time_point(std::chrono::nanoseconds(ns_.load())); }
  void SleepFor(std::chrono::milliseconds d) override;

 private:
  std::atomic<int64_t> ns_{int64_t{3'600} * 1'000'000'000};
};

struct FakeProgram {
  using Hook = std::function<void(const worker::ProcessSpec&)>;
  Hook on_start, on_exit;
  std::optional<std::chrono::milliseconds> runs_for;  // none: until it is signalled
  worker::ProcessExit exit{true, 0, 0, 1.5, 0.25};
  bool listens = true;
  bool ignores_term = false;
  std::set<std::string> executables;
  Status launch_error;  // not ok: Launch fails with it
};

class FakeLauncher : public worker::ProcessLauncher {
 public:
  explicit FakeLauncher(FakeClock& clock) : clock_(clock) {}

  // The scripts of a role, used in turn (the last one for every later launch).
  void Script(const std::string& role, std::vector<FakeProgram> programs);
  Result<std::unique_ptr<worker::Process>> Launch(const worker::ProcessSpec& spec) override;

  // The specs launched so far, in order, and how many processes have not
  // ended (a process destroyed without being stopped counts).
  std::vector<worker::ProcessSpec> launched() const;
  int running() const { return *running_; }

  // The role of a spec: its stdout file's name without ".stdout".
  static std::string RoleOf(const worker::ProcessSpec& spec);
  // The run directory of a spec (where its stdout file is).
  static std::string RunDirOf(const worker::ProcessSpec& spec);

 private:
  FakeClock& clock_;
  mutable std::mutex mu_;
  std::map<std::string, std::vector<FakeProgram>> scripts_;
  std::map<std::string, size_t> used_;
  std::vector<worker::ProcessSpec> launched_;
  std::shared_ptr<std::atomic<int>> running_ = std::make_shared<std::atomic<int>>(0);
  int next_pid_ = 4'000'000;
};

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_FAKE_LAUNCHER_H_
