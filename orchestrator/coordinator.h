// Coordinator: what kickoffd does, without the network: batches in and out,
// leases, heartbeats, completions, artifacts on disk, follow-up tasks,
// progress and metrics. The HTTP layer turns requests into calls here and
// Status codes into HTTP statuses.
//
// Owns the Store (the only writer of the database) and DATA/artifacts/. It is
// used from the daemon's single I/O thread; the clock is passed in (now_ms)
// so that tests drive leases and expiry.
#ifndef KICKOFF_ORCHESTRATOR_COORDINATOR_H_
#define KICKOFF_ORCHESTRATOR_COORDINATOR_H_

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/sha256.h"
#include "core/status.h"
#include "db/store.h"

namespace kickoff::orchestrator {

struct BatchPlan;      // follow_ups.h
struct FinishedMatch;  // follow_ups.h
struct PlannedMatches;  // follow_ups.h

struct CoordinatorOptions {
  int64_t lease_ms = 60'000;
  int64_t max_upload_bytes = int64_t{4} << 30;
  // A submission is expanded and stored in one transaction on kickoffd's I/O
  // thread (25-40 us per match in Release, bench api.batch_10k), so it caps how
  // long one request can keep the daemon from answering heartbeats: a few
  // seconds at 100,000. Larger studies are split into several batches.
  int64_t max_batch_matches = 100'000;
};

class Coordinator {
 public:
  // Opens DATA/kickoff.db (migrating it) and DATA/artifacts/.
  static Result<std::unique_ptr<Coordinator>> Open(const std::string& data_dir,
                                                   CoordinatorOptions options);
  // Opens a data directory for reading only (`kickoff results --data DIR`):
  // nothing is created, migrated, queued or swept, and every call that would
  // change something fails. NotFound when DIR holds no kickoff.db.
  static Result<std::unique_ptr<Coordinator>> OpenReadOnly(const std::string& data_dir);
  bool read_only() const { return read_only_; }

  // POST /v1/batches: {"spec": {...}, "teams": {...}, "server": {...}, "label": "..."}.
  // The spec is validated against the registry and profile it came with, which
  // are stored with the batch. InvalidArgument messages carry JSON pointers
  // into the body ("/spec/matchups/2/rounds: ...").
  Result<nlohmann::json> Submit(const nlohmann::json& body, int64_t now_ms);
  Result<nlohmann::json> ListBatches(const std::optional<std::string>& label, int64_t last);
  Result<nlohmann::json> ShowBatch(int64_t batch_id, int64_t now_ms);
  Result<nlohmann::json> Cancel(int64_t batch_id, int64_t now_ms);
  Result<nlohmann::json> Retry(int64_t batch_id, int64_t now_ms);
  Result<nlohmann::json> Results(int64_t batch_id);

  // POST /v1/lease: {"worker": "host-1", "kinds": ["match"], "slots": 2}.
  Result<nlohmann::json> Lease(const nlohmann::json& body, int64_t now_ms);
  // POST /v1/tasks/ID/heartbeat: {"attempt_id": "..."}.
  Status Heartbeat(int64_t task_id, const nlohmann::json& body, int64_t now_ms);
  // POST /v1/tasks/ID/release: {"attempt_id": "..."}.
  Status Release(int64_t task_id, const nlohmann::json& body, int64_t now_ms);
  // POST /v1/tasks/ID/complete: {"attempt_id", "success", "error", "result", "artifacts": [names]}.
  // The named artifacts must have been uploaded under this attempt.
  Result<nlohmann::json> Complete(int64_t task_id, const nlohmann::json& body, int64_t now_ms);

  // Uploads: the HTTP layer streams the body to the slot BeginUpload() gives,
  // hashing it on arrival; FinishUpload() then compares what was received
  // with the declared size and sha256, and keeps the file for the completion
  // (or removes it).
  //
  // An upload cut off halfway keeps its NAME.part under the attempt's staging
  // directory: UploadState() tells how many bytes arrived, and a BeginUpload()
  // with that offset resumes it (the body then carries the bytes from
  // `offset` on). The newest BeginUpload() of a file owns it: writes of an
  // older connection that is still open are refused (OwnsUpload). Parts go
  // with the task's staging directory when the task completes, and with the
  // attempt's when it can no longer complete: its lease expired or was given
  // back, its batch was cancelled (also found at start).
  //
  // A file still being written (a log while its match runs) can arrive in
  // parts: BeginPartialUpload() writes `length` bytes at `offset`, at most
  // the part's size (the part is cut there, as for a resumption; 0 starts it
  // again), and EndPartialUpload() keeps the hash
  // of the part so far in memory, so that the final upload (BeginUpload()
  // at the part's size, with the whole file's size and sha256) hashes only
  // its own bytes. Without a kept hash (after a restart, or a part cut off)
  // the part is read and hashed again.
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
  // GET /v1/tasks/ID/uploads/NAME?attempt_id=: {"name", "received": bytes so
  // far, "complete": whether it was stored whole (then "size" and "sha256")}.
  Result<nlohmann::json> UploadState(int64_t task_id, const std::string& attempt_id,
                                     const std::string& name);
  // The stored file of an artifact.
  Result<std::string> ArtifactPath(int64_t task_id, const std::string& name);

