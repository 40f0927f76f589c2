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
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "core/match_spec.h"
#include "core/messages.h"
#include "core/sha256.h"
#include "core/status.h"
#include "db/store.h"
#include "orchestrator/artifact_staging.h"
#include "orchestrator/artifact_verifier.h"
#include "orchestrator/data_dir.h"
#include "orchestrator/sequential.h"
#include "orchestrator/shared_root.h"

namespace kickoff::orchestrator {

struct BatchPlan;       // follow_ups.h
struct FinishedMatch;   // follow_ups.h
struct PlannedMatches;  // follow_ups.h

struct CoordinatorOptions {
  int64_t lease_ms = 60'000;
  int64_t max_upload_bytes = int64_t{4} << 30;
  // A submission is expanded and stored in one transaction on kickoffd's I/O
  // thread (25-40 us per match in Release, bench api.batch_10k), so it caps how
  // long one request can keep the daemon from answering heartbeats: a few
  // seconds at 100,000. Larger studies are split into several batches.
  int64_t max_batch_matches = 100'000;
  // The shared artifact root (core/artifact_root.h), "" for none: workers
  // with the same root complete with the files they wrote there
  // ("shared_artifacts") instead of uploading them.
  std::string artifact_root;
  // Shared artifacts queued for hashing at most (artifact_verifier.h).
  size_t max_verify_queue = 100'000;
  // PRAGMA synchronous of the database (db/database.h): kFull makes a
  // completion durable against power loss before it is answered.
  db::Database::Sync sync = db::Database::Sync::kFull;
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
  // Forgets the sequential tests it follows (built from the completions it
  // has seen), so that a reader kept between requests answers from what is
  // committed now. Its batch plans stay: they are made from a batch's stored
  // spec, teams and server, which never change.
  void ForgetSequentialTests() { trackers_.clear(); }

  // POST /v1/batches: {"spec": {...}, "teams": {...}, "server": {...}, "label": "..."}.
  // The spec is validated against the registry and profile it came with, which
  // are stored with the batch. InvalidArgument messages carry JSON pointers
  // into the body ("/spec/matchups/2/rounds: ...").
  Result<nlohmann::json> Submit(const nlohmann::json& body, int64_t now_ms);
  Result<nlohmann::json> ListBatches(const std::optional<std::string>& label, int64_t last,
                                     int64_t now_ms);
  Result<nlohmann::json> ShowBatch(int64_t batch_id, int64_t now_ms);
  Result<nlohmann::json> Cancel(int64_t batch_id, int64_t now_ms);
  Result<nlohmann::json> Retry(int64_t batch_id, int64_t now_ms);
  // brief: without each row's validity, provenance, timings and artifacts
  // (the dashboard's results table of a large batch, and the reports).
  Result<nlohmann::json> Results(int64_t batch_id, bool brief = false);
  // The brief rows as the message itself (for readers in this process).
  Result<msg::BatchResults> BriefResults(int64_t batch_id);
  // One match task's row whole, as {"batch": B, "matches": [row]}.
  Result<nlohmann::json> Match(int64_t task_id);

  // POST /v1/lease: {"worker": "host-1", "kinds": ["match"], "slots": 2}.
  Result<nlohmann::json> Lease(const nlohmann::json& body, int64_t now_ms);
  // POST /v1/tasks/ID/heartbeat: {"attempt_id": "..."}.
  Status Heartbeat(int64_t task_id, const nlohmann::json& body, int64_t now_ms);
  // POST /v1/heartbeat: {"worker": "host-1", "leases": [{"task": 7, "attempt_id": "..."}]}:
  // every lease renewed in one transaction; the reply lists the renewed tasks
  // and why each other one was refused (msg::WorkerHeartbeatReply).
  Result<nlohmann::json> HeartbeatAll(const nlohmann::json& body, int64_t now_ms);
  // POST /v1/tasks/ID/release: {"attempt_id": "..."}.
  Status Release(int64_t task_id, const nlohmann::json& body, int64_t now_ms);
  // POST /v1/tasks/ID/complete: {"attempt_id", "success", "error", "result", "artifacts": [names]}.
  // The named artifacts must have been uploaded under this attempt. The
  // order of its steps, and what a crash between two of them leaves, is
  // written at its definition (coordinator.cc). A completion repeated by an
  // attempt whose completion is stored (its worker never saw the answer)
  // gets the answer the first one got, and changes nothing.
  Result<nlohmann::json> Complete(int64_t task_id, const nlohmann::json& body, int64_t now_ms);

