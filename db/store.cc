#include "db/store.h"

#include <algorithm>
#include <cstdio>

#include "core/failpoint.h"
#include "db/migrations.h"
#include "db/store_rows.h"

namespace kickoff::db {
namespace {

using namespace rows;  // NOLINT: the row readers

std::string StaleMessage(int64_t task_id, const std::string& attempt_id) {
  return "stale attempt: task " + std::to_string(task_id) + " is not leased under attempt '" +
         attempt_id + "'";
}

// What a heartbeat answers about a lease that is not current.
bool IsRefusal(StatusCode code) {
  return code == StatusCode::kCancelled || code == StatusCode::kFailedPrecondition ||
         code == StatusCode::kNotFound;
}

}  // namespace

int64_t Progress::Total(TaskKind k) const {
  int64_t n = 0;
  for (int64_t c : counts[static_cast<size_t>(k)]) {
    n += c;
  }
  return n;
}

int64_t Progress::Total() const {
  return Total(TaskKind::kMatch) + Total(TaskKind::kExtract) + Total(TaskKind::kTrain);
}

Result<std::unique_ptr<Store>> Store::Open(const std::string& path, Database::Sync sync) {
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<Database> db, Database::Open(path, sync));
  KICKOFF_RETURN_IF_ERROR(MigrateToLatest(*db));
  return std::make_unique<Store>(std::move(db));
}

Result<std::unique_ptr<Store>> Store::OpenReadOnly(const std::string& path) {
  KICKOFF_ASSIGN_OR_RETURN(std::unique_ptr<Database> db, Database::OpenReadOnly(path));
  KICKOFF_ASSIGN_OR_RETURN(int version, SchemaVersion(*db));
  const int latest = EmbeddedMigrations().empty() ? 0 : EmbeddedMigrations().back().version;
  if (version != latest) {
    return Status::FailedPrecondition(path + ": schema version " + std::to_string(version) +
                                      ", this kickoff reads " + std::to_string(latest) +
                                      " (run kickoffd of this version on it once)");
  }
  return std::make_unique<Store>(std::move(db));
}

Store::Store(std::unique_ptr<Database> db) : db_(std::move(db)), rng_(std::random_device{}()) {}

std::string Store::NewAttemptId(int64_t task_id, int64_t attempt) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "%lld-%lld-%016llx", static_cast<long long>(task_id),
                static_cast<long long>(attempt), static_cast<unsigned long long>(rng_()));
  return buf;
}

Result<int64_t> Store::InsertTasks(int64_t batch_id, const std::vector<NewTask>& tasks, int64_t now,
                                   bool if_absent) {
  static const std::string insert =
      "INSERT INTO tasks (batch_id, seq, kind, state, priority, payload, max_attempts, "
      "created_at, updated_at, in_test) VALUES (?, ?, ?, 'queued', ?, ?, ?, ?, ?, ?)";
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(if_absent ? insert + " ON CONFLICT (batch_id, kind, seq) DO NOTHING" : insert));
  int64_t added = 0;
  for (const NewTask& t : tasks) {
    if (t.max_attempts < 1) {
      return Status::InvalidArgument("task " + std::to_string(t.seq) +
                                     ": max_attempts must be >= 1");
    }
    st->Reset();
    st->Bind(1, batch_id)
        .Bind(2, t.seq)
        .Bind(3, Name(t.kind))
        .Bind(4, t.priority)
        .Bind(5, t.payload)
        .Bind(6, t.max_attempts)
        .Bind(7, now)
        .Bind(8, now)
        .Bind(9, static_cast<int64_t>(t.in_test ? 1 : 0));
    KICKOFF_RETURN_IF_ERROR(st->Run());
    added += db_->Changes();
  }
  return added;
}

