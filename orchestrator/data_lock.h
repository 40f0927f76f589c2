// The exclusive lock of a data directory: one coordinator (kickoffd, or the
// one `kickoff run` embeds) at a time on DATA, so that two never queue,
// lease and sweep the same database and artifacts, nor remove each other's
// kickoffd.addr. Readers (`--data` on the CLI) do not take it.
//
// The lock is flock(2) on DATA/kickoffd.lock, which holds the holder's pid;
// it is released when the holder exits, however it exits.
#ifndef KICKOFF_ORCHESTRATOR_DATA_LOCK_H_
#define KICKOFF_ORCHESTRATOR_DATA_LOCK_H_

#include <memory>
#include <string>

#include "core/status.h"

namespace kickoff::orchestrator {

class DataDirLock {
 public:
  // FailedPrecondition naming the holder's pid when another process has it.
  static Result<std::unique_ptr<DataDirLock>> Acquire(const std::string& data_dir);
  ~DataDirLock();
  DataDirLock(const DataDirLock&) = delete;
  DataDirLock& operator=(const DataDirLock&) = delete;

 private:
  explicit DataDirLock(int fd) : fd_(fd) {}
  int fd_;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_DATA_LOCK_H_
