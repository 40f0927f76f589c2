// The messages between a worker and the coordinator, as types.
//
// Each message is read from JSON that came from another process with
// FromJson, which checks every member with the strict reader (ObjectReader)
// and names the JSON pointer of every problem: "<source>: /tasks/2/id: must be
// an integer, not string". Nothing is read from outside JSON with
// operator[], at(), get<>() or value(). ToJson writes the same shape.
//
// Free-form parts that only people read (a match's validity evidence,
// timings, provenance, exit statuses; a log's damage report and pass
// statistics) stay JSON objects, bounded by the parser's depth limit.
//
//   POST /v1/lease                 LeaseRequest  -> LeaseReply (LeasedTask...)
//   POST /v1/tasks/ID/heartbeat    AttemptRef    -> HeartbeatReply
//   POST /v1/heartbeat             WorkerHeartbeat -> WorkerHeartbeatReply (every lease at once)
//   POST /v1/tasks/ID/release      AttemptRef
//   POST /v1/tasks/ID/complete     Completion (+ MatchResult / ExtractResult / TrainResult)
//   GET  /v1/tasks/ID/uploads/NAME UploadState
//   PUT  /v1/tasks/ID/artifacts/NAME?...&partial=1  -> PartReceived
//
// And what kickoffd answers the CLI (the read API). These views are read
// without refusing unknown keys, so that a newer kickoffd can add to them:
//
//   POST /v1/batches               -> Submitted
//   GET  /v1/batches               -> BatchList (BatchRow...)
//   GET  /v1/batches/ID            -> BatchStatus
//   POST /v1/batches/ID/cancel     -> BatchChanged (cancelled_tasks)
//   POST /v1/batches/ID/retry      -> BatchChanged (requeued_tasks)
//   GET  /v1/batches/ID/results    -> BatchResults (MatchRow...)
//   GET  /v1/datasets              -> DatasetList (DatasetSum..., ShardListed...)
//   GET  /v1/models                -> ModelList (ModelListed...)
#ifndef KICKOFF_CORE_MESSAGES_H_
#define KICKOFF_CORE_MESSAGES_H_

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/enums.h"
#include "core/status.h"
#include "core/strict_json.h"

namespace kickoff::msg {

struct LeaseRequest {
  std::string worker;
  std::vector<TaskKind> kinds;  // each kind once
  int64_t slots = 0;            // 0 to 256

  nlohmann::json ToJson() const;
  static Result<LeaseRequest> FromJson(const nlohmann::json& j, std::string_view source);
};

struct LeasedTask {
  int64_t id = 0;
  int64_t batch = 0;
  TaskKind kind = TaskKind::kMatch;
  int64_t attempt = 0;
  std::string attempt_id;
  int64_t lease_expires_at = 0;
  nlohmann::json payload =
      nlohmann::json::object();  // read as its kind's type (core/task_payloads.h)

  nlohmann::json ToJson() const;
};

// A task of a lease reply that could not be read. When its id and attempt
// are known (and not those of another task of the reply), the worker reports
// it failed with `reason`; otherwise its lease expires.
struct RefusedTask {
  std::optional<int64_t> id;
  std::string attempt_id;  // empty when unknown
  bool reportable = false;
  std::string reason;
};

struct LeaseReply {
  std::vector<LeasedTask> tasks;
  int64_t lease_ms = 0;
  std::vector<RefusedTask> refused;  // FromJson only

  nlohmann::json ToJson() const;
  // Fails when the reply itself cannot be read (not an object, `tasks` not an
  // array, `lease_ms` not a positive integer). A task that cannot be read, or
  // repeats the id or attempt of an earlier one, goes to `refused`.
  static Result<LeaseReply> FromJson(const nlohmann::json& j, std::string_view source);
};

// {"attempt_id": ...}: heartbeats and releases.
struct AttemptRef {
  std::string attempt_id;

  nlohmann::json ToJson() const;
  static Result<AttemptRef> FromJson(const nlohmann::json& j, std::string_view source);
};

struct HeartbeatReply {
  int64_t lease_ms = 0;

  nlohmann::json ToJson() const;
  static Result<HeartbeatReply> FromJson(const nlohmann::json& j, std::string_view source);
};

// A lease a worker holds: its task and attempt.
struct LeaseRef {
  int64_t task = 0;
  std::string attempt_id;
};

// Every lease of one worker, renewed in one request and one transaction
// (POST /v1/heartbeat), in place of a heartbeat per task.
struct WorkerHeartbeat {
  static constexpr size_t kMaxLeases = 4096;

  std::string worker;            // not empty
  std::vector<LeaseRef> leases;  // at most kMaxLeases, each task once

