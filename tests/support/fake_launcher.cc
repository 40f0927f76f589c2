#include "tests/support/fake_launcher.h"

#include <signal.h>

#include <filesystem>
#include <thread>

namespace kickoff::testing {
namespace {

namespace fs = std::filesystem;

class FakeProcess : public worker::Process {
 public:
  FakeProcess(pid_t pid, FakeProgram program, worker::ProcessSpec spec, FakeClock& clock,
              std::shared_ptr<std::atomic<int>> running)
      : pid_(pid),
        program_(std::move(program)),
        spec_(std::move(spec)),
        clock_(clock),
        started_(clock.Now()),
        running_(std::move(running)) {
    ++*running_;
    if (program_.on_start) {
      program_.on_start(spec_);
    }
  }
  // A process destroyed before it ended still counts as running: the
  // runner forgot to stop it.

  pid_t pid() const override { return pid_; }
  std::optional<worker::ProcessExit> Poll() override {
    if (!exit_ && program_.runs_for && clock_.Now() - started_ >= *program_.runs_for) {
      if (program_.on_exit) {
        program_.on_exit(spec_);
      }
      End(program_.exit);
    }
    return exit_;
  }
  bool SignalGroup(int sig) override {
    if (!exit_ && (sig == SIGKILL || (sig == SIGTERM && !program_.ignores_term))) {
      End({false, 0, sig, program_.exit.user_seconds, program_.exit.system_seconds});
    }
    return GroupAlive();
  }
  bool GroupAlive() const override { return !exit_; }
  bool HoldsUdpPorts(const std::vector<int>&) const override { return program_.listens && !exit_; }
  std::set<std::string> Executables() const override {
    return exit_ ? std::set<std::string>{} : program_.executables;
  }
  std::string Scheduling() const override { return exit_ ? "" : "normal"; }

 private:
  void End(const worker::ProcessExit& e) {
    exit_ = e;
    --*running_;
  }

  pid_t pid_;
  FakeProgram program_;
  worker::ProcessSpec spec_;
  FakeClock& clock_;
  SteadyClock::time_point started_;
  std::shared_ptr<std::atomic<int>> running_;
  std::optional<worker::ProcessExit> exit_;
};

}  // namespace

void FakeClock::SleepFor(std::chrono::milliseconds d) {
  ns_ += std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  std::this_thread::yield();
}

void FakeLauncher::Script(const std::string& role, std::vector<FakeProgram> programs) {
  std::lock_guard<std::mutex> lock(mu_);
  scripts_[role] = std::move(programs);
  used_[role] = 0;
}

Result<std::unique_ptr<worker::Process>> FakeLauncher::Launch(const worker::ProcessSpec& spec) {
  std::lock_guard<std::mutex> lock(mu_);
  launched_.push_back(spec);
  const std::string role = RoleOf(spec);
  auto it = scripts_.find(role);
  if (it == scripts_.end() || it->second.empty()) {
    return Status::NotFound("fake launcher: no script for " + role);
  }
  size_t& n = used_[role];
  const FakeProgram& program = it->second[std::min(n, it->second.size() - 1)];
  ++n;
  if (!program.launch_error.ok()) {
    return program.launch_error;
  }
  return std::unique_ptr<worker::Process>(
      new FakeProcess(next_pid_++, program, spec, clock_, running_));
}

std::vector<worker::ProcessSpec> FakeLauncher::launched() const {
  std::lock_guard<std::mutex> lock(mu_);
  return launched_;
}

std::string FakeLauncher::RoleOf(const worker::ProcessSpec& spec) {
  return fs::path(spec.stdout_path).stem().string();
}

std::string FakeLauncher::RunDirOf(const worker::ProcessSpec& spec) {
  return fs::path(spec.stdout_path).parent_path().string();
}

}  // namespace kickoff::testing
