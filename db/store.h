// Store: the kickoff database's API (batches, tasks, results, artifacts,
// dataset shards, models) on top of one Database.
//
// Every state change is one transaction: it happens entirely or not at all.
// Times are Unix milliseconds handed in by the caller (the store has no
// clock), so tests drive leases and expiry directly. A completion, heartbeat
// or release is accepted only with the task's current attempt id; anything
// else is FailedPrecondition ("stale attempt") and changes nothing. Only the
// coordinator owns a Store; it is used from one thread at a time.
#ifndef KICKOFF_DB_STORE_H_
#define KICKOFF_DB_STORE_H_

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/enums.h"
#include "core/status.h"
#include "db/database.h"

namespace kickoff::db {

struct NewTask {
  TaskKind kind = TaskKind::kMatch;
  int64_t seq = 0;  // unique per batch and kind: the order tasks are leased in
  int64_t priority = 0;
  std::string payload = "{}";
  int64_t max_attempts = 3;
  bool in_test = false;  // a match of the batch's sequential test
};

struct NewBatch {
  std::string name;
  std::optional<std::string> label;
  std::string spec = "{}";    // JSON as submitted
  std::string teams = "{}";   // JSON of the registry it was validated against
  std::string server = "{}";  // JSON of the server profile
  std::vector<NewTask> tasks;
};

struct BatchRow {
  int64_t id = 0;
  std::string name;
  std::optional<std::string> label;
  std::string spec;
  std::string teams;
  std::string server;
  int64_t created_at = 0;
  std::optional<int64_t> finished_at;
  std::optional<int64_t> cancelled_at;
};

struct TaskRow {
  int64_t id = 0;
  int64_t batch_id = 0;
  int64_t seq = 0;
  TaskKind kind = TaskKind::kMatch;
  TaskState state = TaskState::kQueued;
  int64_t priority = 0;
  std::string payload;
  int64_t attempts = 0;
  int64_t max_attempts = 0;
  std::optional<std::string> lease_owner;
  std::optional<std::string> attempt_id;
  std::optional<int64_t> lease_expires_at;
  std::optional<std::string> last_error;
  int64_t created_at = 0;
  int64_t updated_at = 0;
  std::optional<int64_t> started_at;
  std::optional<int64_t> finished_at;
  bool in_test = false;
  // The attempt whose completion was stored last, and the state it left the
  // task in (0008_completed_attempt.sql).
  std::optional<std::string> completed_attempt;
  std::optional<std::string> completed_state;
};

// Task counts of one batch, by kind and state.
struct Progress {
  std::array<std::array<int64_t, kTaskStateCount>, 3> counts{};  // [kind][state]
  int64_t Count(TaskKind k, TaskState s) const {
    return counts[static_cast<size_t>(k)][static_cast<size_t>(s)];
  }
  int64_t Total(TaskKind k) const;
  int64_t Total() const;
};

struct MatchResultRow {
  int64_t task_id = 0;
  int64_t batch_id = 0;
  std::string left_team;
  std::string right_team;
  std::optional<int64_t> left_score;
  std::optional<int64_t> right_score;
  std::optional<int64_t> left_penalty;
  std::optional<int64_t> right_penalty;
  MatchOutcome outcome = MatchOutcome::kCompleted;
  std::string validity = "{}";
  std::string timings = "{}";
  std::string provenance = "{}";
  std::string exit_status = "{}";
  int64_t created_at = 0;
};

struct ArtifactRow {
  int64_t task_id = 0;
  std::string name;
  int64_t size = 0;
  std::string sha256;
  std::string path;  // relative to DATA, or with location "shared" to the artifact root
  int64_t created_at = 0;
  std::string location = "data";    // "data" or "shared"
  std::string verified = "digest";  // "digest", "size" or "mismatch" (0007_shared_artifacts.sql)
};

struct ShardRow {
  int64_t task_id = 0;
  int64_t batch_id = 0;
  std::string team;
  FeatureLevel level = FeatureLevel::kLow;
  int64_t samples = 0;
  std::string path;
  int64_t created_at = 0;
  Sampling sampling = Sampling::kPass;
};

struct ModelRow {
  int64_t task_id = 0;
  int64_t batch_id = 0;
  std::string team;
  FeatureLevel level = FeatureLevel::kLow;
  int64_t samples = 0;
  std::string metrics = "{}";
  std::string path;
  int64_t created_at = 0;
  Sampling sampling = Sampling::kPass;
};

struct LeaseRequest {
  std::string worker;
  std::vector<TaskKind> kinds;  // what the worker can run
  int64_t slots = 1;            // how many tasks it takes at most
  int64_t now = 0;
  int64_t lease_ms = 60'000;
};

// A worker's report on one attempt. On success the task is done and every
// row below is stored. On failure the task goes back to the queue while
// attempts remain, else it is failed; a failed task keeps match_result (the
// last attempt's outcome) but no artifacts, shards or models.
struct Completion {
  int64_t task_id = 0;
  std::string attempt_id;
  bool success = true;
  std::string error;  // why it failed; empty on success
  int64_t now = 0;
  std::optional<MatchResultRow> match_result;  // task_id/batch_id/created_at are filled in
  std::vector<ArtifactRow> artifacts;          // task_id/created_at are filled in
  std::vector<ShardRow> shards;                // task_id/batch_id/created_at are filled in
  std::vector<ModelRow> models;                // task_id/batch_id/created_at are filled in
};

class Store {
 public:
  // Opens path (":memory:" for tests) and migrates it to the latest schema.
  static Result<std::unique_ptr<Store>> Open(const std::string& path,
                                             Database::Sync sync = Database::Sync::kFull);
  // Opens an existing database for reading only; FailedPrecondition when its
  // schema is not the latest (a kickoffd of this version migrates it).
  static Result<std::unique_ptr<Store>> OpenReadOnly(const std::string& path);
  // Wraps an open, migrated database.
  explicit Store(std::unique_ptr<Database> db);
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  Database& database() { return *db_; }

