-- A batch's status (task counts by kind and state, first start, last finish)
-- read from this index alone: without it every status read every task row,
-- payload included (about 10 MB for a 2,000-match batch).
CREATE INDEX tasks_by_batch_kind ON tasks(batch_id, kind, state, started_at, finished_at);
