#include "orchestrator/coordinator.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/batch_spec.h"
#include "core/clock.h"
#include "core/match_spec.h"
#include "core/messages.h"
#include "core/names.h"
#include "core/server_spec.h"
#include "core/sha256.h"
#include "core/strict_json.h"
#include "core/task_payloads.h"
#include "core/team_spec.h"
#include "orchestrator/follow_ups.h"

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

msg::TaskCounts CountsOf(const db::Progress& p, TaskKind k) {
  return {p.Count(k, TaskState::kQueued), p.Count(k, TaskState::kLeased),
          p.Count(k, TaskState::kDone), p.Count(k, TaskState::kFailed),
          p.Count(k, TaskState::kCancelled)};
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
    : store_(std::move(store)), data_dir_(std::move(data_dir)), options_(options) {}

Result<std::unique_ptr<Coordinator>> Coordinator::Open(const std::string& data_dir,
                                                       CoordinatorOptions options) {
  std::error_code ec;
  // A new artifacts directory is the owner's alone (logs and models are the
  // team's work; downloads go through the API with the token).
  const bool fresh = !fs::exists(data_dir + "/artifacts", ec);
  fs::create_directories(data_dir + "/artifacts/staging", ec);
  if (!ec && fresh) {
    fs::permissions(data_dir + "/artifacts", fs::perms::owner_all, ec);
  }
  if (ec) {
    return Status::IoError(data_dir + "/artifacts: " + ec.message());
  }
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<db::Store> store,
                           db::Store::Open(data_dir + "/kickoff.db"));
  std::unique_ptr<Coordinator> c(new Coordinator(std::move(store), data_dir, options));
  // A completion is committed before its follow-ups are queued: a daemon that
  // died in between queues them now (the store keeps the tasks a batch has).
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::BatchRow> batches,
                           c->store_->ListBatches(std::nullopt, 0));
  for (const db::BatchRow& b : batches) {
    KICKOFF_RETURN_IF_ERROR(c->RecoverFollowUps(b.id, NowMs())
                                .WithPrefix("follow-ups of batch " + std::to_string(b.id)));
  }
  // Parts of attempts that expired, were given back or cancelled while the
  // daemon was down, or before it dropped them itself.
  c->DropStaleStaging(std::nullopt);
  return c;
}

Result<std::unique_ptr<Coordinator>> Coordinator::OpenReadOnly(const std::string& data_dir) {
  const std::string db_path = data_dir + "/kickoff.db";
  if (std::error_code ec; !fs::is_regular_file(db_path, ec)) {
    return Status::NotFound(data_dir + ": no kickoff.db in it (not a kickoff data directory)");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<db::Store> store, db::Store::OpenReadOnly(db_path));
  std::unique_ptr<Coordinator> c(new Coordinator(std::move(store), data_dir, CoordinatorOptions{}));
  c->read_only_ = true;
  return c;
}

namespace {

// A stored task's payload (planned by follow_ups.h), read as
// strictly as any JSON: a payload that does not read is an internal error.
template <typename Payload>
Result<Payload> StoredPayload(const db::TaskRow& task) {
  const json j = json::parse(task.payload, nullptr, false);
  Result<Payload> p = Payload::FromJson(j, "stored payload of task " + std::to_string(task.id));
  if (!p.ok()) {
    return Status::Internal(p.status().message());
  }
  return p;
}

}  // namespace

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

  auto plan = std::make_shared<BatchPlan>(BatchPlan{0, *std::move(spec), *std::move(teams),
                                                     *std::move(server)});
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
  plans_[plan->id] = plan;
  return msg::Submitted{plan->id, plan->spec.name, plan->spec.MatchCount(), nb.label}.ToJson();
}

Result<json> Coordinator::ListBatches(const std::optional<std::string>& label, int64_t last) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::BatchRow> rows, store_->ListBatches(label, last));
  msg::BatchList list;
  for (const auto& b : rows) {
    KICKOFF_ASSIGN_OR_RETURN(db::Progress p, store_->GetProgress(b.id));
    msg::BatchRow row;
    row.id = b.id;
    row.name = b.name;
    row.label = b.label;
    row.created_at = b.created_at;
    row.finished_at = b.finished_at;
    row.cancelled = b.cancelled_at.has_value();
    row.matches = p.Total(TaskKind::kMatch);
    row.matches_planned = PlannedMatchesOf(b, row.matches).planned;
    row.matches_done = p.Count(TaskKind::kMatch, TaskState::kDone);
    row.matches_failed = p.Count(TaskKind::kMatch, TaskState::kFailed);
    list.batches.push_back(std::move(row));
  }
  return list.ToJson();
}