  nlohmann::json ToJson() const;
  static Result<WorkerHeartbeat> FromJson(const nlohmann::json& j, std::string_view source);
};

// A lease of a WorkerHeartbeat that was not renewed, and why: "gone" (its
// batch was cancelled), "conflict" (not leased under that attempt any more),
// "not_found" (no such task): the codes of the single heartbeat's 410, 409
// and 404.
struct LeaseRefusal {
  int64_t task = 0;
  std::string error;
  std::string detail;

  StatusCode code() const;
  // error for a heartbeat's refusal status; nullopt for any other code.
  static std::optional<std::string> ErrorOf(StatusCode code);
};

struct WorkerHeartbeatReply {
  int64_t lease_ms = 0;
  std::vector<int64_t> renewed;
  std::vector<LeaseRefusal> refused;

  nlohmann::json ToJson() const;
  static Result<WorkerHeartbeatReply> FromJson(const nlohmann::json& j, std::string_view source);
};

// An artifact a worker wrote into the shared artifact root (kickoffd and the
// worker both run with --artifact-root DIR) instead of uploading it: its
// path relative to the root (b<batch>/t<task>/<attempt>/<name>, which
// kickoffd checks), its size and its sha256.
struct SharedArtifact {
  std::string name;
  std::string path;
  int64_t size = 0;
  std::string sha256;

  nlohmann::json ToJson() const;
};

struct Completion {
  static constexpr size_t kMaxSharedArtifacts = 256;

  std::string attempt_id;
  bool success = false;
  std::string error;
  std::vector<std::string> artifacts;    // uploaded under the attempt
  std::optional<nlohmann::json> result;  // read by the task kind's result type
  // Written into the shared artifact root ("shared_artifacts"); no name is
  // both uploaded and shared.
  std::vector<SharedArtifact> shared_artifacts;

  nlohmann::json ToJson() const;
  static Result<Completion> FromJson(const nlohmann::json& j, std::string_view source);
};

// A match task's result (architecture.md §6 step 5).
struct MatchResult {
  MatchOutcome outcome = MatchOutcome::kCompleted;
  std::optional<int64_t> left_score, right_score;      // both or neither, >= 0
  std::optional<int64_t> left_penalty, right_penalty;  // both or neither, >= 0
  nlohmann::json validity = nlohmann::json::object();
  nlohmann::json timings = nlohmann::json::object();
  nlohmann::json provenance = nlohmann::json::object();
  nlohmann::json exit_status = nlohmann::json::object();

  nlohmann::json ToJson() const;
  // Errors are added to diag at pointer (e.g. "/result").
  static std::optional<MatchResult> FromJson(const nlohmann::json& j, const std::string& pointer,
                                             Diagnostics& diag);
};

struct ShardResult {
  std::string team;  // the registry name
  FeatureLevel level = FeatureLevel::kLow;
  Sampling sampling = Sampling::kPass;  // "sampling", optional ("pass")
  std::string artifact;
  int64_t samples = 0;  // >= 0
};

// An extract task's result.
struct ExtractResult {
  std::vector<ShardResult> shards;
  nlohmann::json log = nlohmann::json::object();    // id, left, right, damage
  nlohmann::json stats = nlohmann::json::object();  // pass statistics

  nlohmann::json ToJson() const;
  static std::optional<ExtractResult> FromJson(const nlohmann::json& j, const std::string& pointer,
                                               Diagnostics& diag);
};

// A train task's result: {"model": {"artifact", "samples", "metrics"}}, where
// metrics has numbers top1 and top2 and whatever else the trainer reports.
struct TrainResult {
  std::string artifact;
  int64_t samples = 0;  // >= 0
  double top1 = 0, top2 = 0;
  nlohmann::json metrics = nlohmann::json::object();

  nlohmann::json ToJson() const;
  static std::optional<TrainResult> FromJson(const nlohmann::json& j, const std::string& pointer,
                                             Diagnostics& diag);
};

// GET /v1/health: {"ok": true}, with the id of kickoffd's shared artifact
// root when it has one (core/artifact_root.h).
struct Health {
  bool ok = false;
  std::string artifact_root;  // "" without one

  static Result<Health> FromJson(const nlohmann::json& j, std::string_view source);
};

// GET /v1/tasks/ID/artifacts/NAME?info=1: where a stored artifact is.
// location "data" (uploaded, under kickoffd's data directory) or "shared"
// (path relative to the shared artifact root). verified: "digest" (kickoffd
// hashed it), "size" (only its size checked so far), "mismatch" (its bytes
// no longer have the recorded sha256).
struct ArtifactInfo {
  std::string name;
  int64_t size = 0;
  std::string sha256;
  std::string location;
  std::string path;  // for "shared"
  std::string verified;

