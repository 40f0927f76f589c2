// PosixLauncher on Boost.Process v2: the holder (kickoff-hold) is started by
// v2's default_launcher (fork + execve, descriptor sweep), with the rest of
// the contract of worker/process.h as a child initialiser (ChildSetup); the
// exit is waited for on Asio (a pidfd). What v2 in Boost 1.81 does not do,
// and what is done here instead (README, "Processes"):
//   - it always executes what it starts, so the holder is its own program;
//   - its wait (waitpid) drops the resource usage, so the holder reports the
//     tree's CPU time over a pipe;
//   - when a child initialiser fails, its child calls exit(), which runs the
//     worker's atexit handlers and static destructors in the forked copy of a
//     multi-threaded program: ChildSetup::on_exec_error ends it with _exit;
//   - that child is then never waited for: Launch waits for it;
//   - it looks for an on_exec_error initialiser by another signature than
//     the one it calls (ChildSetup declares both);
//   - its descriptor sweep closes only descriptors above the highest one it
//     keeps (close_handles.ipp compares each with itself, not the next), so
//     ChildSetup sweeps them itself.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <boost/process/v2/posix/default_launcher.hpp>
#include <boost/process/v2/process.hpp>
#include <boost/process/v2/stdio.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <utility>

#include "worker/process.h"

extern char** environ;

namespace kickoff::worker {
namespace {

namespace asio = boost::asio;
namespace bp = boost::process::v2;
using V2Process = bp::basic_process<asio::io_context::executor_type>;

// The stages a start can fail at, written to the report pipe with errno by
// the child (ChildSetup) or by the holder (hold_main.cc: 3 and 5).
enum Stage : int { kRedirect = 1, kChdir = 2, kExec = 3, kCpus = 4, kFork = 5 };

Status StartFailure(int stage, int err, const std::string& exe) {
  const char* what = stage == kRedirect ? "redirecting output of"
                     : stage == kChdir  ? "entering the working directory of"
                     : stage == kCpus   ? "binding to its CPUs"
                     : stage == kFork   ? "forking"
                                        : "executing";
  return Status::InvalidArgument(std::string(what) + " " + exe + ": " + std::strerror(err));
}

// A descriptor closed when it goes out of scope.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept {
    reset(o.release());
    return *this;
  }
  ~Fd() { reset(); }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }
  void reset(int fd = -1) {
    if (fd_ >= 0) {
      ::close(fd_);
    }
    fd_ = fd;
  }

 private:
  int fd_ = -1;
};

struct Pipe {
  Fd read, write;
};

Result<Pipe> MakePipe() {
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) {
    return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  }
  return Pipe{Fd(p[0]), Fd(p[1])};
}

// Everything the child needs, prepared before fork: after it, only
// async-signal-safe calls.
struct ChildPlan {
  std::string holder;
  std::vector<std::string> env_strings;
  std::vector<char*> envp;
  cpu_set_t cpus;
  pid_t parent = 0;
};

std::vector<std::string> Environment(const ProcessSpec& spec) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    std::string kv = *e;
    if (spec.env.count(kv.substr(0, kv.find('='))) == 0) {
      env.push_back(std::move(kv));
    }
  }
  for (const auto& [k, v] : spec.env) {
    env.push_back(k + "=" + v);
  }
  return env;
}

Result<std::unique_ptr<ChildPlan>> PlanChild(const ProcessSpec& spec) {
  if (spec.argv.empty()) {
    return Status::InvalidArgument("no program to run");
  }
  if (!spec.cwd.empty() && !std::filesystem::is_directory(spec.cwd)) {
    return Status::NotFound(spec.cwd + ": working directory does not exist");
  }
  auto plan = std::make_unique<ChildPlan>();
  plan->holder = HolderPath();
  if (::access(plan->holder.c_str(), X_OK) != 0) {
    return Status::NotFound(plan->holder +
                            ": the process holder is missing (it is built with kickoff-worker)");
  }
  plan->env_strings = Environment(spec);
  for (auto& e : plan->env_strings) {
    plan->envp.push_back(e.data());
  }
  plan->envp.push_back(nullptr);
  plan->parent = ::getpid();
  CPU_ZERO(&plan->cpus);
  for (int c : spec.cpus) {
    if (c < 0 || c >= CPU_SETSIZE) {
      return Status::InvalidArgument("no CPU " + std::to_string(c));
    }
    CPU_SET(c, &plan->cpus);
  }
  return plan;
}

// The child initialiser (Boost.Process v2): in the child, before execve, the
// holder gets its own group, is killed with the worker, gets default signals,
// no descriptor of the worker but stdio and the two pipes to the holder
// (kept across execve), its directory, CPUs and scheduling policy.
struct ChildSetup {
  const ProcessSpec& spec;
  const ChildPlan& plan;
  int report_fd;
  int usage_fd;