Result<json> Coordinator::ShowBatch(int64_t batch_id, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(db::Progress p, store_->GetProgress(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(db::Store::MatchTimes t, store_->GetMatchTimes(batch_id));
  msg::BatchStatus s;
  s.id = b.id;
  s.name = b.name;
  s.label = b.label;
  s.created_at = b.created_at;
  s.finished_at = b.finished_at;
  s.cancelled_at = b.cancelled_at;
  s.state = b.cancelled_at ? "cancelled" : (b.finished_at ? "finished" : "running");
  s.match_tasks = CountsOf(p, TaskKind::kMatch);
  s.extract_tasks = CountsOf(p, TaskKind::kExtract);
  s.train_tasks = CountsOf(p, TaskKind::kTrain);
  s.matches.total = p.Total(TaskKind::kMatch);
  s.matches.done = p.Count(TaskKind::kMatch, TaskState::kDone);
  s.matches.failed = p.Count(TaskKind::kMatch, TaskState::kFailed);
  s.matches.cancelled = p.Count(TaskKind::kMatch, TaskState::kCancelled);
  s.spec = json::parse(b.spec);
  const PlannedMatches later = PlannedMatchesOf(b, s.matches.total);
  s.matches.planned = later.planned;
  s.matches.waiting_for_training = later.waiting_for_training;
  s.matches.not_played = later.not_played;
  if (t.first_started && s.matches.done > 0) {
    const int64_t end = b.finished_at ? *b.finished_at : now_ms;
    const double hours = std::max<double>(1.0, static_cast<double>(end - *t.first_started)) / 3.6e6;
    const double rate = static_cast<double>(s.matches.done) / hours;
    s.matches_per_hour = rate;
    const int64_t remaining =
        s.matches.planned - s.matches.done - s.matches.failed - s.matches.cancelled;
    s.eta_seconds = b.finished_at ? 0.0 : static_cast<double>(remaining) / rate * 3600.0;
  }
  return s.ToJson();
}

Result<json> Coordinator::Cancel(int64_t batch_id, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(int64_t n, store_->CancelBatch(batch_id, now_ms));
  if (n > 0) {
    DropStaleStaging(std::nullopt);
  }
  return msg::BatchChanged{batch_id, n}.ToJson("cancelled_tasks");
}

Result<json> Coordinator::Retry(int64_t batch_id, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(int64_t n, store_->RetryFailed(batch_id, now_ms));
  return msg::BatchChanged{batch_id, n}.ToJson("requeued_tasks");
}

Result<json> Coordinator::Results(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  (void)b;
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> tasks,
                           store_->ListTasks(batch_id, TaskKind::kMatch));
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::MatchResultRow> results,
                           store_->ListMatchResults(batch_id));
  std::map<int64_t, const db::MatchResultRow*> by_task;
  for (const auto& r : results) {
    by_task[r.task_id] = &r;
  }
  msg::BatchResults view;
  view.batch = batch_id;
  for (const auto& t : tasks) {
    msg::MatchRow row;
    row.task = t.id;
    row.index = t.seq;
    row.state = std::string(Name(t.state));
    row.attempts = t.attempts;
    {
      // Only the match of the stored payload: a read view need not check
      // the team entries and profile again for every row.
      Diagnostics ignored("stored payload");
      const json payload = json::parse(t.payload, nullptr, false);
      ObjectReader pr(payload, "", ignored);
      if (const json* m = pr.Object("match", false)) {
        const MatchSpec match = ReadMatchSpec(*m, "/match", ignored);
        row.left = match.left;
        row.right = match.right;
        row.seed = static_cast<int64_t>(match.seed);
      }
    }
    if (t.started_at && t.finished_at) {
      row.duration_ms = *t.finished_at - *t.started_at;
      row.finished_at_ms = *t.finished_at;
    }
    row.error = t.last_error;
    if (auto it = by_task.find(t.id); it != by_task.end()) {
      const db::MatchResultRow& r = *it->second;
      row.outcome = std::string(Name(r.outcome));
      row.left_score = r.left_score;
      row.right_score = r.right_score;
      row.left_penalty = r.left_penalty;
      row.right_penalty = r.right_penalty;
      row.validity = json::parse(r.validity, nullptr, false);
      row.timings = json::parse(r.timings, nullptr, false);
      row.provenance = json::parse(r.provenance, nullptr, false);
      Diagnostics ignored("stored");  // the result's parts were checked when they were stored
      ObjectReader vr(row.provenance, "", ignored);
      int64_t port = 0;
      std::string detail, worker;
      if (vr.Int("port", &port, false)) {
        row.port = port;
      }
      if (vr.String("detail", &detail, false)) {
        row.detail = detail;
      }
      if (vr.String("worker", &worker, false)) {
        row.worker = worker;
      }
    }
    KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ArtifactRow> arts, store_->ListArtifacts(t.id));
    for (const auto& a : arts) {
      row.artifacts.push_back({a.name, a.size, a.sha256});
    }
    view.matches.push_back(std::move(row));
  }
  return view.ToJson();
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
  msg::LeaseReply reply;
  reply.lease_ms = options_.lease_ms;
  for (const auto& t : leased) {
    reply.tasks.push_back({t.id, t.batch_id, t.kind, t.attempts, *t.attempt_id,
                           *t.lease_expires_at, json::parse(t.payload)});
  }
  return reply.ToJson();
}