Result<int64_t> Store::CreateBatch(const NewBatch& batch, int64_t now) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("INSERT INTO batches (name, label, spec, teams, server, created_at) "
                    "VALUES (?, ?, ?, ?, ?, ?)"));
  st->Bind(1, batch.name).Bind(2, batch.label).Bind(3, batch.spec).Bind(4, batch.teams);
  st->Bind(5, batch.server).Bind(6, now);
  KICKOFF_RETURN_IF_ERROR(st->Run());
  int64_t id = db_->LastInsertRowId();
  KICKOFF_RETURN_IF_ERROR(InsertTasks(id, batch.tasks, now, false).status());
  if (batch.tasks.empty()) {
    KICKOFF_RETURN_IF_ERROR(MaybeFinishBatch(id, now));
  }
  KICKOFF_FAILPOINT("kickoffd.store.submit.before_commit");
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return id;
}

Result<int64_t> Store::EnqueueTasks(int64_t batch_id, const std::vector<NewTask>& tasks,
                                    int64_t now) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_ASSIGN_OR_RETURN(BatchRow b, GetBatch(batch_id));
  if (b.cancelled_at) {
    return Status::FailedPrecondition("batch " + std::to_string(batch_id) + " is cancelled");
  }
  KICKOFF_ASSIGN_OR_RETURN(int64_t added, InsertTasks(batch_id, tasks, now, true));
  if (added == 0) {
    return int64_t{0};
  }
  // New work reopens a batch that had looked finished.
  KICKOFF_ASSIGN_OR_RETURN(ScopedStatement st,
                           db_->Prepared("UPDATE batches SET finished_at = NULL WHERE id = ?"));
  st->Bind(1, batch_id);
  KICKOFF_RETURN_IF_ERROR(st->Run());
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return added;
}

Result<std::vector<TaskRow>> Store::LeaseTasks(const LeaseRequest& req) {
  std::vector<TaskRow> leased;
  if (req.slots <= 0 || req.kinds.empty()) {
    return leased;
  }
  if (req.worker.empty()) {
    return Status::InvalidArgument("a lease needs a worker id");
  }
  // Each kind asked for on its own, through the index of its queued tasks
  // (migration 0006): at most `slots` rows a kind, whatever else is queued.
  static const std::string sql = std::string("SELECT ") + kTaskColumns +
                                 " FROM tasks WHERE state = 'queued' AND kind = ? "
                                 "ORDER BY priority DESC, id LIMIT ?";
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  for (size_t k = 0; k < req.kinds.size(); ++k) {
    const TaskKind kind = req.kinds[k];
    if (std::find(req.kinds.begin(), req.kinds.begin() + static_cast<std::ptrdiff_t>(k), kind) !=
        req.kinds.begin() + static_cast<std::ptrdiff_t>(k)) {
      continue;  // asked for twice
    }
    KICKOFF_ASSIGN_OR_RETURN(ScopedStatement pick, db_->Prepared(sql));
    pick->Bind(1, Name(kind)).Bind(2, req.slots);
    while (true) {
      KICKOFF_ASSIGN_OR_RETURN(bool row, pick->Step());
      if (!row) {
        break;
      }
      KICKOFF_ASSIGN_OR_RETURN(TaskRow t, ReadTask(*pick));
      leased.push_back(std::move(t));
    }
  }
  // The highest priority first, then the oldest, across the kinds.
  std::sort(leased.begin(), leased.end(), [](const TaskRow& a, const TaskRow& b) {
    return a.priority != b.priority ? a.priority > b.priority : a.id < b.id;
  });
  if (static_cast<int64_t>(leased.size()) > req.slots) {
    leased.resize(static_cast<size_t>(req.slots));
  }
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement upd,
      db_->Prepared(
          "UPDATE tasks SET state = 'leased', attempts = ?, lease_owner = ?, attempt_id = ?, "
          "lease_expires_at = ?, updated_at = ?, started_at = coalesce(started_at, ?) "
          "WHERE id = ? AND state = 'queued'"));
  for (TaskRow& t : leased) {
    t.attempts += 1;
    t.state = TaskState::kLeased;
    t.lease_owner = req.worker;
    t.attempt_id = NewAttemptId(t.id, t.attempts);
    t.lease_expires_at = req.now + req.lease_ms;
    t.updated_at = req.now;
    if (!t.started_at) {
      t.started_at = req.now;
    }
    upd->Reset();
    upd->Bind(1, t.attempts)
        .Bind(2, req.worker)
        .Bind(3, *t.attempt_id)
        .Bind(4, *t.lease_expires_at);
    upd->Bind(5, req.now).Bind(6, req.now).Bind(7, t.id);
    KICKOFF_RETURN_IF_ERROR(upd->Run());
  }
  KICKOFF_FAILPOINT("kickoffd.store.lease.before_commit");
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return leased;
}

