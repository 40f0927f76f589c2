-- Leasing asks for each kind on its own (db/store.cc, LeaseTasks) through
-- this index, so that a lease for a kind few queued tasks have does not walk
-- past every queued task of the others: with 200,000 queued matches, a lease
-- of train tasks walked the old index (priority, id) from end to end.
DROP INDEX tasks_ready;
CREATE INDEX tasks_ready ON tasks(kind, priority DESC, id) WHERE state = 'queued';