Status Coordinator::Heartbeat(int64_t task_id, const json& body, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::string attempt, AttemptOf(body));
  return store_->Heartbeat(task_id, attempt, now_ms, options_.lease_ms);
}

Status Coordinator::Release(int64_t task_id, const json& body, int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::string attempt, AttemptOf(body));
  KICKOFF_RETURN_IF_ERROR(store_->Release(task_id, attempt, now_ms));
  DropStaleStaging(task_id);
  return Status::Ok();
}

void Coordinator::ForgetStaged(const std::string& prefix) {
  for (auto it = staged_digests_.lower_bound(prefix);
       it != staged_digests_.end() && it->first.rfind(prefix, 0) == 0;) {
    it = staged_digests_.erase(it);
  }
  for (auto it = upload_owners_.lower_bound(prefix);
       it != upload_owners_.end() && it->first.rfind(prefix, 0) == 0;) {
    it = upload_owners_.erase(it);
  }
  for (auto it = part_hashes_.lower_bound(prefix);
       it != part_hashes_.end() && it->first.rfind(prefix, 0) == 0;) {
    it = part_hashes_.erase(it);
  }
}

namespace {

// The entries of a directory, listed before any is removed; none when it
// cannot be read. Never throws.
std::vector<fs::path> ListDir(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    out.push_back(it->path());
  }
  return out;
}

}  // namespace

int64_t Coordinator::DropStaleStaging(std::optional<int64_t> task_id) {
  const fs::path root = data_dir_ + "/artifacts/staging";
  const std::vector<fs::path> task_dirs =
      task_id ? std::vector<fs::path>{root / std::to_string(*task_id)} : ListDir(root);
  std::error_code ec;
  int64_t dropped = 0;
  for (const fs::path& dir : task_dirs) {
    int64_t id = 0;
    const std::string name = dir.filename().string();
    const auto [end, err] = std::from_chars(name.data(), name.data() + name.size(), id);
    if (err != std::errc() || end != name.data() + name.size()) {
      continue;  // not a task's: not ours to remove
    }
    auto task = store_->GetTask(id);
    if (!task.ok() && task.status().code() != StatusCode::kNotFound) {
      continue;  // the database could not say: keep it
    }
    for (const fs::path& attempt_dir : ListDir(dir)) {
      const std::string attempt = attempt_dir.filename().string();
      if (task.ok() && task->state == TaskState::kLeased && task->attempt_id == attempt) {
        continue;
      }
      fs::remove_all(attempt_dir, ec);
      ForgetStaged(attempt_dir.string() + "/");
      ++dropped;
    }
    if (fs::is_empty(dir, ec)) {
      fs::remove(dir, ec);
    }
  }
  staged_attempts_dropped_ += dropped;
  return dropped;
}

std::string Coordinator::StagingDir(int64_t task_id, const std::string& attempt_id) const {
  return data_dir_ + "/artifacts/staging/" + std::to_string(task_id) + "/" + attempt_id;
}

