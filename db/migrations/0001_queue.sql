-- Batches and their tasks: the queue. Times are Unix milliseconds.
CREATE TABLE batches (
  id            INTEGER PRIMARY KEY,
  name          TEXT NOT NULL,
  label         TEXT,
  spec          TEXT NOT NULL,   -- the batch spec as submitted (JSON)
  teams         TEXT NOT NULL,   -- the team registry it was validated against (JSON)
  server        TEXT NOT NULL,   -- the server profile it was validated against (JSON)
  created_at    INTEGER NOT NULL,
  finished_at   INTEGER,
  cancelled_at  INTEGER
);
CREATE INDEX batches_by_label ON batches(label, id);

CREATE TABLE tasks (
  id                INTEGER PRIMARY KEY,
  batch_id          INTEGER NOT NULL REFERENCES batches(id),
  seq               INTEGER NOT NULL,  -- order within the batch (match index for matches)
  kind              TEXT NOT NULL CHECK (kind IN ('match', 'extract', 'train')),
  state             TEXT NOT NULL CHECK (state IN ('queued', 'leased', 'done', 'failed', 'cancelled')),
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
  UNIQUE (batch_id, kind, seq)
);
CREATE INDEX tasks_by_batch ON tasks(batch_id, state);
CREATE INDEX tasks_ready ON tasks(priority DESC, id) WHERE state = 'queued';
CREATE INDEX tasks_leased ON tasks(lease_expires_at) WHERE state = 'leased';
