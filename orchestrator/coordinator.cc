#include "orchestrator/coordinator.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/batch_spec.h"
#include "core/clock.h"
#include "core/failpoint.h"
#include "core/match_spec.h"
#include "core/messages.h"
#include "core/names.h"
#include "core/server_spec.h"
#include "core/sha256.h"
#include "core/strict_json.h"
#include "core/task_payloads.h"
#include "core/team_spec.h"
#include "orchestrator/follow_ups.h"
#include "orchestrator/stored_payload.h"

namespace kickoff::orchestrator {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// "spec: /matchups/0/rounds: ..." -> "/spec/matchups/0/rounds: ...", one
// line at a time: errors of a part of the body point into the body. Part
// "body" is the body itself: "body: /x: ..." -> "/x: ...".
Status Rebase(const Status& s, const std::string& part) {
  if (s.ok()) {
    return s;
  }
  std::istringstream in(s.message());
  std::string line, out;
  const std::string prefix = part + ": ";
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) {
      std::string rest = line.substr(prefix.size());
      if (part == "body") {
        line = rest;
      } else {
        line = rest.rfind("/: ", 0) == 0 ? "/" + part + ": " + rest.substr(3) : "/" + part + rest;
      }
    }
    out += (out.empty() ? "" : "\n") + line;
  }
  return Status(s.code(), out);
}

Result<std::string> AttemptOf(const json& body) {
  Result<msg::AttemptRef> a = msg::AttemptRef::FromJson(body, "body");
  if (!a.ok()) {
    return Rebase(a.status(), "body");
  }
  return a->attempt_id;
}

}  // namespace

Coordinator::Coordinator(std::unique_ptr<db::Store> store, std::string data_dir,
                         CoordinatorOptions options)
    : store_(std::move(store)),
      dir_(std::move(data_dir)),
      options_(options),
      staging_(dir_, options.max_upload_bytes,
               [this](int64_t task_id) -> Result<std::optional<std::string>> {
                 KICKOFF_ASSIGN_OR_RETURN(db::TaskRow t, store_->GetTask(task_id));
                 if (t.state != TaskState::kLeased) {
                   return std::optional<std::string>();
                 }
                 return t.attempt_id;
               }) {}

Result<std::unique_ptr<Coordinator>> Coordinator::Open(const std::string& data_dir,
                                                       CoordinatorOptions options) {
  const DataDir dir(data_dir);
  std::error_code ec;
  // A new artifacts directory is the owner's alone (logs and models are the
  // team's work; downloads go through the API with the token).
  const bool fresh = !fs::exists(dir.Artifacts(), ec);
  fs::create_directories(dir.Staging(), ec);
  if (!ec && fresh) {
    fs::permissions(dir.Artifacts(), fs::perms::owner_all, ec);
  }
  if (ec) {
    return Status::IoError(dir.Artifacts() + ": " + ec.message());
  }
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<db::Store> store,
                           db::Store::Open(dir.Database(), options.sync));
  std::unique_ptr<Coordinator> c(new Coordinator(std::move(store), data_dir, options));
  // A completion is committed before its follow-ups are queued: a daemon that
  // died in between queues them now (the store keeps the tasks a batch has).
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::BatchRow> batches,
                           c->store_->ListBatches(std::nullopt, 0));
  for (const db::BatchRow& b : batches) {
    KICKOFF_RETURN_IF_ERROR(c->RecoverFollowUps(b.id, NowMs())
                                .WithPrefix("follow-ups of batch " + std::to_string(b.id)));
  }
  // Uploads of completions committed before a crash let them move into
  // place go there now (step 4 of Complete); then the parts of attempts that
  // expired, were given back or cancelled while the daemon was down, or
  // before it dropped them itself.
  const int64_t moved = c->staging_.RollForward(
      [&c](int64_t task_id, const std::string& attempt) -> std::optional<std::vector<std::string>> {
        Result<db::TaskRow> t = c->store_->GetTask(task_id);
        if (!t.ok() || t->completed_attempt != attempt || t->state != TaskState::kDone) {
          return std::nullopt;
        }
        Result<std::vector<db::ArtifactRow>> arts = c->store_->ListArtifacts(task_id);
        if (!arts.ok()) {
          return std::nullopt;
        }
        std::vector<std::string> names;
        for (const db::ArtifactRow& a : *arts) {
          if (a.location == "data") {
            names.push_back(a.name);
          }
        }
        return names;
      });
  if (moved > 0) {
    spdlog::info("moved {} stored artifacts into place that a stop had left staged", moved);
  }
  c->staging_.DropStale(std::nullopt);
  if (!options.artifact_root.empty()) {
    Result<SharedRoot> root = SharedRoot::Open(options.artifact_root);
    if (!root.ok()) {
      return root.status().WithPrefix("--artifact-root");
    }
    c->shared_ = *std::move(root);
    c->shared_->DropStaleUnder(std::nullopt, c->SharedKeep());
  }
  return c;
}

