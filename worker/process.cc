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

extern char** environ;

namespace kickoff::worker {
namespace {

bool IsExecutable(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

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

std::string HolderPath() {
  static const std::string path = SelfDirectory() + "/kickoff-hold";  // read once
  return path;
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
  static const std::string holder = std::filesystem::weakly_canonical(HolderPath(), ec).string();
  std::set<std::string> exes;
  for (pid_t pid : GroupMembers(pgid)) {
    std::error_code lec;
    std::string exe =
        std::filesystem::read_symlink("/proc/" + std::to_string(pid) + "/exe", lec).string();
    if (!lec && !exe.empty() && exe != holder) {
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

void TerminateGroups(const std::vector<Process*>& processes, std::chrono::milliseconds grace,
                     SteadyClock& clock) {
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
  const auto deadline = clock.Now() + grace;
  std::chrono::milliseconds pause{1};
  while (any_alive() && clock.Now() < deadline) {
    clock.SleepFor(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(20));
  }
  for (int i = 0; i < 250 && any_alive(); ++i) {
    for (Process* p : processes) {
      p->SignalGroup(SIGKILL);
    }
    clock.SleepFor(std::chrono::milliseconds(20));
  }
}

}  // namespace kickoff::worker
