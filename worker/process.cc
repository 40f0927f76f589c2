#include "worker/process.h"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <thread>

extern char** environ;

namespace kickoff::worker {
namespace {

bool IsExecutable(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

double Seconds(const timeval& tv) { return static_cast<double>(tv.tv_sec) + tv.tv_usec / 1e6; }

class PosixProcess : public Process {
 public:
  explicit PosixProcess(pid_t pid) : pid_(pid) {}
  ~PosixProcess() override {
    if (!exit_) {
      ::kill(-pid_, SIGKILL);
      int st;
      ::waitpid(pid_, &st, 0);
    }
  }
  pid_t pid() const override { return pid_; }
  std::optional<ProcessExit> Poll() override {
    if (exit_) {
      return exit_;
    }
    int st = 0;
    rusage ru{};
    pid_t r = ::wait4(pid_, &st, WNOHANG, &ru);
    if (r != pid_) {
      return std::nullopt;
    }
    ProcessExit e;
    e.exited = WIFEXITED(st);
    e.code = e.exited ? WEXITSTATUS(st) : 0;
    e.signal = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
    e.user_seconds = Seconds(ru.ru_utime);
    e.system_seconds = Seconds(ru.ru_stime);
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
  pid_t pid_;
  std::optional<ProcessExit> exit_;
};

}  // namespace

std::string SchedulingPolicy(pid_t pid) {
  switch (::sched_getscheduler(pid)) {
    case SCHED_OTHER:
      return "normal";
    case SCHED_BATCH:
      return "batch";
    case SCHED_IDLE:
      return "idle";
    case SCHED_FIFO:
      return "fifo";
    case SCHED_RR:
      return "rr";
    default:
      return "";
  }
}

std::string ProcessExit::ToString() const {
  if (exited) {
    return "exit " + std::to_string(code);
  }
  return "signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
}

std::string SelfDirectory() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

Result<std::string> ResolveProgram(const std::string& argv0, const std::string& cwd,
                                   const std::string& search_dir) {
  if (argv0.empty()) {
    return Status::InvalidArgument("empty program name");
  }
  if (argv0.find('/') != std::string::npos) {
    std::filesystem::path p(argv0);
    if (p.is_relative() && !cwd.empty()) {
      p = std::filesystem::path(cwd) / p;
    }
    if (!IsExecutable(p.string())) {
      return Status::NotFound(p.string() + ": not an executable file");
    }
    return p.string();
  }
  if (!search_dir.empty() && IsExecutable(search_dir + "/" + argv0)) {
    return search_dir + "/" + argv0;
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  size_t start = 0;
  while (start <= dirs.size()) {
    size_t end = dirs.find(':', start);
    std::string dir =
        dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!dir.empty() && IsExecutable(dir + "/" + argv0)) {
      return dir + "/" + argv0;
    }
    if (end == std::string::npos) {
      break;
    }
    start = end + 1;
  }
  return Status::NotFound(argv0 + ": not found next to the kickoff binaries (" + search_dir +
                          ") or on PATH");
}

namespace {

// Everything the child needs, prepared before fork: after it, only
// async-signal-safe calls.
struct ChildPlan {
  std::string exe;
  std::vector<std::string> env_strings;
  std::vector<char*> argv, envp;
  cpu_set_t cpus;
  pid_t parent = 0;
};

Result<std::unique_ptr<ChildPlan>> PlanChild(const ProcessSpec& spec,
                                             const std::string& search_dir) {
  if (spec.argv.empty()) {
    return Status::InvalidArgument("no program to run");
  }
  if (!spec.cwd.empty() && !std::filesystem::is_directory(spec.cwd)) {
    return Status::NotFound(spec.cwd + ": working directory does not exist");
  }
  auto plan = std::make_unique<ChildPlan>();
  KICKOFF_ASSIGN_OR_RETURN(plan->exe, ResolveProgram(spec.argv[0], spec.cwd, search_dir));
  for (char** e = environ; *e != nullptr; ++e) {
    std::string kv = *e;
    if (spec.env.count(kv.substr(0, kv.find('='))) == 0) {
      plan->env_strings.push_back(std::move(kv));
    }
  }
  for (const auto& [k, v] : spec.env) {
    plan->env_strings.push_back(k + "=" + v);
  }
  for (const auto& a : spec.argv) {
    plan->argv.push_back(const_cast<char*>(a.c_str()));
  }
  plan->argv.push_back(nullptr);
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

// In the child: tells the parent which stage failed, with errno, and ends.
[[noreturn]] void ReportFailure(int report_fd, int stage) {
  int msg[2] = {stage, errno};
  (void)!::write(report_fd, msg, sizeof msg);
  ::_exit(127);
}

// In the child: its own group, killed with the worker, default signals,
// stdin from /dev/null and output to files, no other descriptor of the
// worker, its directory, CPUs and scheduling policy.
void SetUpChild(const ProcessSpec& spec, const ChildPlan& plan, int report_fd) {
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
  const int in = ::open("/dev/null", O_RDONLY);
  const int out = ::open(spec.stdout_path.empty() ? "/dev/null" : spec.stdout_path.c_str(),
                         O_WRONLY | O_CREAT | O_APPEND, 0644);
  const int err = ::open(spec.stderr_path.empty() ? "/dev/null" : spec.stderr_path.c_str(),
                         O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (in < 0 || out < 0 || err < 0 || ::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 ||
      ::dup2(err, 2) < 0) {
    ReportFailure(report_fd, 1);
  }
  // No descriptor of the worker (sockets, the database, other matches'
  // files) reaches the match; the report pipe is close-on-exec.
  if (report_fd > 3) {
    ::syscall(SYS_close_range, 3u, static_cast<unsigned>(report_fd - 1), 0u);
  }
  if (::syscall(SYS_close_range, static_cast<unsigned>(report_fd + 1), ~0u, 0u) != 0) {
    for (int fd = 3; fd < 65536; ++fd) {  // kernels before 5.9
      if (fd != report_fd) {
        ::close(fd);
      }
    }
  }
  if (!spec.cwd.empty() && ::chdir(spec.cwd.c_str()) != 0) {
    ReportFailure(report_fd, 2);
  }
  if (!spec.cpus.empty() && ::sched_setaffinity(0, sizeof plan.cpus, &plan.cpus) != 0) {
    ReportFailure(report_fd, 4);
  }
  if (spec.batch_scheduling) {
    sched_param param{};
    (void)::sched_setscheduler(0, SCHED_BATCH, &param);  // a hint; the provenance says what took
  }
}

// In the child: it stays as the holder of the command's whole tree, a
// sub-reaper, so that what the command leaves behind (a start script's
// players in the background) is re-parented to it and waited for here. Its
// exit, seen by the worker, then carries the CPU time of every process of
// the tree, and the command's own exit status.
[[noreturn]] void HoldCommand(const ChildPlan& plan, int report_fd) {
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);
  const pid_t command = ::fork();
  if (command < 0) {
    ReportFailure(report_fd, 5);
  }
  if (command == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // the holder gone: gone too
    ::execve(plan.exe.c_str(), plan.argv.data(), plan.envp.data());
    ReportFailure(report_fd, 3);
  }
  ::close(report_fd);
  // TERM and INT to the group are for the command; the holder ends when the
  // last of its tree has ended (KILL ends it at once).
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    ::signal(sig, SIG_IGN);
  }
  int command_status = 0;
  while (true) {
    int st = 0;
    const pid_t r = ::waitpid(-1, &st, 0);
    if (r < 0 && errno == EINTR) {
      continue;
    }
    if (r < 0) {
      break;  // ECHILD: nothing of the tree is left
    }
    if (r == command) {
      command_status = st;
    }
  }
  if (WIFSIGNALED(command_status)) {
    const int sig = WTERMSIG(command_status);
    ::signal(sig, SIG_DFL);
    ::kill(::getpid(), sig);
  }
  ::_exit(WIFEXITED(command_status) ? WEXITSTATUS(command_status) : 127);
}

Status StartFailure(const int msg[2], const std::string& exe) {
  const char* stage = msg[0] == 1   ? "redirecting output of"
                      : msg[0] == 2 ? "entering the working directory of"
                      : msg[0] == 4 ? "binding to its CPUs"
                      : msg[0] == 5 ? "forking"
                                    : "executing";
  return Status::InvalidArgument(std::string(stage) + " " + exe + ": " + std::strerror(msg[1]));
}

}  // namespace

Result<std::unique_ptr<Process>> PosixLauncher::Launch(const ProcessSpec& spec) {
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<ChildPlan> plan, PlanChild(spec, search_dir_));
  int report[2];  // the child writes the failed stage and errno here
  if (::pipe2(report, O_CLOEXEC) != 0) {
    return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(report[0]);
    ::close(report[1]);
    return Status::ResourceExhausted(std::string("fork: ") + std::strerror(e));
  }
  if (pid == 0) {
    SetUpChild(spec, *plan, report[1]);
    HoldCommand(*plan, report[1]);
  }
  ::setpgid(pid, pid);  // also here, so that no signal can race the child's own call
  ::close(report[1]);
  int msg[2] = {0, 0};
  const ssize_t n = ::read(report[0], msg, sizeof msg);
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof msg)) {
    int st;
    ::waitpid(pid, &st, 0);
    return StartFailure(msg, plan->exe);
  }
  return std::unique_ptr<Process>(new PosixProcess(pid));
}

