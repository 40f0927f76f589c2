// The store's reads: batches, tasks, progress, results, artifacts, shards,
// models, the batch's match times and the totals of the metrics.
#include <algorithm>

#include "db/store.h"
#include "db/store_rows.h"

namespace kickoff::db {

using namespace rows;  // NOLINT: the row readers

Result<BatchRow> Store::GetBatch(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(std::string("SELECT ") + kBatchColumns + " FROM batches WHERE id = ?"));
  st->Bind(1, batch_id);
  KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
  if (!row) {
    return Status::NotFound("no batch " + std::to_string(batch_id));
  }
  return ReadBatch(*st);
}

Result<std::vector<BatchRow>> Store::ListBatches(const std::optional<std::string>& label,
                                                 int64_t limit) {
  std::string sql = std::string("SELECT ") + kBatchColumns + " FROM batches";
  if (label) {
    sql += " WHERE label = ?1";
  }
  sql += " ORDER BY id DESC LIMIT ?2";
  KICKOFF_ASSIGN_OR_RETURN(ScopedStatement st, db_->Prepared(sql));
  if (label) {
    st->Bind(1, *label);
  }
  st->Bind(2, limit > 0 ? limit : int64_t{-1});
  std::vector<BatchRow> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
    if (!row) {
      break;
    }
    out.push_back(ReadBatch(*st));
  }
  return out;
}

Result<std::optional<std::string>> Store::GetSequentialDecision(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("SELECT decision FROM sequential_decisions WHERE batch_id = ?"));
  st->Bind(1, batch_id);
  KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
  if (!row) {
    return std::optional<std::string>();
  }
  return std::optional<std::string>(st->Text(0));
}

Result<TaskRow> Store::GetTask(int64_t task_id) {
  KICKOFF_ASSIGN_OR_RETURN(ScopedStatement st, db_->Prepared(std::string("SELECT ") + kTaskColumns +
                                                             " FROM tasks WHERE id = ?"));
  st->Bind(1, task_id);
  KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
  if (!row) {
    return Status::NotFound("no task " + std::to_string(task_id));
  }
  return ReadTask(*st);
}

Result<std::vector<TaskRow>> Store::ListTasks(int64_t batch_id, std::optional<TaskKind> kind) {
  std::string sql = std::string("SELECT ") + kTaskColumns + " FROM tasks WHERE batch_id = ?1";
  if (kind) {
    sql += " AND kind = ?2";
  }
  sql += " ORDER BY id";
  KICKOFF_ASSIGN_OR_RETURN(ScopedStatement st, db_->Prepared(sql));
  st->Bind(1, batch_id);
  if (kind) {
    st->Bind(2, Name(*kind));
  }
  std::vector<TaskRow> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
    if (!row) {
      break;
    }
    KICKOFF_ASSIGN_OR_RETURN(TaskRow t, ReadTask(*st));
    out.push_back(std::move(t));
  }
  return out;
}

Result<Progress> Store::GetProgress(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("SELECT kind, state, count(*) FROM tasks WHERE batch_id = ? "
                    "GROUP BY kind, state"));
  st->Bind(1, batch_id);
  return ReadProgress(*st);
}

Result<bool> Store::HasTask(int64_t batch_id, TaskKind kind, bool open_only) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(open_only
                        ? "SELECT EXISTS (SELECT 1 FROM tasks WHERE batch_id = ? AND "
                          "kind = ? AND state IN ('queued', 'leased'))"
                        : "SELECT EXISTS (SELECT 1 FROM tasks WHERE batch_id = ? AND kind = ?)"));
  st->Bind(1, batch_id).Bind(2, Name(kind));
  KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
  return row && st->Int(0) != 0;
}

