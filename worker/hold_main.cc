// kickoff-hold: the holder of one command's process tree, started by the
// worker's PosixLauncher (worker/process.h) in the command's new process
// group, never by hand:
//
//   kickoff-hold REPORT_FD USAGE_FD EXECUTABLE ARGV0 [ARG...]
//
// It is a sub-reaper (PR_SET_CHILD_SUBREAPER): it forks and executes
// EXECUTABLE with ARGV0 ARG... and the environment it got, so that what the
// command leaves running (a start script's players) is re-parented to it and
// waited for here. It ignores TERM, INT and HUP, which the group's other
// members get, and exits when the last process of the tree has ended, with
// the command's own exit status (or by the signal that ended it).
//
// REPORT_FD: if the command cannot be forked or executed, {stage, errno} (two
// ints) are written there; the launcher reads it to end of file, which comes
// once the command runs. USAGE_FD: after each process of the tree is reaped,
// and last before exiting, the CPU time of everything reaped so far (two
// int64: user and system microseconds), written without blocking.
//
// It is a program of its own because Boost.Process v2 always executes what it
// starts: a forked copy of the worker cannot stay as the holder (README,
// "Processes").
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>

extern char** environ;

namespace {

// The stages the launcher names (worker/process.cc, StartFailure).
constexpr int kStageExec = 3;
constexpr int kStageFork = 5;

bool ParseFd(const char* s, int* fd) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (errno != 0 || end == s || *end != '\0' || v < 0 || v > 1 << 20) {
    return false;
  }
  *fd = static_cast<int>(v);
  return ::fcntl(*fd, F_GETFD) != -1;
}

[[noreturn]] void ReportFailure(int report_fd, int stage) {
  const int msg[2] = {stage, errno};
  (void)!::write(report_fd, msg, sizeof msg);
  ::_exit(127);
}

int64_t Micros(const timeval& tv) { return int64_t{tv.tv_sec} * 1000000 + tv.tv_usec; }

// The CPU time of every process of the tree reaped so far, and the holder's.
void WriteUsage(int usage_fd) {
  rusage self{}, children{};
  ::getrusage(RUSAGE_SELF, &self);
  ::getrusage(RUSAGE_CHILDREN, &children);
  const int64_t record[2] = {Micros(self.ru_utime) + Micros(children.ru_utime),
                             Micros(self.ru_stime) + Micros(children.ru_stime)};
  (void)!::write(usage_fd, record, sizeof record);  // a full pipe drops it
}

// Waits for every process of the tree; the command's own wait status.
int WaitForTree(pid_t command, int usage_fd) {
  int command_status = 0;
  while (true) {
    int st = 0;
    const pid_t r = ::waitpid(-1, &st, 0);
    if (r < 0 && errno == EINTR) {
      continue;
    }
    if (r < 0) {
      return command_status;  // ECHILD: nothing of the tree is left
    }
    if (r == command) {
      command_status = st;
    }
    WriteUsage(usage_fd);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int report_fd = -1, usage_fd = -1;
  if (argc < 5 || !ParseFd(argv[1], &report_fd) || !ParseFd(argv[2], &usage_fd)) {
    std::fprintf(stderr,
                 "usage: kickoff-hold REPORT_FD USAGE_FD EXECUTABLE ARGV0 [ARG...]\n"
                 "(started by kickoff-worker for each process of a match)\n");
    return 2;
  }
  ::fcntl(report_fd, F_SETFD, FD_CLOEXEC);
  ::fcntl(usage_fd, F_SETFD, FD_CLOEXEC);
  ::fcntl(usage_fd, F_SETFL, ::fcntl(usage_fd, F_GETFL) | O_NONBLOCK);
  ::prctl(PR_SET_CHILD_SUBREAPER, 1);
  const pid_t holder = ::getpid();
  const pid_t command = ::fork();
  if (command < 0) {
    ReportFailure(report_fd, kStageFork);
  }
  if (command == 0) {
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);  // the holder gone: gone too
    if (::getppid() != holder) {
      ::_exit(127);  // it went before prctl took effect
    }
    ::execve(argv[3], argv + 4, environ);
    ReportFailure(report_fd, kStageExec);
  }
  ::close(report_fd);
  // TERM and INT to the group are for the command; the holder ends when the
  // last of its tree has ended (KILL ends it at once).
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    ::signal(sig, SIG_IGN);
  }
  const int command_status = WaitForTree(command, usage_fd);
  WriteUsage(usage_fd);
  if (WIFSIGNALED(command_status)) {
    const int sig = WTERMSIG(command_status);
    ::signal(sig, SIG_DFL);
    ::kill(::getpid(), sig);
  }
  return WIFEXITED(command_status) ? WEXITSTATUS(command_status) : 127;
}