  // Creates a batch with its tasks, all queued. Returns the batch id.
  Result<int64_t> CreateBatch(const NewBatch& batch, int64_t now);
  // Adds queued tasks to an existing batch that is not cancelled (follow-up
  // tasks), reopening it if it had finished. A task whose kind and seq the
  // batch already has is left as it is, so that planning a step again adds
  // nothing. Returns how many were added.
  Result<int64_t> EnqueueTasks(int64_t batch_id, const std::vector<NewTask>& tasks, int64_t now);

  // Leases up to req.slots queued tasks of req.kinds, highest priority first,
  // then in creation order. Each leased task gets a fresh attempt id.
  Result<std::vector<TaskRow>> LeaseTasks(const LeaseRequest& req);
  // Extends a lease to now + lease_ms. Cancelled when the task was cancelled.
  Status Heartbeat(int64_t task_id, const std::string& attempt_id, int64_t now, int64_t lease_ms);
  // Heartbeat for each (task, attempt) in one transaction: a worker's every
  // lease at once. The status of each, in order: Ok when renewed, else what
  // Heartbeat would answer (Cancelled, FailedPrecondition, NotFound); only a
  // fault of the store itself fails the whole.
  Result<std::vector<Status>> RenewLeases(
      const std::vector<std::pair<int64_t, std::string>>& leases, int64_t now, int64_t lease_ms);
  // Applies a completion; returns the task's new state (done, queued, failed).
  Result<TaskState> Complete(const Completion& c);
  // Gives a lease back without spending an attempt (a worker that stops).
  Status Release(int64_t task_id, const std::string& attempt_id, int64_t now);
  // Requeues (or fails, when the budget is spent) every lease expired by now.
  // Returns the ids of the affected tasks.
  Result<std::vector<int64_t>> ExpireLeases(int64_t now);

  // Cancels every queued or leased task of the batch. Returns how many.
  Result<int64_t> CancelBatch(int64_t batch_id, int64_t now);
  // Queues the batch's failed tasks again with a fresh attempt budget (but
  // not those of its sequential test once the test is decided).
  Result<int64_t> RetryFailed(int64_t batch_id, int64_t now);
  // Records the decision of the batch's sequential test (JSON), unless it
  // has one, and makes its queued test tasks not_needed; from then on a test
  // task that would go back to the queue (a failed attempt, an expired or
  // given-back lease, a retry) is not_needed instead. Returns whether this
  // call recorded the decision.
  Result<bool> DecideSequential(int64_t batch_id, const std::string& decision, int64_t now);
  // The decision recorded for the batch, if any.
  Result<std::optional<std::string>> GetSequentialDecision(int64_t batch_id);