Result<TaskRow> Store::CheckAttempt(int64_t task_id, const std::string& attempt_id) {
  Result<TaskRow> t = GetTask(task_id);
  if (!t.ok()) {
    return t.status();
  }
  if (t->state == TaskState::kCancelled && t->attempt_id == attempt_id) {
    return Status::Cancelled("task " + std::to_string(task_id) + " was cancelled");
  }
  if (t->state != TaskState::kLeased || t->attempt_id != attempt_id) {
    return Status::FailedPrecondition(StaleMessage(task_id, attempt_id));
  }
  return t;
}

Status Store::Heartbeat(int64_t task_id, const std::string& attempt_id, int64_t now,
                        int64_t lease_ms) {
  KICKOFF_ASSIGN_OR_RETURN(std::vector<Status> renewed,
                           RenewLeases({{task_id, attempt_id}}, now, lease_ms));
  return renewed.front();
}

Result<std::vector<Status>> Store::RenewLeases(
    const std::vector<std::pair<int64_t, std::string>>& leases, int64_t now, int64_t lease_ms) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  std::vector<Status> out;
  out.reserve(leases.size());
  for (const auto& [task_id, attempt_id] : leases) {
    // One indexed update when the lease is current; the task is read only
    // to say why it is not.
    KICKOFF_ASSIGN_OR_RETURN(ScopedStatement st,
                             db_->Prepared("UPDATE tasks SET lease_expires_at = ?, updated_at = ? "
                                           "WHERE id = ? AND state = 'leased' AND attempt_id = ?"));
    st->Bind(1, now + lease_ms).Bind(2, now).Bind(3, task_id).Bind(4, attempt_id);
    KICKOFF_RETURN_IF_ERROR(st->Run());
    if (db_->Changes() == 1) {
      out.push_back(Status::Ok());
      continue;
    }
    Result<TaskRow> t = CheckAttempt(task_id, attempt_id);
    if (t.ok()) {
      return Status::Internal("task " + std::to_string(task_id) +
                              ": a current lease that the update did not renew");
    }
    if (!IsRefusal(t.status().code())) {
      return t.status();
    }
    out.push_back(t.status());
  }
  KICKOFF_FAILPOINT("kickoffd.store.heartbeat.before_commit");
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return out;
}

Status Store::InsertOutputs(const Completion& c, int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement art,
      db_->Prepared("INSERT INTO artifacts (task_id, name, size, sha256, path, "
                    "created_at, location, verified) VALUES (?, ?, ?, ?, ?, ?, ?, ?)"));
  for (const ArtifactRow& a : c.artifacts) {
    art->Reset();
    art->Bind(1, c.task_id).Bind(2, a.name).Bind(3, a.size).Bind(4, a.sha256).Bind(5, a.path);
    art->Bind(6, c.now).Bind(7, a.location).Bind(8, a.verified);
    KICKOFF_RETURN_IF_ERROR(art->Run().WithPrefix("artifact " + a.name));
  }
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement sh,
      db_->Prepared("INSERT INTO dataset_shards (task_id, batch_id, team, level, "
                    "samples, path, created_at, sampling) VALUES (?, ?, ?, ?, ?, ?, ?, ?)"));
  for (const ShardRow& s : c.shards) {
    sh->Reset();
    sh->Bind(1, c.task_id).Bind(2, batch_id).Bind(3, s.team).Bind(4, Name(s.level));
    sh->Bind(5, s.samples).Bind(6, s.path).Bind(7, c.now).Bind(8, Name(s.sampling));
    KICKOFF_RETURN_IF_ERROR(sh->Run().WithPrefix("shard " + s.team));
  }
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement mo,
      db_->Prepared("INSERT INTO models (task_id, batch_id, team, level, samples, "
                    "metrics, path, created_at, sampling) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)"));
  for (const ModelRow& m : c.models) {
    mo->Reset();
    mo->Bind(1, c.task_id).Bind(2, batch_id).Bind(3, m.team).Bind(4, Name(m.level));
    mo->Bind(5, m.samples).Bind(6, m.metrics).Bind(7, m.path).Bind(8, c.now);
    mo->Bind(9, Name(m.sampling));
    KICKOFF_RETURN_IF_ERROR(mo->Run().WithPrefix("model " + m.team));
  }
  return Status::Ok();
}