Result<std::unique_ptr<Coordinator>> Coordinator::OpenReadOnly(const std::string& data_dir) {
  const std::string db_path = DataDir(data_dir).Database();
  if (std::error_code ec; !fs::is_regular_file(db_path, ec)) {
    return Status::NotFound(data_dir + ": no kickoff.db in it (not a kickoff data directory)");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<db::Store> store, db::Store::OpenReadOnly(db_path));
  std::unique_ptr<Coordinator> c(new Coordinator(std::move(store), data_dir, CoordinatorOptions{}));
  c->read_only_ = true;
  return c;
}

Result<json> Coordinator::Submit(const json& body, int64_t now_ms) {
  Diagnostics diag("body");
  ObjectReader r(body, "", diag);
  const json* spec_json = r.Member("spec", true);
  const json* teams_json = r.Member("teams", true);
  const json* server_json = r.Member("server", true);
  std::string label;
  bool has_label = r.String("label", &label, false);
  if (has_label && !IsValidConfigName(label)) {
    diag.Add("/label", "must be 1-64 characters of [A-Za-z0-9_.-]");
  }
  r.Finish();
  if (!diag.empty()) {
    return Rebase(diag.ToStatus(), "body");
  }
  Result<BatchSpec> spec = ParseBatchSpec(*spec_json, "spec");
  if (!spec.ok()) {
    return Rebase(spec.status(), "spec");
  }
  if (spec->MatchCount() > options_.max_batch_matches) {
    Diagnostics too_big("body");
    too_big.Add("/spec/matchups", "the batch has " + std::to_string(spec->MatchCount()) +
                                      " matches; this kickoffd takes at most " +
                                      std::to_string(options_.max_batch_matches) +
                                      " in one batch (--max-batch-matches): split it");
    return Rebase(too_big.ToStatus(), "body");
  }
  Result<TeamRegistry> teams = TeamRegistry::Parse(*teams_json, "teams", "/");
  if (!teams.ok()) {
    return Rebase(teams.status(), "teams");
  }
  Result<ServerSpec> server = ParseServerSpec(*server_json, "server");
  if (!server.ok()) {
    return Rebase(server.status(), "server");
  }
  if (Status v = ValidateBatch(*spec, "spec", *teams); !v.ok()) {
    return Rebase(v, "spec");
  }

  auto plan = std::make_shared<BatchPlan>(
      BatchPlan{0, *std::move(spec), *std::move(teams), *std::move(server)});
  db::NewBatch nb;
  nb.name = plan->spec.name;
  if (has_label) {
    nb.label = label;
  }
  nb.spec = plan->spec.ToJson().dump();
  nb.teams = plan->teams.ToJson().dump();
  nb.server = plan->server.ToJson().dump();
  KICKOFF_ASSIGN_OR_RETURN(nb.tasks, FirstPhaseTasks(*plan));
  KICKOFF_ASSIGN_OR_RETURN(plan->id, store_->CreateBatch(nb, now_ms));
  KICKOFF_FAILPOINT("kickoffd.submit.committed");
  plans_[plan->id] = plan;
  return msg::Submitted{plan->id, plan->spec.name, plan->spec.MatchCount(), nb.label}.ToJson();
}

