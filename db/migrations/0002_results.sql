-- What tasks produce: match results, artifacts, dataset shards, models.
CREATE TABLE match_results (
  task_id        INTEGER PRIMARY KEY REFERENCES tasks(id),
  batch_id       INTEGER NOT NULL REFERENCES batches(id),
  left_team      TEXT NOT NULL,
  right_team     TEXT NOT NULL,
  left_score     INTEGER,
  right_score    INTEGER,
  left_penalty   INTEGER,
  right_penalty  INTEGER,
  outcome        TEXT NOT NULL CHECK (outcome IN ('completed', 'invalid', 'timeout', 'stalled',
                   'server_failed', 'team_failed', 'spawn_failed', 'cancelled')),
  validity       TEXT NOT NULL DEFAULT '{}',   -- players present per side over time (JSON)
  timings        TEXT NOT NULL DEFAULT '{}',   -- spawn, kick-off, end (JSON)
  provenance     TEXT NOT NULL DEFAULT '{}',   -- server version, seeds, options, hashes (JSON)
  exit_status    TEXT NOT NULL DEFAULT '{}',   -- per process (JSON)
  created_at     INTEGER NOT NULL
);
CREATE INDEX match_results_by_batch ON match_results(batch_id);

CREATE TABLE artifacts (
  id          INTEGER PRIMARY KEY,
  task_id     INTEGER NOT NULL REFERENCES tasks(id),
  name        TEXT NOT NULL,
  size        INTEGER NOT NULL CHECK (size >= 0),
  sha256      TEXT NOT NULL CHECK (length(sha256) = 64),
  path        TEXT NOT NULL,
  created_at  INTEGER NOT NULL,
  UNIQUE (task_id, name)
);

CREATE TABLE dataset_shards (
  id          INTEGER PRIMARY KEY,
  task_id     INTEGER NOT NULL REFERENCES tasks(id),
  batch_id    INTEGER NOT NULL REFERENCES batches(id),
  team        TEXT NOT NULL,
  level       TEXT NOT NULL CHECK (level IN ('low', 'mid', 'high')),
  samples     INTEGER NOT NULL CHECK (samples >= 0),
  path        TEXT NOT NULL,
  created_at  INTEGER NOT NULL,
  UNIQUE (task_id, team, level)
);
CREATE INDEX dataset_shards_by_team ON dataset_shards(team, level);

CREATE TABLE models (
  id          INTEGER PRIMARY KEY,
  task_id     INTEGER NOT NULL REFERENCES tasks(id),
  batch_id    INTEGER NOT NULL REFERENCES batches(id),
  team        TEXT NOT NULL,
  level       TEXT NOT NULL CHECK (level IN ('low', 'mid', 'high')),
  samples     INTEGER NOT NULL CHECK (samples >= 0),
  metrics     TEXT NOT NULL DEFAULT '{}',   -- top-1, top-2, learning curve (JSON)
  path        TEXT NOT NULL,
  created_at  INTEGER NOT NULL,
  UNIQUE (task_id, team, level)
);
CREATE INDEX models_by_team ON models(team, level);