Result<TaskState> Store::Complete(const Completion& c) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_ASSIGN_OR_RETURN(TaskRow t, CheckAttempt(c.task_id, c.attempt_id));

  TaskState next = TaskState::kDone;
  if (!c.success) {
    next = t.attempts < t.max_attempts ? TaskState::kQueued : TaskState::kFailed;
  }
  // completed_attempt and completed_state (?1, the state set here): the
  // answer a repeat of this completion gets (0008_completed_attempt.sql).
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement upd,
      db_->Prepared("UPDATE tasks SET state = ?, lease_owner = NULL, lease_expires_at = NULL, "
                    "last_error = ?, updated_at = ?, finished_at = ?, completed_attempt = ?, "
                    "completed_state = ?1 WHERE id = ?"));
  upd->Bind(1, Name(next));
  upd->Bind(2, c.success ? std::optional<std::string>() : std::optional<std::string>(c.error));
  upd->Bind(3, c.now);
  upd->Bind(4, IsTerminal(next) ? std::optional<int64_t>(c.now) : std::nullopt);
  upd->Bind(5, c.attempt_id);
  upd->Bind(6, c.task_id);
  KICKOFF_RETURN_IF_ERROR(upd->Run());
  if (next == TaskState::kQueued && t.in_test) {
    KICKOFF_RETURN_IF_ERROR(StopNotNeeded(t.batch_id, t.id, c.now));
    if (db_->Changes() > 0) {
      next = TaskState::kNotNeeded;
      KICKOFF_ASSIGN_OR_RETURN(ScopedStatement answer,
                               db_->Prepared("UPDATE tasks SET completed_state = ? WHERE id = ?"));
      answer->Bind(1, Name(next)).Bind(2, c.task_id);
      KICKOFF_RETURN_IF_ERROR(answer->Run());
    }
  }

  if (c.match_result && IsTerminal(next)) {
    const MatchResultRow& r = *c.match_result;
    KICKOFF_ASSIGN_OR_RETURN(
        ScopedStatement st,
        db_->Prepared("INSERT INTO match_results (task_id, batch_id, left_team, right_team, "
                      "left_score, right_score, left_penalty, right_penalty, outcome, validity, "
                      "timings, provenance, exit_status, created_at) "
                      "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)"));
    st->Bind(1, c.task_id).Bind(2, t.batch_id).Bind(3, r.left_team).Bind(4, r.right_team);
    st->Bind(5, r.left_score)
        .Bind(6, r.right_score)
        .Bind(7, r.left_penalty)
        .Bind(8, r.right_penalty);
    st->Bind(9, Name(r.outcome)).Bind(10, r.validity).Bind(11, r.timings).Bind(12, r.provenance);
    st->Bind(13, r.exit_status).Bind(14, c.now);
    KICKOFF_RETURN_IF_ERROR(st->Run());
  }
  if (next == TaskState::kDone) {
    KICKOFF_RETURN_IF_ERROR(InsertOutputs(c, t.batch_id));
  }
  if (IsTerminal(next)) {
    KICKOFF_RETURN_IF_ERROR(MaybeFinishBatch(t.batch_id, c.now));
  }
  KICKOFF_FAILPOINT("kickoffd.store.complete.before_commit");
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return next;
}

