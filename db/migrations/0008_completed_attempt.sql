-- The attempt whose completion was stored last, and the state its commit
-- left the task in: a completion that attempt repeats (its worker never saw
-- the answer, because kickoffd or the connection went away after the
-- commit) is answered as the first was, and changes nothing
-- (orchestrator/coordinator.cc, Complete).
ALTER TABLE tasks ADD COLUMN completed_attempt TEXT;
ALTER TABLE tasks ADD COLUMN completed_state TEXT;