Result<std::string> Coordinator::LiveStagingDir(int64_t task_id, const std::string& attempt_id) {
  if (!IsSafeFileName(attempt_id)) {
    return Status::InvalidArgument("bad attempt id");
  }
  KICKOFF_ASSIGN_OR_RETURN(db::TaskRow t, store_->GetTask(task_id));
  if (t.state != TaskState::kLeased || t.attempt_id != attempt_id) {
    return Status::FailedPrecondition("stale attempt: task " + std::to_string(task_id) +
                                      " is not leased under attempt '" + attempt_id + "'");
  }
  return StagingDir(task_id, attempt_id);
}

Result<Coordinator::UploadSlot> Coordinator::BeginUpload(int64_t task_id,
                                                         const std::string& attempt_id,
                                                         const std::string& name,
                                                         int64_t declared_size, int64_t offset) {
  if (declared_size < 0 || declared_size > options_.max_upload_bytes) {
    return Status::ResourceExhausted("an artifact may have at most " +
                                     std::to_string(options_.max_upload_bytes) + " bytes");
  }
  if (offset < 0 || offset > declared_size) {
    return Status::InvalidArgument("offset " + std::to_string(offset) +
                                   " is outside the declared size " +
                                   std::to_string(declared_size));
  }
  return ClaimPart(task_id, attempt_id, name, offset, false);
}

Result<Coordinator::UploadSlot> Coordinator::BeginPartialUpload(int64_t task_id,
                                                                const std::string& attempt_id,
                                                                const std::string& name,
                                                                int64_t offset, int64_t length) {
  if (offset < 0 || length < 0 || offset > options_.max_upload_bytes - length) {
    return Status::ResourceExhausted("an artifact may have at most " +
                                     std::to_string(options_.max_upload_bytes) + " bytes");
  }
  return ClaimPart(task_id, attempt_id, name, offset, true);
}

Result<Coordinator::UploadSlot> Coordinator::ClaimPart(int64_t task_id,
                                                       const std::string& attempt_id,
                                                       const std::string& name, int64_t offset,
                                                       bool part) {
  if (!IsSafeFileName(name)) {
    return Status::InvalidArgument("artifact name \"" + name +
                                   "\" is not allowed (1-128 of [A-Za-z0-9_.-])");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::string dir, LiveStagingDir(task_id, attempt_id));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    return Status::IoError(ec.message());
  }
  UploadSlot slot{dir + "/" + name + ".part", offset, ++next_claim_, nullptr};
  if (offset > 0) {
    const auto have = fs::file_size(slot.path, ec);
    if (ec || static_cast<int64_t>(have) < offset) {
      return Status::FailedPrecondition("cannot " + std::string(part ? "append to " : "resume ") +
                                        name + " at byte " + std::to_string(offset) +
                                        ": kickoffd has " + std::to_string(ec ? 0 : have) +
                                        " bytes of it");
    }
  }
  // A kept hash serves the one request that starts where it ends; any new
  // upload of the file makes it stale.
  if (auto it = part_hashes_.find(slot.path); it != part_hashes_.end()) {
    if (offset > 0 && it->second.bytes == offset) {
      slot.prefix = std::move(it->second.hash);
    }
    part_hashes_.erase(it);
  }
  upload_owners_[slot.path] = slot.claim;
  return slot;
}

bool Coordinator::OwnsUpload(const UploadSlot& slot) const {
  auto it = upload_owners_.find(slot.path);
  return it != upload_owners_.end() && it->second == slot.claim;
}

void Coordinator::AbandonUpload(const UploadSlot& slot, bool keep_part) {
  if (!OwnsUpload(slot)) {
    return;  // a newer upload of the file has it
  }
  upload_owners_.erase(slot.path);
  if (!keep_part) {
    std::error_code ec;
    fs::remove(slot.path, ec);
  }
}

Status Coordinator::ReleaseUpload(const UploadSlot& slot, int64_t reread) {
  if (!OwnsUpload(slot)) {
    return Status::FailedPrecondition(
        "this upload no longer owns its file: a newer upload of the artifact replaced it, or its "
        "attempt ended");
  }
  upload_owners_.erase(slot.path);
  bytes_reread_ += reread;
  return Status::Ok();
}

