-- Artifacts a worker wrote into the shared artifact root (kickoffd and the
-- worker --artifact-root) instead of uploading them. location 'data': path
-- is relative to kickoffd's data directory; 'shared': relative to the
-- artifact root. verified: 'digest' (kickoffd hashed the bytes), 'size'
-- (only the size was checked so far), 'mismatch' (the bytes in the root no
-- longer have the recorded sha256).
ALTER TABLE artifacts ADD COLUMN location TEXT NOT NULL DEFAULT 'data'
  CHECK (location IN ('data', 'shared'));
ALTER TABLE artifacts ADD COLUMN verified TEXT NOT NULL DEFAULT 'digest'
  CHECK (verified IN ('digest', 'size', 'mismatch'));
-- The verifier's queue after a restart: the shared artifacts not yet hashed.
CREATE INDEX artifacts_unverified ON artifacts(id) WHERE verified = 'size';