Status Store::SetVerified(int64_t task_id, const std::string& name, const std::string& verified) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("UPDATE artifacts SET verified = ? WHERE task_id = ? AND name = ? AND "
                    "location = 'shared'"));
  st->Bind(1, verified).Bind(2, task_id).Bind(3, name);
  return st->Run();
}

Status Store::Release(int64_t task_id, const std::string& attempt_id, int64_t now) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_ASSIGN_OR_RETURN(TaskRow t, CheckAttempt(task_id, attempt_id));
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("UPDATE tasks SET state = 'queued', attempts = max(attempts - 1, 0), "
                    "lease_owner = NULL, lease_expires_at = NULL, updated_at = ? WHERE id = ?"));
  st->Bind(1, now).Bind(2, task_id);
  KICKOFF_RETURN_IF_ERROR(st->Run());
  if (t.in_test) {
    KICKOFF_RETURN_IF_ERROR(StopNotNeeded(t.batch_id, t.id, now));
    KICKOFF_RETURN_IF_ERROR(MaybeFinishBatch(t.batch_id, now));
  }
  return tx.Commit();
}

Result<std::vector<int64_t>> Store::ExpireLeases(int64_t now) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  std::vector<std::pair<int64_t, int64_t>> expired;  // id, batch
  std::vector<int64_t> ids;
  {
    KICKOFF_ASSIGN_OR_RETURN(
        ScopedStatement st,
        db_->Prepared("SELECT id, batch_id FROM tasks WHERE state = 'leased' AND "
                      "lease_expires_at <= ?"));
    st->Bind(1, now);
    while (true) {
      KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
      if (!row) {
        break;
      }
      expired.emplace_back(st->Int(0), st->Int(1));
    }
  }
  // Sorted here: an ORDER BY id made SQLite walk the whole table (every
  // second, from the lease reaper) instead of the index of the leased tasks.
  std::sort(expired.begin(), expired.end());
  for (const auto& [id, batch] : expired) {
    ids.push_back(id);
  }
  if (expired.empty()) {
    return ids;
  }
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement upd,
      db_->Prepared("UPDATE tasks SET state = CASE WHEN attempts < max_attempts THEN 'queued' "
                    "ELSE 'failed' END, finished_at = CASE WHEN attempts < max_attempts THEN NULL "
                    "ELSE ?1 END, last_error = 'lease of ' || coalesce(lease_owner, '?') || "
                    "' expired', lease_owner = NULL, lease_expires_at = NULL, updated_at = ?1 "
                    "WHERE id = ?2"));
  for (const auto& [id, batch] : expired) {
    upd->Reset();
    upd->Bind(1, now).Bind(2, id);
    KICKOFF_RETURN_IF_ERROR(upd->Run());
  }
  for (const auto& [id, batch] : expired) {
    KICKOFF_RETURN_IF_ERROR(StopNotNeeded(batch, id, now));
    KICKOFF_RETURN_IF_ERROR(MaybeFinishBatch(batch, now));
  }
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return ids;
}

Result<int64_t> Store::CancelBatch(int64_t batch_id, int64_t now) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_ASSIGN_OR_RETURN(BatchRow b, GetBatch(batch_id));
  (void)b;
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(
          "UPDATE tasks SET state = 'cancelled', lease_expires_at = NULL, updated_at = ?1, "
          "finished_at = ?1 WHERE batch_id = ?2 AND state IN ('queued', 'leased')"));
  st->Bind(1, now).Bind(2, batch_id);
  KICKOFF_RETURN_IF_ERROR(st->Run());
  int64_t n = db_->Changes();
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement b2,
      db_->Prepared("UPDATE batches SET cancelled_at = coalesce(cancelled_at, ?1) WHERE id = ?2"));
  b2->Bind(1, now).Bind(2, batch_id);
  KICKOFF_RETURN_IF_ERROR(b2->Run());
  KICKOFF_RETURN_IF_ERROR(MaybeFinishBatch(batch_id, now));
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return n;
}

