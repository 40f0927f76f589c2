// ArtifactStaging: the uploads of live attempts, until they become a task's
// artifacts. The HTTP layer streams an upload's body to the slot
// BeginUpload() gives, hashing it on arrival; FinishUpload() then compares
// what was received with the declared size and sha256, and keeps the file
// for the completion (or removes it), fsynced. At the completion, Ready()
// and Adopt() make the attempt's named uploads the task's artifacts
// (DataDir), on either side of the commit.
//
// An upload cut off halfway keeps its NAME.part under the attempt's staging
// directory: UploadState() tells how many bytes arrived, and a BeginUpload()
// with that offset resumes it (the body then carries the bytes from
// `offset` on). The newest BeginUpload() of a file owns it: writes of an
// older connection that is still open are refused (OwnsUpload). Parts go
// with the task's staging directory when the task completes (Clear), and
// with the attempt's when it can no longer complete: its lease expired or
// was given back, its batch was cancelled (DropStale, also at start).
//
// A file still being written (a log while its match runs) can arrive in
// parts: BeginPartialUpload() writes `length` bytes at `offset`, at most the
// part's size (the part is cut there, as for a resumption; 0 starts it
// again), and EndPartialUpload() keeps the hash of the part so far in
// memory, so that the final upload (BeginUpload() at the part's size, with
// the whole file's size and sha256) hashes only its own bytes. Without a
// kept hash (after a restart, or a part cut off) the part is read and hashed
// again.
//
// Which attempt of a task is live is the queue's to say (LiveAttempt); the
// rest is this class's own state, kept in memory. Used from the daemon's one
// I/O thread.
#ifndef KICKOFF_ORCHESTRATOR_ARTIFACT_STAGING_H_
#define KICKOFF_ORCHESTRATOR_ARTIFACT_STAGING_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/messages.h"
#include "core/sha256.h"
#include "core/status.h"
#include "db/store.h"
#include "orchestrator/data_dir.h"

namespace kickoff::orchestrator {

class ArtifactStaging {
 public:
  // The attempt a task is leased under: nullopt when it is not leased,
  // NotFound when there is no such task, another error when it cannot say.
  using LiveAttempt = std::function<Result<std::optional<std::string>>(int64_t task_id)>;

  ArtifactStaging(DataDir dir, int64_t max_upload_bytes, LiveAttempt live);

  struct UploadSlot {
    std::string path;    // DIR/NAME.part
    int64_t offset = 0;  // where the body starts in the file
    uint64_t claim = 0;  // who owns the file now
    // The hash of the part's first `offset` bytes when it was kept.
    std::shared_ptr<Sha256> prefix;
  };
  Result<UploadSlot> BeginUpload(int64_t task_id, const std::string& attempt_id,
                                 const std::string& name, int64_t declared_size,
                                 int64_t offset = 0);
  Result<UploadSlot> BeginPartialUpload(int64_t task_id, const std::string& attempt_id,
                                        const std::string& name, int64_t offset, int64_t length);
  bool OwnsUpload(const UploadSlot& slot) const;
  // `received`: the digest of the whole file (the part before offset
  // included); `reread`: how many bytes before the offset were hashed again.
  Status FinishUpload(const UploadSlot& slot, const FileDigest& received, int64_t declared_size,
                      const std::string& declared_sha256, int64_t reread = 0);
  // A part's body arrived whole: `hash` covers the part's first `bytes`
  // (`reread` of them hashed again from the file).
  Status EndPartialUpload(const UploadSlot& slot, std::shared_ptr<Sha256> hash, int64_t bytes,
                          int64_t reread = 0);
  // The body ended early (keep_part: the connection went away, the part
  // stays for a resumption) or was refused (the part is removed).
  void AbandonUpload(const UploadSlot& slot, bool keep_part);
  // How much of an artifact of a live attempt has arrived.
  Result<msg::UploadState> UploadState(int64_t task_id, const std::string& attempt_id,
                                       const std::string& name);