namespace {

constexpr const char* kMatchResultColumns =
    "SELECT task_id, batch_id, left_team, right_team, left_score, right_score, "
    "left_penalty, right_penalty, outcome, validity, timings, provenance, "
    "exit_status, created_at FROM match_results ";

Result<MatchResultRow> ReadMatchResult(Statement& st) {
  MatchResultRow r;
  r.task_id = st.Int(0);
  r.batch_id = st.Int(1);
  r.left_team = st.Text(2);
  r.right_team = st.Text(3);
  r.left_score = st.OptInt(4);
  r.right_score = st.OptInt(5);
  r.left_penalty = st.OptInt(6);
  r.right_penalty = st.OptInt(7);
  auto outcome = ParseMatchOutcome(st.Text(8));
  if (!outcome) {
    return Status::Corruption("unknown outcome '" + st.Text(8) + "' for task " +
                              std::to_string(r.task_id));
  }
  r.outcome = *outcome;
  r.validity = st.Text(9);
  r.timings = st.Text(10);
  r.provenance = st.Text(11);
  r.exit_status = st.Text(12);
  r.created_at = st.Int(13);
  return r;
}

}  // namespace

Result<std::vector<MatchResultRow>> Store::ListMatchResults(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(std::string(kMatchResultColumns) + "WHERE batch_id = ? ORDER BY task_id"));
  st->Bind(1, batch_id);
  std::vector<MatchResultRow> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
    if (!row) {
      break;
    }
    KICKOFF_ASSIGN_OR_RETURN(MatchResultRow r, ReadMatchResult(*st));
    out.push_back(std::move(r));
  }
  return out;
}

Result<std::vector<Store::BriefMatch>> Store::ListBriefMatches(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(
          "SELECT t.id, t.seq, t.state, t.attempts, t.started_at, t.finished_at, t.last_error, "
          "json_extract(t.payload, '$.match.left'), json_extract(t.payload, '$.match.right'), "
          "json_extract(t.payload, '$.match.seed'), r.outcome, r.left_score, r.right_score, "
          "r.left_penalty, r.right_penalty, json_extract(r.provenance, '$.port'), "
          "json_extract(r.provenance, '$.worker'), json_extract(r.provenance, '$.detail') "
          "FROM tasks t LEFT JOIN match_results r ON r.task_id = t.id "
          "WHERE t.batch_id = ? AND t.kind = 'match' ORDER BY t.id"));
  st->Bind(1, batch_id);
  std::vector<BriefMatch> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
    if (!row) {
      break;
    }
    BriefMatch m;
    m.task_id = st->Int(0);
    m.seq = st->Int(1);
    const std::optional<TaskState> state = ParseTaskState(st->Text(2));
    const std::optional<MatchOutcome> outcome =
        st->IsNull(10) ? std::nullopt : ParseMatchOutcome(st->Text(10));
    if (!state || (!st->IsNull(10) && !outcome)) {
      return Status::Corruption("task " + std::to_string(m.task_id) + " has state '" + st->Text(2) +
                                "' and outcome '" + st->Text(10) + "'");
    }
    m.state = *state;
    m.attempts = st->Int(3);
    m.started_at = st->OptInt(4);
    m.finished_at = st->OptInt(5);
    m.last_error = st->OptText(6);
    m.left = st->Text(7);
    m.right = st->Text(8);
    m.seed = st->Int(9);
    m.outcome = outcome;
    m.left_score = st->OptInt(11);
    m.right_score = st->OptInt(12);
    m.left_penalty = st->OptInt(13);
    m.right_penalty = st->OptInt(14);
    m.port = st->OptInt(15);
    m.worker = st->OptText(16);
    m.detail = st->OptText(17);
    out.push_back(std::move(m));
  }
  return out;
}

Result<std::optional<MatchResultRow>> Store::GetMatchResult(int64_t task_id) {
  KICKOFF_ASSIGN_OR_RETURN(ScopedStatement st,
                           db_->Prepared(std::string(kMatchResultColumns) + "WHERE task_id = ?"));
  st->Bind(1, task_id);
  KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
  if (!row) {
    return std::optional<MatchResultRow>();
  }
  KICKOFF_ASSIGN_OR_RETURN(MatchResultRow r, ReadMatchResult(*st));
  return std::optional<MatchResultRow>(std::move(r));
}

namespace {

constexpr const char* kArtifactColumns =
    "SELECT task_id, name, size, sha256, path, created_at, location, verified FROM artifacts ";

Result<std::vector<ArtifactRow>> ArtifactRows(Statement& st) {
  std::vector<ArtifactRow> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) {
      break;
    }
    out.push_back({st.Int(0), st.Text(1), st.Int(2), st.Text(3), st.Text(4), st.Int(5), st.Text(6),
                   st.Text(7)});
  }
  return out;
}

}  // namespace

