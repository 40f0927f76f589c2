#include "tests/support/subprocess.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace kickoff::testing {

Subprocess::Subprocess(const std::vector<std::string>& argv, const std::string& cwd,
                       const std::string& stdout_path, const std::string& stderr_path,
                       const std::map<std::string, std::string>& env) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e != nullptr; ++e) {
    std::string kv = *e;
    std::string key = kv.substr(0, kv.find('='));
    if (env.count(key) == 0) {
      env_strings.push_back(kv);
    }
  }
  for (const auto& [k, v] : env) {
    env_strings.push_back(k + "=" + v);
  }
  std::vector<char*> cargv;
  for (const auto& a : argv) {
    cargv.push_back(const_cast<char*>(a.c_str()));
  }
  cargv.push_back(nullptr);
  std::vector<char*> cenv;
  for (auto& e : env_strings) {
    cenv.push_back(e.data());
  }
  cenv.push_back(nullptr);

  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) {
    throw std::runtime_error("fork failed");
  }
  if (pid_ == 0) {
    setpgid(0, 0);
    // Gone with the test (the thread that started it): a test killed by a
    // signal, which runs no destructor, leaves no kickoffd or worker behind.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) {
      _exit(127);
    }
    int in = open("/dev/null", O_RDONLY);
    int out = open(stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    int err = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    if (!cwd.empty() && chdir(cwd.c_str()) != 0) {
      _exit(127);
    }
    execve(cargv[0], cargv.data(), cenv.data());
    _exit(127);
  }
  setpgid(pid_, pid_);  // also from the parent: no race with the first signal
}

Subprocess::~Subprocess() {
  if (pid_ > 0) {
    ::kill(-pid_, SIGKILL);
    if (!status_) {
      int st;
      waitpid(pid_, &st, 0);
    }
    // Members of the group that outlived the leader.
    for (int i = 0; i < 100 && ProcessGroupAlive(pid_); ++i) {
      ::kill(-pid_, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

std::optional<ExitStatus> Subprocess::Wait(std::chrono::milliseconds timeout) {
  if (status_) {
    return status_;
  }
  auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int st = 0;
    pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      ExitStatus s;
      s.exited = WIFEXITED(st);
      s.code = s.exited ? WEXITSTATUS(st) : 0;
      s.signal = WIFSIGNALED(st) ? WTERMSIG(st) : 0;
      status_ = s;
      return status_;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      return std::nullopt;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

bool Subprocess::Running() { return !Wait(std::chrono::milliseconds(0)).has_value(); }

void Subprocess::Signal(int sig) {
  if (!status_) {
    ::kill(pid_, sig);
  }
}

void Subprocess::SignalGroup(int sig) { ::kill(-pid_, sig); }

bool ProcessGroupAlive(pid_t pgid) {
  if (::kill(-pgid, 0) != 0) {
    return errno == EPERM;
  }
  // Zombies of reaped children do not count; kill(0) also succeeds on a
  // zombie group leader that the parent has not reaped yet.
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    std::FILE* f = std::fopen((e.path() / "stat").c_str(), "r");
    if (f == nullptr) {
      continue;
    }
    char buf[512];
    size_t n = std::fread(buf, 1, sizeof buf - 1, f);
    std::fclose(f);
    buf[n] = '\0';
    std::string stat(buf);
    auto close = stat.rfind(')');
    if (close == std::string::npos) {
      continue;
    }
    char state = 0;
    int ppid = 0;
    int pgrp = 0;
    if (std::sscanf(stat.c_str() + close + 1, " %c %d %d", &state, &ppid, &pgrp) == 3 &&
        pgrp == pgid && state != 'Z') {
      return true;
    }
  }
  return false;
}

namespace {

bool UdpFree(int port) {
  int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(port));
  bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

int FreeUdpPortBlock() {
  // Spread over 20000-29999 by process id so that parallel test processes
  // rarely probe the same blocks.
  static std::atomic<int> next{20000 + static_cast<int>(getpid() % 900) * 10};
  for (int tries = 0; tries < 2000; ++tries) {
    int base = next.fetch_add(3);
    if (base > 29990) {
      next = 20000;
      continue;
    }
    if (UdpFree(base) && UdpFree(base + 1) && UdpFree(base + 2)) {
      return base;
    }
  }
  throw std::runtime_error("no free UDP port block");
}

int FreeTcpPort() {
  int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("no free TCP port");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string FindProgram(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    return ::access(name.c_str(), X_OK) == 0 ? name : "";
  }
  std::string path = std::getenv("PATH") != nullptr ? std::getenv("PATH") : "";
  path += ":/usr/sbin:/sbin:/usr/bin:/bin";
  for (size_t start = 0; start <= path.size();) {
    const size_t end = std::min(path.find(':', start), path.size());
    const std::string candidate = path.substr(start, end - start) + "/" + name;
    if (end > start && ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    start = end + 1;
  }
  return "";
}

std::vector<pid_t> ProcessesMentioning(const std::string& marker) {
  // A process that exits while it is read makes read(2) fail with ESRCH,
  // which libstdc++'s filebuf throws: such a process mentions nothing.
  auto slurp = [](const std::filesystem::path& path) -> std::string {
    try {
      std::ifstream in(path, std::ios::binary);
      return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    } catch (const std::exception&) {
      return "";
    }
  };
  std::vector<pid_t> pids;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos ||
        std::stoi(name) == static_cast<int>(getpid())) {
      continue;
    }
    if (slurp(e.path() / "environ").find(marker) != std::string::npos ||
        slurp(e.path() / "cmdline").find(marker) != std::string::npos) {
      pids.push_back(static_cast<pid_t>(std::stoi(name)));
    }
  }
  return pids;
}

CommandOutput RunCommand(const std::vector<std::string>& argv,
                         const std::map<std::string, std::string>& env,
                         std::chrono::milliseconds timeout) {
  CommandOutput r;
  std::vector<std::string> args = argv;
  args[0] = FindProgram(argv[0]);
  if (args[0].empty()) {
    r.err = argv[0] + ": not found";
    return r;
  }
  char tmpl[] = "/tmp/kickoff-cmd-XXXXXX";
  const char* dir = ::mkdtemp(tmpl);
  if (dir == nullptr) {
    r.err = "mkdtemp failed";
    return r;
  }
  const std::string out = std::string(dir) + "/out", err = std::string(dir) + "/err";
  {
    Subprocess p(args, "", out, err, env);
    auto st = p.Wait(timeout);
    r.code = st && st->exited ? st->code : -1;
  }
  auto slurp = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove_all(dir);
  return r;
}

std::string FindFile(const std::string& dir, const std::string& suffix) {
  std::string best;
  std::filesystem::file_time_type best_time;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string p = e.path().string();
    if (p.size() >= suffix.size() &&
        p.compare(p.size() - suffix.size(), suffix.size(), suffix) == 0) {
      auto t = e.last_write_time();
      if (best.empty() || t > best_time) {
        best = p;
        best_time = t;
      }
    }
  }
  return best;
}

bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) {
      return false;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

std::string BinaryPath(const std::string& name) {
  return std::string(KICKOFF_BINARY_DIR) + "/bin/" + name;
}

}  // namespace kickoff::testing
