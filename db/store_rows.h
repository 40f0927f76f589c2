// How the store reads its rows: the column lists of its SELECTs and the
// readers of a row into its type. For db/store*.cc only.
#ifndef KICKOFF_DB_STORE_ROWS_H_
#define KICKOFF_DB_STORE_ROWS_H_

#include "db/database.h"
#include "db/store.h"

namespace kickoff::db::rows {

constexpr const char* kTaskColumns =
    "id, batch_id, seq, kind, state, priority, payload, attempts, max_attempts, lease_owner, "
    "attempt_id, lease_expires_at, last_error, created_at, updated_at, started_at, finished_at, "
    "in_test, completed_attempt, completed_state";

constexpr const char* kBatchColumns =
    "id, name, label, spec, teams, server, created_at, finished_at, cancelled_at";

inline Result<TaskRow> ReadTask(const Statement& row) {
  TaskRow t;
  t.id = row.Int(0);
  t.batch_id = row.Int(1);
  t.seq = row.Int(2);
  auto kind = ParseTaskKind(row.Text(3));
  auto state = ParseTaskState(row.Text(4));
  if (!kind || !state) {
    return Status::Corruption("task " + std::to_string(t.id) + " has kind '" + row.Text(3) +
                              "' and state '" + row.Text(4) + "'");
  }
  t.kind = *kind;
  t.state = *state;
  t.priority = row.Int(5);
  t.payload = row.Text(6);
  t.attempts = row.Int(7);
  t.max_attempts = row.Int(8);
  t.lease_owner = row.OptText(9);
  t.attempt_id = row.OptText(10);
  t.lease_expires_at = row.OptInt(11);
  t.last_error = row.OptText(12);
  t.created_at = row.Int(13);
  t.updated_at = row.Int(14);
  t.started_at = row.OptInt(15);
  t.finished_at = row.OptInt(16);
  t.in_test = row.Int(17) != 0;
  t.completed_attempt = row.OptText(18);
  t.completed_state = row.OptText(19);
  return t;
}

inline BatchRow ReadBatch(const Statement& row) {
  BatchRow b;
  b.id = row.Int(0);
  b.name = row.Text(1);
  b.label = row.OptText(2);
  b.spec = row.Text(3);
  b.teams = row.Text(4);
  b.server = row.Text(5);
  b.created_at = row.Int(6);
  b.finished_at = row.OptInt(7);
  b.cancelled_at = row.OptInt(8);
  return b;
}

// Rows of (kind, state, count) into counts.
inline Result<Progress> ReadProgress(Statement& st) {
  Progress p;
  while (true) {
    KICKOFF_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) {
      break;
    }
    auto kind = ParseTaskKind(st.Text(0));
    auto state = ParseTaskState(st.Text(1));
    if (!kind || !state) {
      return Status::Corruption("unknown task kind '" + st.Text(0) + "' or state '" + st.Text(1) +
                                "'");
    }
    p.counts[static_cast<size_t>(*kind)][static_cast<size_t>(*state)] = st.Int(2);
  }
  return p;
}

}  // namespace kickoff::db::rows

#endif  // KICKOFF_DB_STORE_ROWS_H_