  bp::error_code on_setup(bp::posix::default_launcher& launcher, const bp::filesystem::path&,
                          const char* const*) {
    launcher.env = plan.envp.data();
    launcher.fd_whitelist.push_back(report_fd);
    launcher.fd_whitelist.push_back(usage_fd);
    return {};
  }

  bp::error_code on_exec_setup(bp::posix::default_launcher& launcher, const bp::filesystem::path&,
                               const char* const*) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != plan.parent) {
      ::_exit(127);  // the worker died before prctl took effect
    }
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGCHLD}) {
      ::signal(sig, SIG_DFL);
    }
    if (::fcntl(report_fd, F_SETFD, 0) != 0 || ::fcntl(usage_fd, F_SETFD, 0) != 0) {
      return Fail(kExec);
    }
    // What v2 keeps (stdio, its own error pipe, the two pipes to the
    // holder), nothing else: its sweep leaves gaps.
    CloseAllBut(launcher.fd_whitelist);
    if (!spec.cwd.empty() && ::chdir(spec.cwd.c_str()) != 0) {
      return Fail(kChdir);
    }
    if (!spec.cpus.empty() && ::sched_setaffinity(0, sizeof plan.cpus, &plan.cpus) != 0) {
      return Fail(kCpus);
    }
    if (spec.batch_scheduling) {
      sched_param param{};
      (void)::sched_setscheduler(0, SCHED_BATCH, &param);  // a hint; the provenance says what took
    }
    return {};
  }

  // v2 would go on to exit(): not in a forked copy of the worker.
  void on_exec_error(bp::posix::default_launcher&, const bp::filesystem::path&, const char* const*,
                     const bp::error_code&) {
    ::_exit(127);
  }
  // Never defined nor called: Boost 1.81 looks for an on_exec_error taking
  // these (launcher, ec, executable, argv, ec), then calls the one above.
  void on_exec_error(bp::posix::default_launcher&, const bp::error_code&,
                     const bp::filesystem::path&, const char* const*, const bp::error_code&);

  // Closes every descriptor from 3 on but those in keep (sorted here: no
  // allocation, as after fork it must be).
  static void CloseAllBut(std::vector<int>& keep) {
    const auto close_range = [](unsigned from, unsigned to) {
      ::syscall(SYS_close_range, from, to, 0u);
    };
    std::sort(keep.begin(), keep.end());
    int from = 3;
    for (int fd : keep) {
      if (fd > from) {
        close_range(static_cast<unsigned>(from), static_cast<unsigned>(fd - 1));
      }
      from = std::max(from, fd + 1);
    }
    close_range(static_cast<unsigned>(from), ~0u);
  }

  bp::error_code Fail(int stage) const {
    const int err = errno;
    const int msg[2] = {stage, err};
    (void)!::write(report_fd, msg, sizeof msg);
    errno = err;
    return bp::error_code(err, bp::system_category());
  }
};

// Reads the report pipe to its end: {stage, errno} when the start failed.
std::optional<std::pair<int, int>> ReadReport(int fd) {
  int msg[2] = {0, 0};
  ssize_t n;
  do {
    n = ::read(fd, msg, sizeof msg);
  } while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(sizeof msg)) {
    return std::make_pair(msg[0], msg[1]);
  }
  return std::nullopt;
}

double Seconds(int64_t micros) { return static_cast<double>(micros) / 1e6; }

class PosixProcess : public Process {
 public:
  PosixProcess(std::unique_ptr<asio::io_context> io, V2Process process, Fd usage)
      : io_(std::move(io)), process_(std::move(process)), usage_(std::move(usage)) {
    pid_ = process_.id();
    // The handler gets the exit code v2 makes of the status (a code or a
    // signal number, alike); the status itself is kept by the process.
    process_.async_wait([this](bp::error_code ec, int) {
      waited_ = true;
      status_ = ec ? -1 : process_.native_exit_code();
    });
  }
  ~PosixProcess() override {
    if (!waited_) {
      ::kill(-pid_, SIGKILL);  // then process_ kills the holder and waits for it
    }
  }
  pid_t pid() const override { return pid_; }

  // Blocks until the holder has exited.
  ProcessExit Wait() {
    io_->run();
    return *Poll();
  }