Status Coordinator::EndPartialUpload(const UploadSlot& slot, std::shared_ptr<Sha256> hash,
                                     int64_t bytes, int64_t reread) {
  KICKOFF_RETURN_IF_ERROR(ReleaseUpload(slot, reread));
  if (part_hashes_.size() >= kMaxPartHashes) {
    part_hashes_.erase(part_hashes_.begin());  // its final upload reads the part again
  }
  part_hashes_[slot.path] = PartHash{bytes, std::move(hash)};
  ++parts_received_;
  bytes_in_parts_ += bytes - slot.offset;
  return Status::Ok();
}

Status Coordinator::FinishUpload(const UploadSlot& slot, const FileDigest& received,
                                 int64_t declared_size, const std::string& declared_sha256,
                                 int64_t reread) {
  KICKOFF_RETURN_IF_ERROR(ReleaseUpload(slot, reread));
  std::error_code ec;
  if (received.size != declared_size || received.sha256 != declared_sha256) {
    fs::remove(slot.path, ec);
    return Status::InvalidArgument("upload does not match: got " + std::to_string(received.size) +
                                   " bytes with sha256 " + received.sha256 + ", declared " +
                                   std::to_string(declared_size) + " bytes with " +
                                   declared_sha256);
  }
  std::string final_path = slot.path.substr(0, slot.path.size() - 5);  // drop ".part"
  fs::rename(slot.path, final_path, ec);
  if (ec) {
    return Status::IoError("cannot store the upload of " + fs::path(final_path).filename().string() +
                           ": " + ec.message());
  }
  staged_digests_[final_path] = received;  // the completion need not read the file again
  if (slot.offset > 0 && slot.prefix == nullptr) {  // not the end of a file sent in parts
    ++uploads_resumed_;
    bytes_resumed_ += slot.offset;
  }
  return Status::Ok();
}

Result<json> Coordinator::UploadState(int64_t task_id, const std::string& attempt_id,
                                      const std::string& name) {
  if (!IsSafeFileName(name)) {
    return Status::InvalidArgument("artifact name \"" + name + "\" is not allowed");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::string dir, LiveStagingDir(task_id, attempt_id));
  const std::string stored = dir + "/" + name;
  std::error_code ec;
  if (fs::exists(stored, ec)) {
    FileDigest d;
    if (auto it = staged_digests_.find(stored); it != staged_digests_.end()) {
      d = it->second;
    } else {
      Result<FileDigest> read = Sha256File(stored);  // staged before a restart
      if (!read.ok()) {
        return Status::IoError("staged artifact " + name + " of task " + std::to_string(task_id) +
                               " cannot be read");
      }
      d = *read;
      staged_digests_[stored] = d;
    }
    return msg::UploadState{name, d.size, true, d.sha256}.ToJson();
  }
  const auto have = fs::file_size(stored + ".part", ec);
  return msg::UploadState{name, ec ? 0 : static_cast<int64_t>(have), false, ""}.ToJson();
}

Result<std::string> Coordinator::ArtifactPath(int64_t task_id, const std::string& name) {
  if (!IsSafeFileName(name)) {
    return Status::InvalidArgument("artifact name \"" + name + "\" is not allowed");
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ArtifactRow> arts, store_->ListArtifacts(task_id));
  for (const auto& a : arts) {
    if (a.name == name) {
      return data_dir_ + "/" + a.path;
    }
  }
  return Status::NotFound("task " + std::to_string(task_id) + " has no artifact " + name);
}

