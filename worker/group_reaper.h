// GroupReaper: kills every match's process groups when the worker dies, even
// by SIGKILL (which no handler sees and PR_SET_PDEATHSIG only carries to the
// direct children, not to a team's own children).
//
// Start() forks a small helper before any thread exists. The helper, in its
// own process group, holds the read end of a pipe; the worker registers each
// group it starts (Add) and each group it has finished with (Remove). When the
// pipe reaches end of file (the worker is gone, however it went) the helper
// SIGKILLs every group still registered and exits. Add/Remove are thread-safe.
#ifndef KICKOFF_WORKER_GROUP_REAPER_H_
#define KICKOFF_WORKER_GROUP_REAPER_H_

#include <sys/types.h>

#include <mutex>

#include "core/status.h"

namespace kickoff::worker {

class GroupReaper {
 public:
  GroupReaper() = default;
  ~GroupReaper();  // closes the pipe: the helper kills what is left and exits
  GroupReaper(const GroupReaper&) = delete;
  GroupReaper& operator=(const GroupReaper&) = delete;

  Status Start();
  void Add(pid_t pgid);
  void Remove(pid_t pgid);
  pid_t helper_pid() const { return helper_; }

 private:
  void Send(char op, pid_t pgid);

  std::mutex mu_;
  int fd_ = -1;
  pid_t helper_ = -1;
};

}  // namespace kickoff::worker

#endif  // KICKOFF_WORKER_GROUP_REAPER_H_