  std::optional<ProcessExit> Poll() override {
    if (exit_) {
      return exit_;
    }
    io_->poll();
    DrainUsage();
    if (!waited_) {
      return std::nullopt;
    }
    ProcessExit e;
    e.exited = status_ >= 0 && WIFEXITED(status_);
    e.code = e.exited ? WEXITSTATUS(status_) : 0;
    e.signal = status_ >= 0 && WIFSIGNALED(status_) ? WTERMSIG(status_) : 0;
    e.user_seconds = Seconds(usage_us_[0]);
    e.system_seconds = Seconds(usage_us_[1]);
    exit_ = e;
    return exit_;
  }
  bool SignalGroup(int sig) override {
    ::kill(-pid_, sig);
    Poll();
    return GroupAlive();
  }
  bool GroupAlive() const override { return ProcessGroupHasMembers(pid_); }
  bool HoldsUdpPorts(const std::vector<int>& ports) const override {
    return GroupHoldsUdpPorts(pid_, ports);
  }
  std::set<std::string> Executables() const override { return GroupExecutables(pid_); }
  std::string Scheduling() const override { return SchedulingPolicy(pid_); }

 private:
  // The holder's latest figure of the tree's CPU time (whole records: each
  // is written at once, and the buffer is a multiple of one).
  void DrainUsage() {
    int64_t buf[2 * 64];
    ssize_t n;
    while ((n = ::read(usage_.get(), buf, sizeof buf)) >= static_cast<ssize_t>(sizeof usage_us_)) {
      const size_t last = static_cast<size_t>(n) / sizeof usage_us_ - 1;
      usage_us_[0] = buf[2 * last];
      usage_us_[1] = buf[2 * last + 1];
    }
  }

  std::unique_ptr<asio::io_context> io_;  // before process_: it outlives it
  V2Process process_;
  Fd usage_;
  pid_t pid_ = -1;
  bool waited_ = false;
  int status_ = 0;
  int64_t usage_us_[2] = {0, 0};
  std::optional<ProcessExit> exit_;
};

struct Stdio {
  Fd in, out, err;
};

Result<Stdio> OpenStdio(const ProcessSpec& spec, const std::string& exe) {
  auto open_output = [](const std::string& path) {
    return Fd(::open(path.empty() ? "/dev/null" : path.c_str(),
                     O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
  };
  Stdio s{Fd(::open("/dev/null", O_RDONLY | O_CLOEXEC)), open_output(spec.stdout_path),
          open_output(spec.stderr_path)};
  if (s.in.get() < 0 || s.out.get() < 0 || s.err.get() < 0) {
    return StartFailure(kRedirect, errno, exe);
  }
  return s;
}

}  // namespace

Result<std::unique_ptr<Process>> PosixLauncher::Launch(const ProcessSpec& spec) {
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<ChildPlan> plan, PlanChild(spec));
  KICKOFF_ASSIGN_OR_RETURN(const std::string exe,
                           ResolveProgram(spec.argv[0], spec.cwd, search_dir_));
  KICKOFF_ASSIGN_OR_RETURN(Stdio stdio, OpenStdio(spec, exe));
  KICKOFF_ASSIGN_OR_RETURN(Pipe report, MakePipe());
  KICKOFF_ASSIGN_OR_RETURN(Pipe usage, MakePipe());
  ::fcntl(usage.read.get(), F_SETFL, O_NONBLOCK);
  std::vector<std::string> args = {std::to_string(report.write.get()),
                                   std::to_string(usage.write.get()), exe};
  args.insert(args.end(), spec.argv.begin(), spec.argv.end());

  auto io = std::make_unique<asio::io_context>();
  bp::posix::default_launcher launcher;
  bp::error_code ec;
  V2Process process = launcher(io->get_executor(), ec, bp::filesystem::path(plan->holder), args,
                               bp::process_stdio{stdio.in.get(), stdio.out.get(), stdio.err.get()},
                               ChildSetup{spec, *plan, report.write.get(), usage.write.get()});
  report.write.reset();
  usage.write.reset();
  if (ec) {
    if (launcher.pid > 0) {
      ::waitpid(launcher.pid, nullptr, 0);  // v2 leaves a child that failed unwaited
    }
    const auto failure = ReadReport(report.read.get());
    if (!failure) {  // v2's own steps: the pipe, fork, or executing the holder
      return Status::ResourceExhausted("starting " + exe + " under " + plan->holder + ": " +
                                       ec.message());
    }
    return StartFailure(failure->first, failure->second, exe);
  }
  // v2 returns once the holder runs: its group was set before, so no signal
  // to the group can miss it.
  auto started =
      std::make_unique<PosixProcess>(std::move(io), std::move(process), std::move(usage.read));
  if (const auto failure = ReadReport(report.read.get())) {  // the holder could not start it
    started->Wait();
    return StartFailure(failure->first, failure->second, exe);
  }
  return std::unique_ptr<Process>(std::move(started));
}

}  // namespace kickoff::worker