Result<json> Coordinator::Complete(int64_t task_id, const json& body, int64_t now_ms) {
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
  const std::vector<std::string>& artifacts = in->artifacts;
  const json* result = in->result ? &*in->result : nullptr;
  KICKOFF_ASSIGN_OR_RETURN(db::TaskRow task, store_->GetTask(task_id));
  std::vector<FinishedMatch> finished;  // what the follow-ups plan from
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
    finished.push_back({task.id, task.seq, mr->outcome, payload});
    const MatchSpec& match = finished.back().payload.match;
    db::MatchResultRow m;
    m.left_team = match.left;
    m.right_team = match.right;
    m.left_score = mr->left_score;
    m.right_score = mr->right_score;
    m.left_penalty = mr->left_penalty;
    m.right_penalty = mr->right_penalty;
    m.outcome = mr->outcome;
    m.validity = mr->validity.dump();
    m.timings = mr->timings.dump();
    m.provenance = mr->provenance.dump();
    m.exit_status = mr->exit_status.dump();
    c.match_result = m;
  }
  if (task.kind == TaskKind::kExtract && c.success) {
    KICKOFF_ASSIGN_OR_RETURN(c.shards, ShardsOfResult(task, result, artifacts));
  }
  if (task.kind == TaskKind::kTrain && c.success) {
    KICKOFF_ASSIGN_OR_RETURN(db::ModelRow model, ModelOfResult(task, result, artifacts));
    c.models.push_back(std::move(model));
  }
  // Staged uploads of this attempt become the task's artifacts.
  const std::string stage = StagingDir(task_id, c.attempt_id);
  const std::string rel_dir = "artifacts/" + std::to_string(task_id);
  std::error_code ec;
  if (c.success) {
    // Every named artifact must have arrived before any is moved.
    std::vector<FileDigest> digests;
    for (size_t i = 0; i < artifacts.size(); ++i) {
      const std::string staged = stage + "/" + artifacts[i];
      if (!fs::exists(staged, ec)) {
        return Status::InvalidArgument(JsonPointerAppend("/artifacts", i) + ": \"" + artifacts[i] +
                                       "\" was not uploaded by this attempt");
      }
      if (auto it = staged_digests_.find(staged); it != staged_digests_.end()) {
        digests.push_back(it->second);
      } else {
        Result<FileDigest> d = Sha256File(staged);  // staged before a restart
        if (!d.ok()) {
          return Status::IoError("staged artifact " + artifacts[i] + " of task " +
                                 std::to_string(task_id) + " cannot be read");
        }
        digests.push_back(*d);
      }
    }
    for (size_t i = 0; i < artifacts.size(); ++i) {
      const std::string& name = artifacts[i];
      const std::string staged = stage + "/" + name;
      staged_digests_.erase(staged);
      fs::create_directories(data_dir_ + "/" + rel_dir, ec);
      fs::rename(staged, data_dir_ + "/" + rel_dir + "/" + name, ec);
      if (ec) {
        return Status::IoError(rel_dir + "/" + name + ": " + ec.message());
      }
      c.artifacts.push_back(
          {task_id, name, digests[i].size, digests[i].sha256, rel_dir + "/" + name, now_ms});
    }
  }
  for (db::ShardRow& sh : c.shards) {
    sh.path = rel_dir + "/" + sh.path;
  }
  for (db::ModelRow& m : c.models) {
    m.path = rel_dir + "/" + m.path;
  }
  KICKOFF_ASSIGN_OR_RETURN(TaskState next, store_->Complete(c));
  const std::string task_stage = data_dir_ + "/artifacts/staging/" + std::to_string(task_id);
  fs::remove_all(task_stage, ec);
  ForgetStaged(task_stage + "/");
  if (c.match_result) {
    ++matches_by_outcome_[std::string(Name(c.match_result->outcome))];
  }
  if (task.started_at) {
    auto& [sum, count] = durations_[std::string(Name(task.kind))];
    sum += static_cast<double>(now_ms - *task.started_at) / 1000.0;
    ++count;
  }
  KICKOFF_RETURN_IF_ERROR(PlanFollowUps(task.batch_id, finished, now_ms));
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
    } else if (std::find(artifacts.begin(), artifacts.end(), sh.artifact) == artifacts.end()) {
      diag.Add(at + "/artifact", "\"" + sh.artifact + "\" is not an artifact of this completion");
    } else {
      db::ShardRow row;
      row.team = sh.team;
      row.level = sh.level;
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

Result<json> Coordinator::Models(const std::optional<std::string>& team,
                                 const std::vector<int64_t>& batches, bool with_curves) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ModelRow> rows, store_->ListModels(team));
  msg::ModelList list;
  for (const auto& m : rows) {
    if (!batches.empty() &&
        std::find(batches.begin(), batches.end(), m.batch_id) == batches.end()) {
      continue;
    }
    msg::ModelListed row;
    row.task = m.task_id;
    row.batch = m.batch_id;
    row.team = m.team;
    row.level = m.level;
    row.samples = m.samples;
    row.artifact = m.path.substr(m.path.rfind('/') + 1);
    row.created_at = m.created_at;
    row.metrics = json::parse(m.metrics, nullptr, false);
    if (!with_curves && row.metrics.is_object()) {
      row.metrics.erase("curve");
      row.metrics.erase("confusion");
    }
    list.models.push_back(std::move(row));
  }
  return list.ToJson();
}