  Result<BatchRow> GetBatch(int64_t batch_id);
  // Newest first; label filters when given; limit <= 0 means all.
  Result<std::vector<BatchRow>> ListBatches(const std::optional<std::string>& label, int64_t limit);
  Result<TaskRow> GetTask(int64_t task_id);
  Result<std::vector<TaskRow>> ListTasks(int64_t batch_id, std::optional<TaskKind> kind);
  Result<Progress> GetProgress(int64_t batch_id);
  // Whether the batch has a task of `kind` (queued or leased only, when
  // open_only): one indexed lookup that stops at the first, where
  // GetProgress counts every task of the batch.
  Result<bool> HasTask(int64_t batch_id, TaskKind kind, bool open_only);
  Result<std::vector<MatchResultRow>> ListMatchResults(int64_t batch_id);
  // A match task's row of the dashboard's results table: the task, the
  // teams and seed of its payload, its result's outcome and scores, and
  // the worker, port and detail of its provenance (json_extract in SQLite:
  // nothing else of the payload or provenance is read).
  struct BriefMatch {
    int64_t task_id = 0, seq = 0, attempts = 0;
    TaskState state = TaskState::kQueued;
    std::optional<int64_t> started_at, finished_at;
    std::optional<std::string> last_error;
    std::string left, right;
    int64_t seed = 0;
    std::optional<MatchOutcome> outcome;
    std::optional<int64_t> left_score, right_score, left_penalty, right_penalty, port;
    std::optional<std::string> worker, detail;
  };
  Result<std::vector<BriefMatch>> ListBriefMatches(int64_t batch_id);
  // The result of one match task; nullopt while it has none.
  Result<std::optional<MatchResultRow>> GetMatchResult(int64_t task_id);
  Result<std::vector<ArtifactRow>> ListArtifacts(int64_t task_id);
  // Shared artifacts whose digest is still to be checked (verified "size"),
  // oldest first, at most `limit`.
  Result<std::vector<ArtifactRow>> ListUnverified(int64_t limit);
  // Records what hashing a shared artifact found: "digest" or "mismatch".
  Status SetVerified(int64_t task_id, const std::string& name, const std::string& verified);
  Result<std::vector<ShardRow>> ListShards(const std::optional<std::string>& team,
                                           std::optional<FeatureLevel> level,
                                           std::optional<int64_t> batch_id = std::nullopt);
  Result<std::vector<ModelRow>> ListModels(const std::optional<std::string>& team);

  // When the batch's first match started and its last finished, and how many
  // matches are done: for rates and ETAs.
  struct MatchTimes {
    std::optional<int64_t> first_started;
    std::optional<int64_t> last_finished;
    int64_t done = 0;
  };
  Result<MatchTimes> GetMatchTimes(int64_t batch_id);
  // Task counts of every batch together.
  Result<Progress> GetTotalProgress();
  // Stored match results by outcome name.
  Result<std::vector<std::pair<std::string, int64_t>>> CountOutcomes();

 private:
  // Returns how many were inserted; with if_absent a task whose kind and seq
  // the batch already has is left as it is (without, it is an error).
  Result<int64_t> InsertTasks(int64_t batch_id, const std::vector<NewTask>& tasks, int64_t now,
                              bool if_absent);
  // Sets the batch's finished_at when none of its tasks can change any more.
  Status MaybeFinishBatch(int64_t batch_id, int64_t now);
  // Queued test tasks of a batch whose test is decided become not_needed
  // (only task_id's, when given).
  Status StopNotNeeded(int64_t batch_id, std::optional<int64_t> task_id, int64_t now);
  // A successful completion's artifact, shard and model rows, in the
  // completion's transaction.
  Status InsertOutputs(const Completion& c, int64_t batch_id);
  // The task if it is leased under attempt_id; FailedPrecondition otherwise.
  Result<TaskRow> CheckAttempt(int64_t task_id, const std::string& attempt_id);
  std::string NewAttemptId(int64_t task_id, int64_t attempt);

  std::unique_ptr<Database> db_;
  std::mt19937_64 rng_;
};

}  // namespace kickoff::db

#endif  // KICKOFF_DB_STORE_H_