Result<json> Coordinator::Cancel(int64_t batch_id, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(int64_t n, store_->CancelBatch(batch_id, now_ms));
  if (n > 0) {
    staging_.DropStale(std::nullopt);
    if (shared_) {
      shared_->DropStaleUnder(batch_id, SharedKeep());
    }
  }
  return msg::BatchChanged{batch_id, n}.ToJson("cancelled_tasks");
}

Result<json> Coordinator::Retry(int64_t batch_id, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(int64_t n, store_->RetryFailed(batch_id, now_ms));
  return msg::BatchChanged{batch_id, n}.ToJson("requeued_tasks");
}

Result<json> Coordinator::Lease(const json& body, int64_t now_ms) {
  Result<msg::LeaseRequest> req = msg::LeaseRequest::FromJson(body, "body");
  if (!req.ok()) {
    return Rebase(req.status(), "body");
  }
  db::LeaseRequest lease;
  lease.now = now_ms;
  lease.lease_ms = options_.lease_ms;
  lease.worker = req->worker;
  lease.kinds = req->kinds;
  lease.slots = req->slots;
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> leased, store_->LeaseTasks(lease));
  KICKOFF_FAILPOINT("kickoffd.lease.committed");
  msg::LeaseReply reply;
  reply.lease_ms = options_.lease_ms;
  for (const auto& t : leased) {
    reply.tasks.push_back({t.id, t.batch_id, t.kind, t.attempts, *t.attempt_id, *t.lease_expires_at,
                           json::parse(t.payload)});
  }
  return reply.ToJson();
}

Status Coordinator::Heartbeat(int64_t task_id, const json& body, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::string attempt, AttemptOf(body));
  return store_->Heartbeat(task_id, attempt, now_ms, options_.lease_ms);
}

Result<json> Coordinator::HeartbeatAll(const json& body, int64_t now_ms) {
  Result<msg::WorkerHeartbeat> in = msg::WorkerHeartbeat::FromJson(body, "body");
  if (!in.ok()) {
    return Rebase(in.status(), "body");
  }
  std::vector<std::pair<int64_t, std::string>> leases;
  leases.reserve(in->leases.size());
  for (const msg::LeaseRef& l : in->leases) {
    leases.emplace_back(l.task, l.attempt_id);
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<Status> renewed,
                           store_->RenewLeases(leases, now_ms, options_.lease_ms));
  KICKOFF_FAILPOINT("kickoffd.heartbeat.committed");
  msg::WorkerHeartbeatReply reply;
  reply.lease_ms = options_.lease_ms;
  for (size_t i = 0; i < renewed.size(); ++i) {
    if (renewed[i].ok()) {
      reply.renewed.push_back(leases[i].first);
    } else {
      reply.refused.push_back({leases[i].first,
                               msg::LeaseRefusal::ErrorOf(renewed[i].code()).value_or("not_found"),
                               renewed[i].message()});
    }
  }
  return reply.ToJson();
}

Status Coordinator::Release(int64_t task_id, const json& body, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::string attempt, AttemptOf(body));
  KICKOFF_RETURN_IF_ERROR(store_->Release(task_id, attempt, now_ms));
  staging_.DropStale(task_id);
  DropStaleShared(task_id);
  return Status::Ok();
}