Result<std::vector<ArtifactRow>> Store::ListArtifacts(int64_t task_id) {
  KICKOFF_ASSIGN_OR_RETURN(ScopedStatement st, db_->Prepared(std::string(kArtifactColumns) +
                                                             "WHERE task_id = ? ORDER BY name"));
  st->Bind(1, task_id);
  return ArtifactRows(*st);
}

Result<std::vector<ArtifactRow>> Store::ListUnverified(int64_t limit) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(std::string(kArtifactColumns) + "WHERE verified = 'size' ORDER BY id LIMIT ?"));
  st->Bind(1, limit);
  return ArtifactRows(*st);
}

Result<std::vector<ShardRow>> Store::ListShards(const std::optional<std::string>& team,
                                                std::optional<FeatureLevel> level,
                                                std::optional<int64_t> batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(
          "SELECT task_id, batch_id, team, level, samples, path, created_at, sampling "
          "FROM dataset_shards WHERE (?1 IS NULL OR team = ?1) AND (?2 IS NULL OR level = ?2) "
          "AND (?3 IS NULL OR batch_id = ?3) ORDER BY id"));
  st->Bind(1, team);
  st->Bind(2, level ? std::optional<std::string>(std::string(Name(*level))) : std::nullopt);
  st->Bind(3, batch_id);
  std::vector<ShardRow> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
    if (!row) {
      break;
    }
    auto lvl = ParseFeatureLevel(st->Text(3));
    if (!lvl) {
      return Status::Corruption("unknown level '" + st->Text(3) + "' in dataset_shards");
    }
    auto sampling = ParseSampling(st->Text(7));
    if (!sampling) {
      return Status::Corruption("unknown sampling '" + st->Text(7) + "' in dataset_shards");
    }
    out.push_back({st->Int(0), st->Int(1), st->Text(2), *lvl, st->Int(4), st->Text(5), st->Int(6),
                   *sampling});
  }
  return out;
}

Result<std::vector<ModelRow>> Store::ListModels(const std::optional<std::string>& team) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(
          "SELECT task_id, batch_id, team, level, samples, metrics, path, created_at, sampling "
          "FROM models WHERE (?1 IS NULL OR team = ?1) ORDER BY id"));
  st->Bind(1, team);
  std::vector<ModelRow> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
    if (!row) {
      break;
    }
    auto lvl = ParseFeatureLevel(st->Text(3));
    if (!lvl) {
      return Status::Corruption("unknown level '" + st->Text(3) + "' in models");
    }
    auto sampling = ParseSampling(st->Text(8));
    if (!sampling) {
      return Status::Corruption("unknown sampling '" + st->Text(8) + "' in models");
    }
    out.push_back({st->Int(0), st->Int(1), st->Text(2), *lvl, st->Int(4), st->Text(5), st->Text(6),
                   st->Int(7), *sampling});
  }
  return out;
}

Result<Store::MatchTimes> Store::GetMatchTimes(int64_t batch_id) {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("SELECT min(started_at), max(CASE WHEN state = 'done' THEN finished_at END), "
                    "sum(state = 'done') FROM tasks WHERE batch_id = ? AND kind = 'match'"));
  st->Bind(1, batch_id);
  KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
  MatchTimes t;
  if (row) {
    t.first_started = st->OptInt(0);
    t.last_finished = st->OptInt(1);
    t.done = st->OptInt(2).value_or(0);
  }
  return t;
}

Result<Progress> Store::GetTotalProgress() {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared("SELECT kind, state, count(*) FROM tasks GROUP BY kind, state"));
  return ReadProgress(*st);
}

Result<std::vector<std::pair<std::string, int64_t>>> Store::CountOutcomes() {
  KICKOFF_ASSIGN_OR_RETURN(
      ScopedStatement st,
      db_->Prepared(
          "SELECT outcome, count(*) FROM match_results GROUP BY outcome ORDER BY outcome"));
  std::vector<std::pair<std::string, int64_t>> out;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st->Step());
    if (!row) {
      break;
    }
    out.emplace_back(st->Text(0), st->Int(1));
  }
  return out;
}

}  // namespace kickoff::db