  // GET /v1/datasets?team=&batch=&shards=1: samples per team and level over
  // the stored shards, and with with_shards each shard (task, artifact).
  Result<nlohmann::json> Datasets(const std::optional<std::string>& team,
                                  std::optional<int64_t> batch_id, bool with_shards);

  // GET /v1/models?team=&batch=B[,B2...]&curves=1: trained models with their
  // metrics (test top-1/top-2, sizes, baselines; with curves also the
  // learning curve and the confusion counts), oldest first.
  Result<nlohmann::json> Models(const std::optional<std::string>& team,
                                const std::vector<int64_t>& batches, bool with_curves);

  // Requeues expired leases; returns how many.
  Result<int64_t> ReapExpired(int64_t now_ms);
  // Prometheus text exposition.
  std::string Metrics();

  const CoordinatorOptions& options() const { return options_; }
  db::Store& store() { return *store_; }

 private:
  Coordinator(std::unique_ptr<db::Store> store, std::string data_dir, CoordinatorOptions options);
  // A batch's spec, registry and server profile, parsed once and kept (they
  // do not change); null when the stored spec is not one this version reads.
  Result<std::shared_ptr<const BatchPlan>> PlanOf(const db::BatchRow& b);
  // The batch's matches, planned and queued (follow_ups.h, Planned).
  PlannedMatches PlannedMatchesOf(const db::BatchRow& b, int64_t queued);
  // Queues what follows from `finished` (matches whose results were just
  // stored) and from the batch's phases (follow_ups.h).
  Status PlanFollowUps(int64_t batch_id, const std::vector<FinishedMatch>& finished,
                       int64_t now_ms);
  // At start: the follow-ups of every completed match of the batch that has
  // none, in case kickoffd stopped between a completion and its follow-ups.
  Status RecoverFollowUps(int64_t batch_id, int64_t now_ms);
  // The shard rows an extract task's completion reports.
  Result<db::ModelRow> ModelOfResult(const db::TaskRow& task, const nlohmann::json* result,
                                     const std::vector<std::string>& artifacts);
  Result<std::vector<db::ShardRow>> ShardsOfResult(const db::TaskRow& task,
                                                   const nlohmann::json* result,
                                                   const std::vector<std::string>& artifacts);
  // Claims DIR/NAME.part of a live attempt for an upload (or, with part, a
  // partial upload) whose body starts at offset: the part must hold at
  // least that much, and is cut there.
  Result<UploadSlot> ClaimPart(int64_t task_id, const std::string& attempt_id,
                               const std::string& name, int64_t offset, bool part);
  // The body of an upload ended: the slot gives up its file (FailedPrecondition
  // when a newer upload took it); `reread` bytes were hashed again.
  Status ReleaseUpload(const UploadSlot& slot, int64_t reread);
  std::string StagingDir(int64_t task_id, const std::string& attempt_id) const;
  // The attempt's staging directory, checked: the task is leased under it.
  Result<std::string> LiveStagingDir(int64_t task_id, const std::string& attempt_id);
  // Removes what the staging area holds for attempts that can no longer
  // complete (every attempt of a task that is not leased, the earlier ones
  // of a task that is), of one task or of all. An upload of such an attempt
  // still arriving is refused at its next bytes: it no longer owns its part.
  // Returns how many attempts' directories went.
  int64_t DropStaleStaging(std::optional<int64_t> task_id);
  // Forgets the verified digests and upload owners under a staging path.
  void ForgetStaged(const std::string& prefix);

  bool read_only_ = false;
  std::unique_ptr<db::Store> store_;
  std::string data_dir_;
  CoordinatorOptions options_;
  std::map<int64_t, std::shared_ptr<const BatchPlan>> plans_;  // by batch id
  // Metrics kept in memory since start.
  std::map<std::string, int64_t> matches_by_outcome_;
  std::map<std::string, std::pair<double, int64_t>> durations_;  // kind -> (sum s, count)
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
  int64_t uploads_resumed_ = 0;  // stored whole by a resumption
  int64_t bytes_resumed_ = 0;    // bytes those did not need to send again
  int64_t parts_received_ = 0;   // partial uploads of files still being written
  int64_t bytes_in_parts_ = 0;   // their bytes
  int64_t bytes_reread_ = 0;     // bytes of parts hashed again for a final upload
  int64_t staged_attempts_dropped_ = 0;
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_COORDINATOR_H_
