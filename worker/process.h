// Processes of a match: each started in its own process group, stdin from
// /dev/null, stdout and stderr into files, no other inherited descriptor, and
// killed (SIGKILL) if the worker dies. Argv is executed directly, never
// through a shell.
//
// The process the worker starts is the holder of the command's tree,
// kickoff-hold (worker/hold_main.cc, next to the kickoff binaries): it forks
// and execs the command, is its sub-reaper (PR_SET_CHILD_SUBREAPER), so what
// the command leaves running (a start script's players) is re-parented to it,
// and it waits for every process of the tree before it exits with the
// command's own status (or the signal that ended it). The holder ignores
// TERM, INT and HUP, which the group's other members get. So a Process's exit
// comes when its whole tree has ended, and carries the CPU time of all of it
// (which the holder reports over a pipe).
//
// ProcessLauncher is the narrow interface the match runner uses; PosixLauncher
// is the real one (Boost.Process v2, worker/posix_launcher.cc), and
// tests/support/fake_launcher.h a scripted one. A Process is owned by one
// thread.
#ifndef KICKOFF_WORKER_PROCESS_H_
#define KICKOFF_WORKER_PROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/clock.h"
#include "core/status.h"

namespace kickoff::worker {

struct ProcessSpec {
  std::vector<std::string> argv;  // argv[0]: a path, or a name to look up (see ResolveProgram)
  std::string cwd;                // "" = the worker's
  std::map<std::string, std::string> env;  // added to (or replacing in) the worker's environment
  std::string stdout_path;
  std::string stderr_path;
  std::vector<int> cpus;  // the CPUs it may run on (sched_setaffinity); empty = the worker's
  // SCHED_BATCH (sched(7)): a wakeup does not preempt the running process, so
  // a server and teams sharing a core run in longer turns. Inherited by what
  // the process starts. Only a hint: where the kernel refuses it the process
  // runs with the worker's policy (see SchedulingPolicy).
  bool batch_scheduling = false;
};

// "batch", "normal" (SCHED_OTHER), "idle", "fifo", "rr", or "" when the
// process is gone.
std::string SchedulingPolicy(pid_t pid);

struct ProcessExit {
  bool exited = false;  // true: code is valid; false: killed by `signal`
  int code = 0;
  int signal = 0;
  double user_seconds = 0;  // CPU time of the command and everything it started
  double system_seconds = 0;

  std::string ToString() const;  // "exit 0", "signal 9 (Killed)"
};

class Process {
 public:
  virtual ~Process() = default;
  virtual pid_t pid() const = 0;  // also its process group id
  // The exit, once it happened (non-blocking).
  virtual std::optional<ProcessExit> Poll() = 0;
  // Signals the whole process group; true while the group has members.
  virtual bool SignalGroup(int sig) = 0;
  virtual bool GroupAlive() const = 0;
  // What the group does, from /proc for a real process: whether its members
  // hold UDP sockets bound to every one of ports (GroupHoldsUdpPorts), the
  // executables they run (GroupExecutables), the scheduling policy the
  // process got (SchedulingPolicy).
  virtual bool HoldsUdpPorts(const std::vector<int>& ports) const = 0;
  virtual std::set<std::string> Executables() const = 0;
  virtual std::string Scheduling() const = 0;
};

class ProcessLauncher {
 public:
  virtual ~ProcessLauncher() = default;
  // SpawnFailed-style errors (program not found, not executable, bad cwd) are
  // InvalidArgument / NotFound with the program named.
  virtual Result<std::unique_ptr<Process>> Launch(const ProcessSpec& spec) = 0;
};

class PosixLauncher : public ProcessLauncher {
 public:
  // search_dir: where programs without '/' are looked for first (the
  // directory of the kickoff binaries), then PATH.
  explicit PosixLauncher(std::string search_dir) : search_dir_(std::move(search_dir)) {}
  Result<std::unique_ptr<Process>> Launch(const ProcessSpec& spec) override;

 private:
  std::string search_dir_;
};

// The executable argv0 names: as is when it contains '/' (relative to cwd),
// else search_dir/argv0 when executable, else the first match on PATH.
Result<std::string> ResolveProgram(const std::string& argv0, const std::string& cwd,
                                   const std::string& search_dir);

// The directory of the running executable.
std::string SelfDirectory();

// The holder program: kickoff-hold in SelfDirectory().
std::string HolderPath();

// True when the processes of group pgid hold UDP sockets bound to every one
// of ports (from /proc/net/udp and /proc/PID/fd): the server listens, and it
// is this server (or a child of its wrapper), not another program that took a
// port of the block.
bool GroupHoldsUdpPorts(pid_t pgid, const std::vector<int>& ports);

// The live (non-zombie) processes of group pgid.
std::vector<pid_t> GroupMembers(pid_t pgid);

// The executables (/proc/PID/exe) the live members of group pgid run, but
// the holder's (HolderPath()).
std::set<std::string> GroupExecutables(pid_t pgid);

// True while any live (non-zombie) process belongs to group pgid.
bool ProcessGroupHasMembers(pid_t pgid);

// TERM to every group, up to `grace` for them to go, then KILL; waits until
// no member of any group is left (at most a few seconds more). Waits on
// `clock` (the match runner's: a fake one with fake processes).
void TerminateGroups(const std::vector<Process*>& processes, std::chrono::milliseconds grace,
                     SteadyClock& clock = SteadyClock::Real());

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_PROCESS_H_