Result<int64_t> Store::RetryFailed(int64_t batch_id, int64_t now) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_ASSIGN_OR_RETURN(BatchRow b, GetBatch(batch_id));
  if (b.cancelled_at) {
    return Status::FailedPrecondition("batch " + std::to_string(batch_id) + " is cancelled");
  }
  // A failed match may carry the result of its last attempt; the retry will
  // write a new one. The failed matches of a decided sequential test are not
  // needed: they stay as they are.
  static const std::string retried =
      "batch_id = ?2 AND state = 'failed' AND NOT (in_test = 1 AND EXISTS (SELECT 1 FROM "
      "sequential_decisions WHERE batch_id = ?2))";
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement del,
      db_->Prepared("DELETE FROM match_results WHERE task_id IN (SELECT id FROM tasks WHERE " +
                    retried + ")"));
  del->Bind(2, batch_id);
  KICKOFF_RETURN_IF_ERROR(del->Run());
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("UPDATE tasks SET state = 'queued', attempts = 0, attempt_id = NULL, "
                    "finished_at = NULL, updated_at = ?1 WHERE " +
                    retried));
  st->Bind(1, now).Bind(2, batch_id);
  KICKOFF_RETURN_IF_ERROR(st->Run());
  int64_t n = db_->Changes();
  if (n > 0) {
    KICKOFF_ASSIGN_OR_RETURN(ScopedStatement b2,
                             db_->Prepared("UPDATE batches SET finished_at = NULL WHERE id = ?"));
    b2->Bind(1, batch_id);
    KICKOFF_RETURN_IF_ERROR(b2->Run());
  }
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return n;
}

Result<bool> Store::DecideSequential(int64_t batch_id, const std::string& decision, int64_t now) {
  Transaction tx(*db_);
  KICKOFF_RETURN_IF_ERROR(tx.status());
  KICKOFF_ASSIGN_OR_RETURN(BatchRow b, GetBatch(batch_id));
  (void)b;
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("INSERT INTO sequential_decisions (batch_id, decision, decided_at) "
                    "VALUES (?, ?, ?) ON CONFLICT (batch_id) DO NOTHING"));
  st->Bind(1, batch_id).Bind(2, decision).Bind(3, now);
  KICKOFF_RETURN_IF_ERROR(st->Run());
  const bool recorded = db_->Changes() > 0;
  KICKOFF_RETURN_IF_ERROR(StopNotNeeded(batch_id, std::nullopt, now));
  KICKOFF_RETURN_IF_ERROR(MaybeFinishBatch(batch_id, now));
  KICKOFF_RETURN_IF_ERROR(tx.Commit());
  return recorded;
}

Status Store::StopNotNeeded(int64_t batch_id, std::optional<int64_t> task_id, int64_t now) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("UPDATE tasks SET state = 'not_needed', updated_at = ?1, finished_at = ?1 "
                    "WHERE batch_id = ?2 AND in_test = 1 AND state = 'queued' AND "
                    "(?3 IS NULL OR id = ?3) AND "
                    "EXISTS (SELECT 1 FROM sequential_decisions WHERE batch_id = ?2)"));
  st->Bind(1, now).Bind(2, batch_id).Bind(3, task_id);
  return st->Run();
}

Status Store::MaybeFinishBatch(int64_t batch_id, int64_t now) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("UPDATE batches SET finished_at = ?1 WHERE id = ?2 AND finished_at IS NULL AND "
                    "NOT EXISTS (SELECT 1 FROM tasks WHERE batch_id = ?2 AND state IN ('queued', "
                    "'leased'))"));
  st->Bind(1, now).Bind(2, batch_id);
  return st->Run();
}

}  // namespace kickoff::db