namespace {

// The stored row of a match's result.
db::MatchResultRow ResultRowOf(const MatchSpec& match, const msg::MatchResult& mr) {
  db::MatchResultRow m;
  m.left_team = match.left;
  m.right_team = match.right;
  m.left_score = mr.left_score;
  m.right_score = mr.right_score;
  m.left_penalty = mr.left_penalty;
  m.right_penalty = mr.right_penalty;
  m.outcome = mr.outcome;
  m.validity = mr.validity.dump();
  m.timings = mr.timings.dump();
  m.provenance = mr.provenance.dump();
  m.exit_status = mr.exit_status.dump();
  return m;
}

}  // namespace

void Coordinator::CountCompletion(const db::TaskRow& task, const db::Completion& c,
                                  int64_t now_ms) {
  if (c.match_result) {
    ++matches_by_outcome_[std::string(Name(c.match_result->outcome))];
  }
  if (task.started_at) {
    auto& [sum, count] = durations_[std::string(Name(task.kind))];
    sum += static_cast<double>(now_ms - *task.started_at) / 1000.0;
    ++count;
  }
}

// A completion, step by step; a crash between any two steps leaves the
// data directory, the shared root and the database consistent, and the
// failpoints (core/failpoint.h) are where the crash matrix
// (tests/fault/crash_matrix_test.cc) stops the process to show it:
//  1. the body is read and checked against the task and its attempt; nothing
//     has changed yet (kickoffd.complete.validated);
//  2. the shared artifacts are checked where they are, in the shared root
//     (kickoffd.complete.shared_checked), and the uploads are found staged
//     whole, each fsynced when its upload was acknowledged
//     (kickoffd.complete.upload_ready); still nothing has changed;
//  3. one transaction stores the outcome, the result, and the rows of the
//     artifacts, shards and models, naming the uploads where they will be
//     (kickoffd.store.complete.before_commit, then
//     kickoffd.complete.committed). With synchronous = FULL the commit is
//     durable when it returns (db/database.cc);
//  4. the uploads are renamed into place and their directory fsynced
//     (kickoffd.complete.adopted, .adopted_all); a crash here leaves rows
//     whose files are still staged, and the next start finishes the move
//     before it cleans the staging area (ArtifactStaging::RollForward);
//  5. the follow-ups and the sequential decision (kickoffd.follow_ups.planned,
//     kickoffd.sequential.counted): replayed from the store at the next start
//     when a crash comes first (RecoverFollowUps, TrackerOf).
// A crash before step 3 loses nothing: the task is still leased and the
// worker repeats the completion (or the lease expires and the match is
// played again). A crash after it is answered, when the worker repeats the
// completion, by the stored answer (tasks.completed_attempt).
Result<json> Coordinator::Complete(int64_t task_id, const json& body, int64_t now_ms) {
  if (!pending_follow_ups_.empty()) {
    RetryPendingFollowUps(now_ms);  // before this completion, in the order they came
  }
  Result<msg::Completion> in = msg::Completion::FromJson(body, "body");
  if (!in.ok()) {
    return Rebase(in.status(), "body");
  }
  Diagnostics diag("body");
  for (size_t i = 0; i < in->artifacts.size(); ++i) {
    if (!IsSafeFileName(in->artifacts[i])) {
      diag.Add(JsonPointerAppend("/artifacts", i), "not an allowed artifact name");
    }
  }
  if (!diag.empty()) {
    return Rebase(diag.ToStatus(), "body");
  }
  db::Completion c;
  c.task_id = task_id;
  c.now = now_ms;
  c.attempt_id = in->attempt_id;
  c.success = in->success;
  c.error = in->error;
  std::vector<std::string> artifacts = in->artifacts;  // every name, uploaded or shared
  for (const msg::SharedArtifact& a : in->shared_artifacts) {
    artifacts.push_back(a.name);
  }
  const json* result = in->result ? &*in->result : nullptr;
  KICKOFF_ASSIGN_OR_RETURN(db::TaskRow task, store_->GetTask(task_id));
  std::vector<FinishedMatch> finished;  // what the follow-ups plan from
  const bool leased_to_it = task.state == TaskState::kLeased && task.attempt_id == c.attempt_id;
  if (!leased_to_it && task.completed_attempt == c.attempt_id && task.completed_state) {
    return json{{"task", task_id}, {"state", *task.completed_state}};  // stored already
  }
  if (task.state == TaskState::kCancelled && task.attempt_id == c.attempt_id) {
    return Status::Cancelled("task " + std::to_string(task_id) + " was cancelled");
  }
  if (task.state != TaskState::kLeased || task.attempt_id != c.attempt_id) {
    return Status::FailedPrecondition("stale attempt: task " + std::to_string(task_id) +
                                      " is not leased under attempt '" + c.attempt_id + "'");
  }
  if (result != nullptr && task.kind == TaskKind::kMatch) {
    std::optional<msg::MatchResult> mr = msg::MatchResult::FromJson(*result, "/result", diag);
    if (!mr) {
      return Rebase(diag.ToStatus(), "body");
    }
    KICKOFF_ASSIGN_OR_RETURN(msg::MatchPayload payload, StoredPayload<msg::MatchPayload>(task));
    c.match_result = ResultRowOf(payload.match, *mr);
    finished.push_back({task.id, task.seq, mr->outcome, std::move(payload)});
  }
  if (task.kind == TaskKind::kExtract && c.success) {
    KICKOFF_ASSIGN_OR_RETURN(c.shards, ShardsOfResult(task, result, artifacts));
  }
  if (task.kind == TaskKind::kTrain && c.success) {
    KICKOFF_ASSIGN_OR_RETURN(db::ModelRow model, ModelOfResult(task, result, artifacts));
    c.models.push_back(std::move(model));
  }
  KICKOFF_FAILPOINT("kickoffd.complete.validated");
  if (c.success) {
    KICKOFF_RETURN_IF_ERROR(AdoptArtifacts(task, *in, c, now_ms));
  }
  KICKOFF_ASSIGN_OR_RETURN(TaskState next, store_->Complete(c));
  // Committed: from here the answer is what the commit did (coordinator.h,
  // pending_follow_ups).
  KICKOFF_FAILPOINT("kickoffd.complete.committed");
  ArtifactsStored(task, *in, c, next);
  CountCompletion(task, c, now_ms);
  AfterCommit(task, c, next, finished, now_ms);
  return json{{"task", task_id}, {"state", std::string(Name(next))}};
}

