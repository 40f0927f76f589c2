// SharedRoot: kickoffd's side of the shared artifact root
// (core/artifact_root.h for the layout). A completion names the files its
// attempt wrote there; Check() makes sure each is where the layout puts it,
// a regular file with no symbolic link on the way, of the declared size,
// and gives the row to record (verified "size": the digest is checked off
// the I/O thread, by ArtifactVerifier, and by whoever reads the file).
// Everything under the root is reached through the root's descriptor,
// component by component, never through a link (core/rooted_fs.h): the
// checks, the downloads (Open), the verifier's reads and the removals.
//
// Cleanup follows the rules of staged uploads (artifact_staging.h): the
// directory of an attempt that can no longer complete goes, that of the
// live attempt and that of the attempt whose artifacts were recorded stay.
// Which those are is the queue's to say (Keep); a task the queue does not
// know, or that belongs to another batch than its directory says, is left
// alone (the root may be shared with another kickoffd). Used from the
// daemon's one I/O thread.
#ifndef KICKOFF_ORCHESTRATOR_SHARED_ROOT_H_
#define KICKOFF_ORCHESTRATOR_SHARED_ROOT_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <set>
#include <string>

#include "core/messages.h"
#include "core/rooted_fs.h"
#include "core/status.h"
#include "db/store.h"

namespace kickoff::orchestrator {

class SharedRoot {
 public:
  // The root, made when missing, with its id (DIR/.kickoff-root).
  static Result<SharedRoot> Open(const std::string& dir);

  const std::string& dir() const { return dir_; }
  const std::string& id() const { return id_; }
  // The root's descriptor, opened once at Open.
  const rooted::Fd& fd() const { return fd_; }
  // A stored path (relative to the root) opened for reading: a regular file
  // of `size` bytes with one link, reached without links (rooted::OpenFile's
  // errors: NotFound when it is gone, FailedPrecondition naming what is there
  // instead).
  Result<rooted::Opened> Open(const std::string& stored, int64_t size) const {
    return rooted::OpenFile(fd_, stored, size);
  }

  // The i-th shared artifact of a completion of task (of batch) under
  // attempt_id; errors name /shared_artifacts/i.
  Result<db::ArtifactRow> Check(const msg::SharedArtifact& a, size_t i, int64_t batch, int64_t task,
                                const std::string& attempt_id, int64_t now_ms) const;

  // The attempts of a task whose directories stay; nullopt when the task is
  // not one of batch's (or the queue cannot say): then nothing of it goes.
  using Keep = std::function<std::optional<std::set<std::string>>(int64_t batch, int64_t task_id)>;
  // Removes the directories of the task's other attempts (and the task's
  // directory once empty). Returns how many attempts' directories went.
  int64_t DropStale(int64_t batch, int64_t task_id, const Keep& keep);
  // The same for every task of one batch, or of every batch (at start).
  int64_t DropStaleUnder(std::optional<int64_t> batch, const Keep& keep);

  int64_t attempts_dropped() const { return attempts_dropped_; }

 private:
  SharedRoot(std::string dir, std::string id, rooted::Fd fd)
      : dir_(std::move(dir)), id_(std::move(id)), fd_(std::move(fd)) {}

  std::string dir_;
  std::string id_;
  rooted::Fd fd_;
  int64_t attempts_dropped_ = 0;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_SHARED_ROOT_H_