  nlohmann::json ToJson() const;
  static Result<ArtifactInfo> FromJson(const nlohmann::json& j, std::string_view source);
};

// What the coordinator holds of an artifact upload.
struct UploadState {
  std::string name;
  int64_t received = 0;
  bool complete = false;
  std::string sha256;  // when complete

  nlohmann::json ToJson() const;
  static Result<UploadState> FromJson(const nlohmann::json& j, std::string_view source);
};

// The reply to a partial upload: what the coordinator holds of the file now.
struct PartReceived {
  int64_t received = 0;

  nlohmann::json ToJson() const;
  static Result<PartReceived> FromJson(const nlohmann::json& j, std::string_view source);
};

// POST /v1/ui/codes: a one-time code that opens the dashboard
// (GET /ui/login?code=CODE), good for expires_in_seconds.
struct UiCode {
  std::string code;  // 32 lowercase hex digits
  int64_t expires_in_seconds = 0;

  nlohmann::json ToJson() const;
  static Result<UiCode> FromJson(const nlohmann::json& j, std::string_view source);
};

// ---- The read API ----

struct Submitted {
  int64_t id = 0;
  std::string name;
  int64_t matches = 0;
  std::optional<std::string> label;

  nlohmann::json ToJson() const;
  static Result<Submitted> FromJson(const nlohmann::json& j, std::string_view source);
};

struct BatchRow {
  int64_t id = 0;
  std::string name;
  std::optional<std::string> label;
  int64_t created_at = 0;
  std::optional<int64_t> finished_at;
  bool cancelled = false;
  int64_t matches = 0;          // queued so far
  int64_t matches_planned = 0;  // with the matches after training
  int64_t matches_done = 0;
  int64_t matches_failed = 0;
  // As in BatchStatus: none before a match is done.
  std::optional<double> matches_per_hour, eta_seconds;
  bool null_test = false;  // its spec says "null_test" (core/batch_spec.h)

  // "cancelled", "finished" or "running".
  std::string State() const;
};

struct BatchList {
  std::vector<BatchRow> batches;  // newest first

  nlohmann::json ToJson() const;
  static Result<BatchList> FromJson(const nlohmann::json& j, std::string_view source);
};

// The tasks of one kind of a batch, by state.
struct TaskCounts {
  int64_t queued = 0, leased = 0, done = 0, failed = 0, cancelled = 0, not_needed = 0;

  int64_t Total() const { return queued + leased + done + failed + cancelled + not_needed; }
};

// A batch's sequential test as it stands (core/sequential_spec.h,
// analysis/sprt.h): in BatchStatus when the batch has one.
struct SequentialView {
  struct Estimate {
    double value = 0, low = 0, high = 0;  // and its 95% interval
  };
  std::string test;  // "head_to_head" or "common_opponents"
  std::string candidate, baseline;
  std::string model;      // "pentanomial", "trinomial" or "normal"
  std::string elo_model;  // head to head: "logistic" or "normalized"
  double h0 = 0, h1 = 0;  // elo0 and elo1, or goals0 and goals1
  double alpha = 0, beta = 0;
  double llr = 0, lower = 0, upper = 0;
  int64_t units = 0, units_planned = 0;
  int64_t matches_counted = 0, matches_planned = 0;
  // The test's matches played to a result (completed), in units or not;
  // nullopt from a kickoffd that does not send it.
  std::optional<int64_t> matches_completed;
  // Head to head: the units' scores (3 or 5 bins, lowest first), the
  // matches' results from the candidate's side, Elo and normalised Elo.
  std::vector<int64_t> counts;
  int64_t wins = 0, draws = 0, losses = 0;
  Estimate elo, nelo;
  double los = 0.5;
  // Common opponents: the change in goal difference per match.
  Estimate goals;
  // "H0" or "H1" once decided, "inconclusive" when the batch ended without
  // a decision, "" while it runs; with the figures it was decided on.
  std::string verdict;
  std::optional<double> decision_llr;
  std::optional<int64_t> decision_units, decision_matches;
  // The LLR after each unit counted (llr_path[k - 1]: after k units).
  std::vector<double> llr_path;

  nlohmann::json ToJson() const;
  static std::optional<SequentialView> FromJson(const nlohmann::json& j, const std::string& pointer,
                                                Diagnostics& diag);
};

// What a batch plays on, as stored with it, for telling setups apart
// (`kickoff report sprt` names the last null test of the same one): the
// server profile's name and ServerDigest, and the ProgramDigest of each
// team that plays (core/server_spec.h, core/team_spec.h).
struct BatchSetup {
  std::string server_profile;
  std::string server_digest;
  std::map<std::string, std::string> programs;  // by registry name
};

struct BatchStatus {
  int64_t id = 0;
  std::string name;
  std::optional<std::string> label;
  int64_t created_at = 0;
  std::optional<int64_t> finished_at, cancelled_at;
  std::string state;  // "running", "finished" or "cancelled"
  TaskCounts match_tasks, extract_tasks, train_tasks;
  struct Matches {
    int64_t total = 0;  // queued so far
    int64_t done = 0, failed = 0, cancelled = 0;
    int64_t planned = 0;  // with the matches after training
    int64_t waiting_for_training = 0;
    int64_t not_played = 0;  // after training, never to be queued
    int64_t not_needed = 0;  // stopped by the sequential test's decision
  } matches;
  std::optional<double> matches_per_hour, eta_seconds;
  std::optional<SequentialView> sequential;
  std::optional<BatchSetup> setup;                 // none from a kickoffd older than it
  nlohmann::json spec = nlohmann::json::object();  // as stored; ParseBatchSpec reads it