  // A completion in three steps (the order is what makes a crash at any
  // step safe, coordinator.cc Complete):
  //  1. Ready: before the commit, the attempt's named uploads (each must have
  //     arrived whole; each was fsynced when it did) as the rows to store,
  //     naming the files they will be (DIR/artifacts/TASK/NAME). Nothing moves.
  //  2. the rows are committed;
  //  3. Adopt: the staged files renamed to those names, the directory
  //     fsynced. Repeatable: a file already moved is skipped, so that start-up
  //     finishes a move a crash cut short (RollForward) before the staging
  //     area of finished tasks is cleaned.
  Result<std::vector<db::ArtifactRow>> Ready(int64_t task_id, const std::string& attempt_id,
                                             const std::vector<std::string>& names, int64_t now_ms);
  Status Adopt(int64_t task_id, const std::string& attempt_id,
               const std::vector<std::string>& names);
  // The attempts whose completion is stored, as the queue says.
  // (task, attempt) -> the names of its uploaded artifacts; nullopt when the
  // task's completion stored is not that attempt's.
  using StoredUploads = std::function<std::optional<std::vector<std::string>>(
      int64_t task_id, const std::string& attempt_id)>;
  // At start: Adopt for every attempt in the staging area whose completion
  // was committed; returns how many files moved.
  int64_t RollForward(const StoredUploads& stored);
  // The task's completion is stored and adopted: what is left of its uploads goes.
  void Clear(int64_t task_id);
  // Removes what the staging area holds for attempts that can no longer
  // complete (every attempt of a task that is not leased, the earlier ones
  // of a task that is), of one task or of all. An upload of such an attempt
  // still arriving is refused at its next bytes: it no longer owns its part.
  // Returns how many attempts' directories went.
  int64_t DropStale(std::optional<int64_t> task_id);

  // Counted since start, for the metrics.
  struct Counters {
    int64_t uploads_resumed = 0;  // stored whole by a resumption
    int64_t bytes_resumed = 0;    // bytes those did not need to send again
    int64_t parts_received = 0;   // partial uploads of files still being written
    int64_t bytes_in_parts = 0;   // their bytes
    int64_t bytes_reread = 0;     // bytes of parts hashed again for a final upload
    int64_t attempts_dropped = 0;
  };
  const Counters& counters() const { return counters_; }

 private:
  // Claims DIR/NAME.part of a live attempt for an upload (or, with part, a
  // partial upload) whose body starts at offset: the part must hold at
  // least that much, and is cut there.
  Result<UploadSlot> ClaimPart(int64_t task_id, const std::string& attempt_id,
                               const std::string& name, int64_t offset, bool part);
  // The body of an upload ended: the slot gives up its file (FailedPrecondition
  // when a newer upload took it); `reread` bytes were hashed again.
  Status ReleaseUpload(const UploadSlot& slot, int64_t reread);
  // The attempt's staging directory, checked: the task is leased under it.
  Result<std::string> LiveStagingDir(int64_t task_id, const std::string& attempt_id);
  // The digest of a staged upload: kept since it arrived, or read again.
  Result<FileDigest> DigestOf(int64_t task_id, const std::string& path, const std::string& name);
  // Forgets the verified digests and upload owners under a staging path.
  void Forget(const std::string& prefix);

  DataDir dir_;
  int64_t max_upload_bytes_;
  LiveAttempt live_;
  std::map<std::string, FileDigest>
      staged_digests_;                             // verified uploads waiting for their completion
  std::map<std::string, uint64_t> upload_owners_;  // part path -> claim of its newest upload
  uint64_t next_claim_ = 0;
  // Part path -> the hash of its first `bytes`, for the request that appends
  // next (at most kMaxPartHashes; one is dropped when more arrive).
  struct PartHash {
    int64_t bytes = 0;
    std::shared_ptr<Sha256> hash;
  };
  static constexpr size_t kMaxPartHashes = 65'536;
  std::map<std::string, PartHash> part_hashes_;
  Counters counters_;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_ARTIFACT_STAGING_H_