bool GroupHoldsUdpPorts(pid_t pgid, const std::vector<int>& ports) {
  // port -> socket inodes bound to it (IPv4 and IPv6 tables).
  std::map<int, std::vector<std::string>> inodes;
  for (const char* table : {"/proc/net/udp", "/proc/net/udp6"}) {
    std::FILE* f = std::fopen(table, "r");
    if (f == nullptr) {
      continue;
    }
    char line[512];
    bool header = true;
    while (std::fgets(line, sizeof line, f) != nullptr) {
      if (header) {
        header = false;
        continue;
      }
      char local[128];
      unsigned long inode = 0;
      // sl local rem st tx:rx tr:tm retrnsmt uid timeout inode
      if (std::sscanf(line, " %*s %127s %*s %*s %*s %*s %*s %*s %*s %lu", local, &inode) != 2) {
        continue;
      }
      const char* colon = std::strrchr(local, ':');
      if (colon == nullptr) {
        continue;
      }
      int port = static_cast<int>(std::strtol(colon + 1, nullptr, 16));
      inodes[port].push_back("socket:[" + std::to_string(inode) + "]");
    }
    std::fclose(f);
  }
  std::set<std::string> mine;
  for (pid_t pid : GroupMembers(pgid)) {
    std::error_code ec;
    for (const auto& e :
         std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
      std::error_code lec;
      auto target = std::filesystem::read_symlink(e.path(), lec);
      if (!lec) {
        mine.insert(target.string());
      }
    }
  }
  for (int port : ports) {
    bool held = false;
    for (const auto& inode : inodes[port]) {
      held |= mine.count(inode) != 0;
    }
    if (!held) {
      return false;
    }
  }
  return true;
}