  nlohmann::json ToJson() const;
  static Result<BatchStatus> FromJson(const nlohmann::json& j, std::string_view source);
};

// Cancel ("cancelled_tasks") and retry ("requeued_tasks").
struct BatchChanged {
  int64_t id = 0;
  int64_t tasks = 0;

  nlohmann::json ToJson(std::string_view key) const;
  static Result<BatchChanged> FromJson(const nlohmann::json& j, std::string_view key,
                                       std::string_view source);
};

struct StoredArtifact {
  std::string name;
  int64_t size = 0;
  std::string sha256;
  // In the shared artifact root: the path relative to it ("shared_path");
  // "" for one kickoffd keeps under its data directory.
  std::string shared_path;
};

// One match of a batch, with its result once there is one.
struct MatchRow {
  int64_t task = 0;
  int64_t index = 0;
  std::string state;  // the task's: queued, leased, done, failed, cancelled, not_needed
  int64_t attempts = 0;
  std::string left, right;
  int64_t seed = 0;
  std::optional<int64_t> duration_ms, finished_at_ms;
  std::optional<std::string> error;  // the task's last error
  // From the result:
  std::optional<std::string> outcome;
  std::optional<int64_t> left_score, right_score, left_penalty, right_penalty;
  std::optional<int64_t> port;
  std::optional<std::string> detail, worker;
  nlohmann::json validity = nlohmann::json::object();
  nlohmann::json timings = nlohmann::json::object();
  nlohmann::json provenance = nlohmann::json::object();
  std::vector<StoredArtifact> artifacts;

  bool has_result() const { return outcome.has_value(); }
};

struct BatchResults {
  int64_t batch = 0;
  std::vector<MatchRow> matches;

  nlohmann::json ToJson() const;
  static nlohmann::json RowJson(const MatchRow& m);
  static Result<BatchResults> FromJson(const nlohmann::json& j, std::string_view source);
};

// The samples of one team and level over the stored shards.
struct DatasetSum {
  std::string team;
  FeatureLevel level = FeatureLevel::kLow;
  Sampling sampling = Sampling::kPass;
  int64_t samples = 0;
  int64_t shards = 0;
  std::vector<int64_t> batches;
};

// One stored shard: an artifact of an extract task.
struct ShardListed {
  int64_t task = 0;
  int64_t batch = 0;
  std::string team;
  FeatureLevel level = FeatureLevel::kLow;
  int64_t samples = 0;
  std::string artifact;
  Sampling sampling = Sampling::kPass;
};

struct DatasetList {
  std::vector<DatasetSum> datasets;
  std::optional<std::vector<ShardListed>> shards;  // with ?shards=1

  nlohmann::json ToJson() const;
  static Result<DatasetList> FromJson(const nlohmann::json& j, std::string_view source);
};

// A trained model and what its training reported.
struct ModelListed {
  int64_t task = 0;
  int64_t batch = 0;
  std::string team;
  FeatureLevel level = FeatureLevel::kLow;
  Sampling sampling = Sampling::kPass;
  int64_t samples = 0;
  std::string artifact;
  int64_t created_at = 0;
  // From metrics: the test set's top-1 and top-2 (required) and its size
  // (metrics.split.test.samples, when there).
  double top1 = 0, top2 = 0;
  std::optional<int64_t> test_samples;
  // Also from metrics, when there (models trained before samplings lack
  // some): samples per match of the team before the cap, and the
  // baselines on the same test rows (most_frequent, nearest_teammate,
  // holder), each top-1 and top-2.
  std::optional<double> samples_per_match;
  std::map<std::string, std::pair<double, double>> baselines;
  nlohmann::json metrics = nlohmann::json::object();  // all of it, as the trainer wrote it
};

struct ModelList {
  std::vector<ModelListed> models;  // oldest first

  nlohmann::json ToJson() const;
  static Result<ModelList> FromJson(const nlohmann::json& j, std::string_view source);
};

}  // namespace kickoff::msg

#endif  // KICKOFF_CORE_MESSAGES_H_
