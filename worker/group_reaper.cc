#include "worker/group_reaper.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace kickoff::worker {
namespace {

constexpr int kMaxGroups = 4096;

struct ReaperMsg {
  char op;  // '+' or '-'
  pid_t pgid;
};

[[noreturn]] void HelperMain(int fd) {
  // Only async-signal-safe calls from here on: a plain array of groups.
  ::setpgid(0, 0);
  ::signal(SIGINT, SIG_IGN);
  ::signal(SIGTERM, SIG_IGN);
  ::signal(SIGHUP, SIG_IGN);
  pid_t groups[kMaxGroups];
  int count = 0;
  ReaperMsg msg;
  while (true) {
    ssize_t n = ::read(fd, &msg, sizeof msg);
    if (n == 0 || (n < 0 && errno != EINTR)) {
      break;
    }
    if (n != static_cast<ssize_t>(sizeof msg)) {
      continue;
    }
    if (msg.op == '+' && count < kMaxGroups) {
      groups[count++] = msg.pgid;
    } else if (msg.op == '-') {
      for (int i = 0; i < count; ++i) {
        if (groups[i] == msg.pgid) {
          groups[i] = groups[--count];
          break;
        }
      }
    }
  }
  for (int i = 0; i < count; ++i) {
    ::kill(-groups[i], SIGKILL);
  }
  ::_exit(0);
}

}  // namespace

Status GroupReaper::Start() {
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) {
    return Status::IoError(std::string("pipe: ") + std::strerror(errno));
  }
  pid_t pid = ::fork();
  if (pid < 0) {
    return Status::ResourceExhausted(std::string("fork: ") + std::strerror(errno));
  }
  if (pid == 0) {
    // Keep only the read end: the helper must not hold the worker's sockets,
    // database or the pipe's write end (or it would never see end of file).
    int fd = ::dup2(p[0], 3);
    ::syscall(SYS_close_range, 4u, ~0u, 0u);
    HelperMain(fd);
  }
  ::close(p[0]);
  fd_ = p[1];
  helper_ = pid;
  return Status::Ok();
}

void GroupReaper::Send(char op, pid_t pgid) {
  std::lock_guard<std::mutex> lock(mu_);
  if (fd_ < 0) {
    return;
  }
  ReaperMsg msg{op, pgid};
  (void)!::write(fd_, &msg, sizeof msg);  // atomic: smaller than PIPE_BUF
}

void GroupReaper::Add(pid_t pgid) { Send('+', pgid); }
void GroupReaper::Remove(pid_t pgid) { Send('-', pgid); }

GroupReaper::~GroupReaper() {
  if (fd_ >= 0) {
    ::close(fd_);
    int st;
    ::waitpid(helper_, &st, 0);
  }
}

}  // namespace kickoff::worker
