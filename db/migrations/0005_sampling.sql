-- kickoff: rebuilds tables (run with foreign keys off, checked before commit)
-- Samplings (core/enums.h Sampling): a shard and a model now say which
-- sampling of the log they hold, 'pass' (every row before this migration)
-- or 'possession'. One extract task writes a shard per team, level and
-- sampling, so dataset_shards' unique key gains the sampling; SQLite cannot
-- change a UNIQUE constraint in place, so the table is rebuilt, rows and ids
-- as they were. models only gains the column.
CREATE TABLE dataset_shards_0005 (
  id          INTEGER PRIMARY KEY,
  task_id     INTEGER NOT NULL REFERENCES tasks(id),
  batch_id    INTEGER NOT NULL REFERENCES batches(id),
  team        TEXT NOT NULL,
  level       TEXT NOT NULL CHECK (level IN ('low', 'mid', 'high')),
  samples     INTEGER NOT NULL CHECK (samples >= 0),
  path        TEXT NOT NULL,
  created_at  INTEGER NOT NULL,
  sampling    TEXT NOT NULL DEFAULT 'pass' CHECK (sampling IN ('pass', 'possession')),
  UNIQUE (task_id, team, level, sampling)
);
INSERT INTO dataset_shards_0005 (id, task_id, batch_id, team, level, samples, path, created_at)
  SELECT id, task_id, batch_id, team, level, samples, path, created_at FROM dataset_shards;
DROP TABLE dataset_shards;
ALTER TABLE dataset_shards_0005 RENAME TO dataset_shards;
CREATE INDEX dataset_shards_by_team ON dataset_shards(team, level, sampling);

ALTER TABLE models ADD COLUMN sampling TEXT NOT NULL DEFAULT 'pass'
  CHECK (sampling IN ('pass', 'possession'));