  // Uploads of live attempts (artifact_staging.h), until a completion
  // adopts them.
  ArtifactStaging& staging() { return staging_; }
  // The stored file of an artifact, opened for reading (core/rooted_fs.h:
  // reached without links, a regular file of the recorded size with one
  // link). NotFound when the task has no such artifact or its file is gone;
  // FailedPrecondition when something else is in its place (then recorded
  // "mismatch", and logged), for a shared one whose bytes no longer have the
  // recorded sha256, or when kickoffd has no artifact root to find it in.
  Result<rooted::Opened> OpenArtifact(int64_t task_id, const std::string& name);
  // GET /v1/tasks/ID/artifacts/NAME?info=1: where the artifact is
  // (msg::ArtifactInfo).
  Result<msg::ArtifactInfo> ArtifactInfo(int64_t task_id, const std::string& name);

  // The shared artifact root, null without one.
  const SharedRoot* shared_root() const { return shared_ ? &*shared_ : nullptr; }
  // Starts hashing shared artifacts on a thread of their own (those left
  // unverified by an earlier run first). `post` runs a function on the
  // thread that uses this Coordinator (the daemon's I/O thread). Without
  // it, shared artifacts stay verified "size".
  using Post = std::function<void(std::function<void()>)>;
  void StartVerifier(Post post);
  // Ends the verifier's thread; before whatever `post` posts to goes away.
  void StopVerifier();
  // What hashing a shared artifact found, recorded (on the I/O thread).
  void RecordVerification(const ArtifactVerifier::Outcome& outcome);

  // GET /v1/datasets?team=&batch=&shards=1: samples per team and level over
  // the stored shards, and with with_shards each shard (task, artifact).
  Result<nlohmann::json> Datasets(const std::optional<std::string>& team,
                                  std::optional<int64_t> batch_id, bool with_shards);

  // GET /v1/models?team=&batch=B[,B2...]&curves=1: trained models with their
  // metrics (test top-1/top-2, sizes, baselines; with curves also the
  // learning curve and the confusion counts), oldest first.
  Result<nlohmann::json> Models(const std::optional<std::string>& team,
                                const std::vector<int64_t>& batches, bool with_curves);

  // Requeues expired leases; returns how many. Also the tick that plans
  // what failed after an earlier completion (pending_follow_ups()).
  Result<int64_t> ReapExpired(int64_t now_ms);

  // Batches whose sequential count or follow-ups failed after a completion
  // of theirs was committed, not yet planned again. A completion is answered
  // by what its commit did (the worker must not retry or undo a stored
  // completion, worker/delivery.cc), so such a failure is kept here instead
  // and planned again, with the test rebuilt from the store
  // (RecoverFollowUps), at the next completion of any task, at each
  // ReapExpired and at the next start; planning twice adds nothing.
  const std::set<int64_t>& pending_follow_ups() const { return pending_follow_ups_; }
  // Tests: called with the batch where a completion's sequential count and
  // follow-ups are planned (and planned again); an error it returns, or an
  // exception it throws, is a failure there. Empty: none.
  using FollowUpFault = std::function<Status(int64_t batch_id)>;
  void InjectFollowUpFault(FollowUpFault fault) { follow_up_fault_ = std::move(fault); }
  // Prometheus text exposition.
  std::string Metrics();

  const CoordinatorOptions& options() const { return options_; }
  db::Store& store() { return *store_; }