Result<std::vector<db::ShardRow>> Coordinator::ShardsOfResult(
    const db::TaskRow& task, const json* result, const std::vector<std::string>& artifacts) {
  // {"shards": [{"team": "Helios2017", "level": "low", "artifact": "NAME", "samples": 12}, ...]}:
  // one per team and level of the task, each an artifact of this completion.
  KICKOFF_ASSIGN_OR_RETURN(msg::ExtractPayload payload, StoredPayload<msg::ExtractPayload>(task));
  const std::set<std::string> teams(payload.teams.begin(), payload.teams.end());
  if (result == nullptr) {
    return Status::InvalidArgument("/result/shards: an extract completion must list its shards");
  }
  Diagnostics diag("body");
  std::optional<msg::ExtractResult> er = msg::ExtractResult::FromJson(*result, "/result", diag);
  if (!er) {
    return Rebase(diag.ToStatus(), "body");
  }
  std::vector<db::ShardRow> out;
  for (size_t i = 0; i < er->shards.size(); ++i) {
    const msg::ShardResult& sh = er->shards[i];
    const std::string at = JsonPointerAppend("/result/shards", i);
    if (teams.count(sh.team) == 0) {
      diag.Add(at + "/team", "team " + sh.team + " is not one this task extracts");
    } else if (std::find(payload.sampling.begin(), payload.sampling.end(), sh.sampling) ==
               payload.sampling.end()) {
      diag.Add(at + "/sampling",
               "sampling " + std::string(Name(sh.sampling)) + " is not one this task extracts");
    } else if (std::find(artifacts.begin(), artifacts.end(), sh.artifact) == artifacts.end()) {
      diag.Add(at + "/artifact", "\"" + sh.artifact + "\" is not an artifact of this completion");
    } else {
      db::ShardRow row;
      row.team = sh.team;
      row.level = sh.level;
      row.sampling = sh.sampling;
      row.samples = sh.samples;
      row.path = sh.artifact;  // made relative to DATA once the artifact is stored
      out.push_back(row);
    }
  }
  if (!diag.empty()) {
    return Rebase(diag.ToStatus(), "body");
  }
  return out;
}