Result<json> Coordinator::Datasets(const std::optional<std::string>& team,
                                   std::optional<int64_t> batch_id, bool with_shards) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ShardRow> rows,
                           store_->ListShards(team, std::nullopt, batch_id));
  struct Sum {
    int64_t samples = 0, shards = 0;
    std::set<int64_t> batches;
  };
  std::map<std::pair<std::string, int>, Sum> sums;
  msg::DatasetList list;
  if (with_shards) {
    list.shards.emplace();
  }
  for (const auto& r : rows) {
    Sum& s = sums[{r.team, static_cast<int>(r.level)}];
    s.samples += r.samples;
    ++s.shards;
    s.batches.insert(r.batch_id);
    if (with_shards) {
      list.shards->push_back({r.task_id, r.batch_id, r.team, r.level, r.samples,
                              r.path.substr(r.path.rfind('/') + 1)});
    }
  }
  for (const auto& [key, s] : sums) {
    list.datasets.push_back({key.first, static_cast<FeatureLevel>(key.second), s.samples, s.shards,
                             std::vector<int64_t>(s.batches.begin(), s.batches.end())});
  }
  return list.ToJson();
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

Status Coordinator::PlanFollowUps(int64_t batch_id, const std::vector<FinishedMatch>& finished,
                                  int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(db::BatchRow b, store_->GetBatch(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(std::shared_ptr<const BatchPlan> plan, PlanOf(b));
  if (b.cancelled_at || plan == nullptr || (!plan->spec.extract && !plan->spec.train)) {
    return Status::Ok();
  }
  std::vector<db::NewTask> add;
  for (const FinishedMatch& m : finished) {
    if (std::optional<db::NewTask> t = ExtractTaskFor(*plan, m)) {
      add.push_back(*std::move(t));
    }
  }
  if (!add.empty()) {
    KICKOFF_RETURN_IF_ERROR(store_->EnqueueTasks(batch_id, add, now_ms).status());
  }
  if (!plan->spec.train) {
    return Status::Ok();
  }
  KICKOFF_ASSIGN_OR_RETURN(db::Progress p, store_->GetProgress(batch_id));
  const PhaseState state = PhaseState::Of(p);
  if (std::vector<db::NewTask> train = TrainingTasks(*plan, state); !train.empty()) {
    KICKOFF_RETURN_IF_ERROR(store_->EnqueueTasks(batch_id, train, now_ms).status());
  }
  if (!AfterTrainingIsDue(*plan, state)) {
    return Status::Ok();
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::ModelRow> rows, store_->ListModels(std::nullopt));
  std::vector<TrainedModel> models;
  for (const db::ModelRow& row : rows) {
    if (row.batch_id == batch_id) {
      models.push_back({row.task_id, row.team, row.level, row.path.substr(row.path.rfind('/') + 1)});
    }
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::NewTask> later, AfterTrainingTasks(*plan, models));
  if (!later.empty()) {
    KICKOFF_RETURN_IF_ERROR(store_->EnqueueTasks(batch_id, later, now_ms).status());
  }
  return Status::Ok();
}

Status Coordinator::RecoverFollowUps(int64_t batch_id, int64_t now_ms) {
  // Every completed match without its extract task, then the phases.
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> extracts,
                           store_->ListTasks(batch_id, TaskKind::kExtract));
  std::set<int64_t> have;
  for (const db::TaskRow& t : extracts) {
    have.insert(t.seq);
  }
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::MatchResultRow> results,
                           store_->ListMatchResults(batch_id));
  KICKOFF_ASSIGN_OR_RETURN(std::vector<db::TaskRow> matches,
                           store_->ListTasks(batch_id, TaskKind::kMatch));
  std::map<int64_t, const db::TaskRow*> match_of;
  for (const db::TaskRow& m : matches) {
    match_of[m.id] = &m;
  }
  std::vector<FinishedMatch> finished;
  for (const db::MatchResultRow& r : results) {
    auto it = match_of.find(r.task_id);
    if (r.outcome != MatchOutcome::kCompleted || it == match_of.end() ||
        have.count(it->second->seq) != 0) {
      continue;
    }
    Result<msg::MatchPayload> payload = StoredPayload<msg::MatchPayload>(*it->second);
    if (payload.ok()) {  // else not a match this version wrote: nothing to extract from it
      finished.push_back({r.task_id, it->second->seq, r.outcome, *std::move(payload)});
    }
  }
  return PlanFollowUps(batch_id, finished, now_ms);
}