 private:
  // A match task's row of the results (its result, when it has one).
  Result<msg::MatchRow> RowOf(const db::TaskRow& t, const db::MatchResultRow* result);
  Coordinator(std::unique_ptr<db::Store> store, std::string data_dir, CoordinatorOptions options);
  // A batch's spec, registry and server profile, parsed once and kept (they
  // do not change); null when the stored spec is not one this version reads.
  Result<std::shared_ptr<const BatchPlan>> PlanOf(const db::BatchRow& b);
  // The batch's matches, planned and queued (follow_ups.h, Planned).
  PlannedMatches PlannedMatchesOf(const db::BatchRow& b, int64_t queued);
  // Queues what follows from `finished` (matches whose results were just
  // stored) and from the batch's phases (follow_ups.h).
  // False when neither training nor the matches after it can be due for the
  // batch (without counting its tasks).
  Result<bool> TrainingMayBeDue(int64_t batch_id);
  Status PlanFollowUps(int64_t batch_id, const std::vector<FinishedMatch>& finished,
                       int64_t now_ms);
  // After a completion is committed: the sequential count (when the task
  // is done) and the follow-ups; never fails (pending_follow_ups()).
  void AfterCommit(const db::TaskRow& task, const db::Completion& c, TaskState next,
                   const std::vector<FinishedMatch>& finished, int64_t now_ms);
  // RecoverFollowUps for each pending batch, the test rebuilt from the
  // store; those that fail again stay pending.
  void RetryPendingFollowUps(int64_t now_ms);
  // At start: the follow-ups of every completed match of the batch that has
  // none, in case kickoffd stopped between a completion and its follow-ups.
  Status RecoverFollowUps(int64_t batch_id, int64_t now_ms);
  // The batch's sequential test (sequential.h), null when it has none: built
  // once from the stored results in the order their matches completed, then
  // kept up to date. A decision the replay finds and the store lacks (kickoffd
  // stopped between a completion and its decision) is recorded then.
  Result<SequentialTracker*> TrackerOf(const db::BatchRow& b, int64_t now_ms);
  // Counts a completed match in its batch's test, and records the decision
  // when this match brings it (coordinator_sequential.cc).
  Status TrackSequential(int64_t batch_id, const MatchSpec& match, const db::MatchResultRow& r,
                         int64_t now_ms);
  // The test's view for ShowBatch; nullopt when the batch has none.
  Result<std::optional<msg::SequentialView>> SequentialViewOf(const db::BatchRow& b,
                                                              int64_t now_ms);
  // A successful completion's artifacts: its staged uploads adopted, its
  // shared ones checked, the paths of its shards and models set
  // (coordinator_shared.cc).
  Status AdoptArtifacts(const db::TaskRow& task, const msg::Completion& in, db::Completion& c,
                        int64_t now_ms);
  // After the completion is stored: its uploads moved into place
  // (ArtifactStaging::Adopt), the staging area and the shared root's other
  // attempts cleared, the shared artifacts queued for hashing.
  void ArtifactsStored(const db::TaskRow& task, const msg::Completion& in, const db::Completion& c,
                       TaskState next);
  // A completion's shared artifacts checked (shared_root.h) into rows, or
  // why they are refused.
  Result<std::vector<db::ArtifactRow>> CheckShared(const db::TaskRow& task,
                                                   const msg::Completion& in, int64_t now_ms);
  // Which attempts of a task keep their directories in the shared root.
  SharedRoot::Keep SharedKeep();
  // The shared directories of a task's attempts that can no longer complete go.
  void DropStaleShared(int64_t task_id);
  // Queues a recorded shared artifact for hashing.
  void QueueVerification(const db::ArtifactRow& row);
  // The metrics of the shared root (coordinator_shared.cc).
  void SharedMetrics(std::ostream& out);
  // The metrics of a stored completion.
  void CountCompletion(const db::TaskRow& task, const db::Completion& c, int64_t now_ms);
  // The shard rows an extract task's completion reports.
  Result<db::ModelRow> ModelOfResult(const db::TaskRow& task, const nlohmann::json* result,
                                     const std::vector<std::string>& artifacts);
  Result<std::vector<db::ShardRow>> ShardsOfResult(const db::TaskRow& task,
                                                   const nlohmann::json* result,
                                                   const std::vector<std::string>& artifacts);

  bool read_only_ = false;
  std::unique_ptr<db::Store> store_;
  DataDir dir_;
  CoordinatorOptions options_;
  ArtifactStaging staging_;
  std::optional<SharedRoot> shared_;
  std::unique_ptr<ArtifactVerifier> verifier_;
  struct SharedCounters {
    int64_t recorded = 0;
    int64_t digest = 0;
    int64_t mismatch = 0;
    int64_t unreadable = 0;
  } shared_counters_;
  std::map<int64_t, std::shared_ptr<const BatchPlan>> plans_;       // by batch id
  std::map<int64_t, std::unique_ptr<SequentialTracker>> trackers_;  // by batch id
  std::set<int64_t> pending_follow_ups_;
  FollowUpFault follow_up_fault_;
  // Metrics kept in memory since start.
  std::map<std::string, int64_t> matches_by_outcome_;
  std::map<std::string, std::pair<double, int64_t>> durations_;  // kind -> (sum s, count)
};

}  // namespace kickoff::orchestrator

#endif  // KICKOFF_ORCHESTRATOR_COORDINATOR_H_