Result<db::ModelRow> Coordinator::ModelOfResult(const db::TaskRow& task, const json* result,
                                                const std::vector<std::string>& artifacts) {
  // {"model": {"artifact": NAME, "samples": N, "metrics": {"top1": ..., "top2": ..., ...}}}
  KICKOFF_ASSIGN_OR_RETURN(msg::TrainPayload payload, StoredPayload<msg::TrainPayload>(task));
  db::ModelRow row;
  row.team = payload.team;
  row.level = payload.level;
  row.sampling = payload.sampling;
  if (result == nullptr) {
    return Status::InvalidArgument("/result/model: a train completion must name its model");
  }
  Diagnostics diag("body");
  std::optional<msg::TrainResult> tr = msg::TrainResult::FromJson(*result, "/result", diag);
  if (tr && std::find(artifacts.begin(), artifacts.end(), tr->artifact) == artifacts.end()) {
    diag.Add("/result/model/artifact",
             "\"" + tr->artifact + "\" is not an artifact of this completion");
  }
  if (!diag.empty()) {
    return Rebase(diag.ToStatus(), "body");
  }
  row.samples = tr->samples;
  row.metrics = tr->metrics.dump();
  row.path = tr->artifact;  // made relative to DATA once the artifact is stored
  return row;
}

Result<std::shared_ptr<const BatchPlan>> Coordinator::PlanOf(const db::BatchRow& b) {
  if (auto it = plans_.find(b.id); it != plans_.end()) {
    return it->second;
  }
  const std::string of = " of batch " + std::to_string(b.id);
  Result<BatchSpec> spec = ParseBatchSpec(json::parse(b.spec, nullptr, false), "stored spec" + of);
  if (!spec.ok()) {
    return std::shared_ptr<const BatchPlan>();  // not a spec this version wrote: no follow-ups
  }
  KICKOFF_ASSIGN_OR_RETURN(
      TeamRegistry teams,
      TeamRegistry::Parse(json::parse(b.teams, nullptr, false), "stored teams" + of, "/"));
  KICKOFF_ASSIGN_OR_RETURN(ServerSpec server, ParseServerSpec(json::parse(b.server, nullptr, false),
                                                              "stored server" + of));
  auto plan = std::make_shared<const BatchPlan>(
      BatchPlan{b.id, *std::move(spec), std::move(teams), std::move(server)});
  plans_[b.id] = plan;
  return plan;
}

PlannedMatches Coordinator::PlannedMatchesOf(const db::BatchRow& b, int64_t queued) {
  Result<std::shared_ptr<const BatchPlan>> plan = PlanOf(b);
  const bool ended = b.finished_at.has_value() || b.cancelled_at.has_value();
  return Planned(plan.ok() ? plan->get() : nullptr, ended, queued);
}

Result<int64_t> Coordinator::ReapExpired(int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<int64_t> ids, store_->ExpireLeases(now_ms));
  for (int64_t id : ids) {
    staging_.DropStale(id);
    DropStaleShared(id);
  }
  if (!pending_follow_ups_.empty()) {
    RetryPendingFollowUps(now_ms);
  }
  return static_cast<int64_t>(ids.size());
}

}  // namespace kickoff::orchestrator
