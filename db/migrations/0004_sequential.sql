-- kickoff: rebuilds tables (run with foreign keys off, checked before commit)
-- Sequential tests (core/sequential_spec.h). A task can now be 'not_needed':
-- a match of a sequential test that was decided before it was played. A
-- task's in_test says that it is one of its batch's sequential test; such a
-- task never goes back to the queue once the test is decided. SQLite cannot
-- change a CHECK constraint in place, so tasks is rebuilt, rows, ids and
-- indexes as they were.
CREATE TABLE tasks_0004 (
  id                INTEGER PRIMARY KEY,
  batch_id          INTEGER NOT NULL REFERENCES batches(id),
  seq               INTEGER NOT NULL,  -- order within the batch (match index for matches)
  kind              TEXT NOT NULL CHECK (kind IN ('match', 'extract', 'train')),
  state             TEXT NOT NULL CHECK (state IN ('queued', 'leased', 'done', 'failed', 'cancelled',
                                                   'not_needed')),
  priority          INTEGER NOT NULL DEFAULT 0,
  payload           TEXT NOT NULL,     -- what to run (JSON)
  attempts          INTEGER NOT NULL DEFAULT 0,
  max_attempts      INTEGER NOT NULL CHECK (max_attempts >= 1),
  lease_owner       TEXT,
  attempt_id        TEXT,
  lease_expires_at  INTEGER,
  last_error        TEXT,
  created_at        INTEGER NOT NULL,
  updated_at        INTEGER NOT NULL,
  started_at        INTEGER,
  finished_at       INTEGER,
  in_test           INTEGER NOT NULL DEFAULT 0 CHECK (in_test IN (0, 1)),
  UNIQUE (batch_id, kind, seq)
);
INSERT INTO tasks_0004 (id, batch_id, seq, kind, state, priority, payload, attempts, max_attempts,
                        lease_owner, attempt_id, lease_expires_at, last_error, created_at,
                        updated_at, started_at, finished_at)
  SELECT id, batch_id, seq, kind, state, priority, payload, attempts, max_attempts, lease_owner,
         attempt_id, lease_expires_at, last_error, created_at, updated_at, started_at, finished_at
  FROM tasks;
DROP TABLE tasks;
ALTER TABLE tasks_0004 RENAME TO tasks;
CREATE INDEX tasks_by_batch ON tasks(batch_id, state);
CREATE INDEX tasks_ready ON tasks(priority DESC, id) WHERE state = 'queued';
CREATE INDEX tasks_leased ON tasks(lease_expires_at) WHERE state = 'leased';
CREATE INDEX tasks_by_batch_kind ON tasks(batch_id, kind, state, started_at, finished_at);

-- The decision of a batch's sequential test, once (analysis/sprt.h).
CREATE TABLE sequential_decisions (
  batch_id    INTEGER PRIMARY KEY REFERENCES batches(id),
  decision    TEXT NOT NULL,   -- JSON: verdict, llr, bounds, units, matches
  decided_at  INTEGER NOT NULL
);