Result<int64_t> Coordinator::ReapExpired(int64_t now_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<int64_t> ids, store_->ExpireLeases(now_ms));
  for (int64_t id : ids) {
    DropStaleStaging(id);
  }
  return static_cast<int64_t>(ids.size());
}

std::string Coordinator::Metrics() {
  std::ostringstream out;
  out << "# HELP kickoff_tasks Tasks by kind and state.\n# TYPE kickoff_tasks gauge\n";
  if (auto p = store_->GetTotalProgress(); p.ok()) {
    for (TaskKind k : {TaskKind::kMatch, TaskKind::kExtract, TaskKind::kTrain}) {
      for (TaskState s : {TaskState::kQueued, TaskState::kLeased, TaskState::kDone,
                          TaskState::kFailed, TaskState::kCancelled}) {
        out << "kickoff_tasks{kind=\"" << Name(k) << "\",state=\"" << Name(s) << "\"} "
            << p->Count(k, s) << "\n";
      }
    }
  }
  out << "# HELP kickoff_match_results Stored match results by outcome.\n# TYPE "
         "kickoff_match_results gauge\n";
  if (auto o = store_->CountOutcomes(); o.ok()) {
    for (const auto& [outcome, n] : *o) {
      out << "kickoff_match_results{outcome=\"" << outcome << "\"} " << n << "\n";
    }
  }
  out << "# HELP kickoff_matches_reported_total Match reports received since start, by outcome.\n"
         "# TYPE kickoff_matches_reported_total counter\n";
  for (const auto& [outcome, n] : matches_by_outcome_) {
    out << "kickoff_matches_reported_total{outcome=\"" << outcome << "\"} " << n << "\n";
  }
  out << "# HELP kickoff_task_duration_seconds Lease-to-completion time of tasks since start.\n"
         "# TYPE kickoff_task_duration_seconds summary\n";
  for (const auto& [kind, sc] : durations_) {
    out << "kickoff_task_duration_seconds_sum{kind=\"" << kind << "\"} " << sc.first << "\n";
    out << "kickoff_task_duration_seconds_count{kind=\"" << kind << "\"} " << sc.second << "\n";
  }
  out << "# HELP kickoff_uploads_resumed_total Uploads resumed where an earlier connection left "
         "off.\n"
         "# TYPE kickoff_uploads_resumed_total counter\n"
      << "kickoff_uploads_resumed_total " << uploads_resumed_ << "\n"
      << "# HELP kickoff_staged_attempts_dropped_total Attempts whose staged uploads were removed "
         "because they can no longer complete (expired, given back, cancelled).\n"
         "# TYPE kickoff_staged_attempts_dropped_total counter\n"
      << "kickoff_staged_attempts_dropped_total " << staged_attempts_dropped_ << "\n"
      << "# HELP kickoff_upload_bytes_resumed_total Bytes that resumed uploads did not send "
         "again.\n"
         "# TYPE kickoff_upload_bytes_resumed_total counter\n"
      << "kickoff_upload_bytes_resumed_total " << bytes_resumed_ << "\n"
      << "# HELP kickoff_upload_parts_total Partial uploads of files still being written (logs "
         "while their match runs)\n"
         "# TYPE kickoff_upload_parts_total counter\n"
      << "kickoff_upload_parts_total " << parts_received_ << "\n"
      << "# HELP kickoff_upload_part_bytes_total Bytes that arrived in partial uploads\n"
         "# TYPE kickoff_upload_part_bytes_total counter\n"
      << "kickoff_upload_part_bytes_total " << bytes_in_parts_ << "\n"
      << "# HELP kickoff_upload_bytes_rehashed_total Bytes of parts hashed again by the upload "
         "that went on with them (no kept hash: a resumption, a part cut off, a restart)\n"
         "# TYPE kickoff_upload_bytes_rehashed_total counter\n"
      << "kickoff_upload_bytes_rehashed_total " << bytes_reread_ << "\n";
  return out.str();
}

}  // namespace kickoff::orchestrator