std::set<std::string> GroupExecutables(pid_t pgid) {
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  std::set<std::string> exes;
  for (pid_t pid : GroupMembers(pgid)) {
    std::error_code lec;
    std::string exe =
        std::filesystem::read_symlink("/proc/" + std::to_string(pid) + "/exe", lec).string();
    if (!lec && !exe.empty() && exe != self) {
      exes.insert(std::move(exe));
    }
  }
  return exes;
}

std::vector<pid_t> GroupMembers(pid_t pgid) {
  std::vector<pid_t> members;
  if (::kill(-pgid, 0) != 0) {
    return members;
  }
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    int fd = ::open((e.path() / "stat").c_str(), O_RDONLY);
    if (fd < 0) {
      continue;
    }
    char buf[512];
    ssize_t n = ::read(fd, buf, sizeof buf - 1);
    ::close(fd);
    if (n <= 0) {
      continue;
    }
    buf[n] = '\0';
    const char* close = std::strrchr(buf, ')');
    char state = 0;
    int ppid = 0, pgrp = 0;
    if (close != nullptr && std::sscanf(close + 1, " %c %d %d", &state, &ppid, &pgrp) == 3 &&
        pgrp == pgid && state != 'Z' && state != 'X') {
      members.push_back(static_cast<pid_t>(std::stol(name)));
    }
  }
  return members;
}

bool ProcessGroupHasMembers(pid_t pgid) { return !GroupMembers(pgid).empty(); }

void TerminateGroups(const std::vector<Process*>& processes, std::chrono::milliseconds grace) {
  auto any_alive = [&] {
    bool alive = false;
    for (Process* p : processes) {
      p->Poll();
      alive |= p->GroupAlive();
    }
    return alive;
  };
  for (Process* p : processes) {
    p->SignalGroup(SIGTERM);
  }
  // Most groups are gone within milliseconds of the TERM: look again soon,
  // then less often.
  auto deadline = std::chrono::steady_clock::now() + grace;
  std::chrono::milliseconds pause{1};
  while (any_alive() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(20));
  }
  for (int i = 0; i < 250 && any_alive(); ++i) {
    for (Process* p : processes) {
      p->SignalGroup(SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace kickoff::worker
