// Subprocess: a child process for tests, in its own process group, with its
// stdout and stderr in files. The destructor kills the whole group (SIGKILL)
// and reaps the child, so nothing a test starts outlives it.
//
// Tests only: the project's real launcher lives in worker/.
#ifndef KICKOFF_TESTS_SUPPORT_SUBPROCESS_H_
#define KICKOFF_TESTS_SUPPORT_SUBPROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace kickoff::testing {

struct ExitStatus {
  bool exited = false;  // true: code is valid; false: killed by signal
  int code = 0;
  int signal = 0;
};

class Subprocess {
 public:
  // Starts argv[0] (a path) in cwd ("" = current), with env entries added to
  // or replacing the inherited environment. stdout/stderr go to the files.
  Subprocess(const std::vector<std::string>& argv, const std::string& cwd,
             const std::string& stdout_path, const std::string& stderr_path,
             const std::map<std::string, std::string>& env = {});
  ~Subprocess();
  Subprocess(const Subprocess&) = delete;
  Subprocess& operator=(const Subprocess&) = delete;

  pid_t pid() const { return pid_; }
  // Waits up to timeout; nullopt when still running.
  std::optional<ExitStatus> Wait(std::chrono::milliseconds timeout);
  bool Running();
  void Signal(int sig);       // the child only
  void SignalGroup(int sig);  // its whole process group

 private:
  pid_t pid_ = -1;
  std::optional<ExitStatus> status_;
};

// True while any process of group pgid exists.
bool ProcessGroupAlive(pid_t pgid);

// A base port p (20000-29999; workers in tests use 30000 and up) such that UDP p, p+1 and p+2 were
// free on all interfaces a moment ago; each call returns a different block.
int FreeUdpPortBlock();

// A TCP port that was free on all interfaces a moment ago.
int FreeTcpPort();

// Runs argv to its end (killed after timeout, code -1): its exit code, stdout
// and stderr. A program without a slash is looked up in PATH, /usr/sbin, /sbin.
struct CommandOutput {
  int code = -1;
  std::string out, err;
};
CommandOutput RunCommand(const std::vector<std::string>& argv,
                         const std::map<std::string, std::string>& env = {},
                         std::chrono::milliseconds timeout = std::chrono::seconds(30));
// The path of a program found as RunCommand finds it; "" when there is none.
std::string FindProgram(const std::string& name);

// Processes (other than this one) whose environment or command line contains `marker`.
std::vector<pid_t> ProcessesMentioning(const std::string& marker);

// The file under dir whose name ends with suffix ("" when none); the newest when several.
std::string FindFile(const std::string& dir, const std::string& suffix);

// Polls pred every 20 ms until it holds or timeout passes.
bool WaitFor(const std::function<bool()>& pred, std::chrono::milliseconds timeout);

// Path of a built program, e.g. BinaryPath("minisim").
std::string BinaryPath(const std::string& name);

}  // namespace kickoff::testing

#endif  // KICKOFF_TESTS_SUPPORT_SUBPROCESS_H_
