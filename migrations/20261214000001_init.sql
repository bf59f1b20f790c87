-- deckvib schema v1: specs with immutable revisions, the job queue, reports.
-- Times are Unix epoch milliseconds (INTEGER) so lease and backoff comparisons are exact.

-- Cabins and vessels. A spec row never changes its content: a PUT adds a revision,
-- a DELETE archives (the rows stay for traceability).
CREATE TABLE specs (
    id              TEXT    PRIMARY KEY,             -- UUID v7 (time-ordered: the list order)
    collection      TEXT    NOT NULL CHECK (collection IN ('cabin', 'vessel')),
    latest_revision INTEGER NOT NULL CHECK (latest_revision >= 1),
    created_at      INTEGER NOT NULL,
    updated_at      INTEGER NOT NULL,
    archived_at     INTEGER                          -- NULL = active
) STRICT;

CREATE INDEX specs_list ON specs (collection, id);

CREATE TABLE spec_revisions (
    spec_id    TEXT    NOT NULL REFERENCES specs (id),
    revision   INTEGER NOT NULL CHECK (revision >= 1),
    body       TEXT    NOT NULL,                     -- the validated spec JSON as submitted
    created_at INTEGER NOT NULL,
    PRIMARY KEY (spec_id, revision)
) STRICT;

-- The queue. The row is the truth: status, attempt, lease and fence live here.
CREATE TABLE jobs (
    id               TEXT    PRIMARY KEY,            -- UUID v7
    kind             TEXT    NOT NULL,
    status           TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    input            TEXT    NOT NULL,               -- resolved inline input the worker runs
    input_hash       TEXT    NOT NULL,
    cabin_id         TEXT    REFERENCES specs (id),  -- set when the input referenced a stored cabin
    cabin_revision   INTEGER,
    priority         INTEGER NOT NULL DEFAULT 0,     -- lower runs first
    attempt          INTEGER NOT NULL DEFAULT 0,
    max_attempts     INTEGER NOT NULL CHECK (max_attempts >= 1),
    progress         REAL    NOT NULL DEFAULT 0,
    error            TEXT,
    cancel_requested INTEGER NOT NULL DEFAULT 0,
    locked_by        TEXT,                           -- worker id holding the lease
    lease_expires_at INTEGER,
    run_at           INTEGER NOT NULL,               -- not claimed before (backoff)
    idempotency_key  TEXT    UNIQUE,
    request_hash     TEXT,                           -- hash of the request an idempotency key was used with
    report_job_id    TEXT,                           -- job whose report this one reuses (same input hash)
    created_at       INTEGER NOT NULL,
    started_at       INTEGER,
    finished_at      INTEGER
) STRICT;

CREATE INDEX jobs_claim ON jobs (priority, run_at, id) WHERE status = 'queued';
CREATE INDEX jobs_lease ON jobs (lease_expires_at) WHERE status = 'running';
CREATE INDEX jobs_status ON jobs (status, id);
CREATE INDEX jobs_kind ON jobs (kind, id);
CREATE INDEX jobs_hash ON jobs (input_hash) WHERE status = 'succeeded';

-- One report per executed job, written in the same transaction as the completion.
CREATE TABLE reports (
    job_id     TEXT    PRIMARY KEY REFERENCES jobs (id),
    input_hash TEXT    NOT NULL,
    body       TEXT    NOT NULL,
    created_at INTEGER NOT NULL
) STRICT;

-- Append-only log of terminal transitions (and rescues), written in the transaction of the
-- transition itself: the audit trail of who finished what, at which attempt.
CREATE TABLE job_events (
    id        INTEGER PRIMARY KEY,
    job_id    TEXT    NOT NULL REFERENCES jobs (id),
    attempt   INTEGER NOT NULL,
    event     TEXT    NOT NULL,   -- succeeded | failed | cancelled | retry | released
    worker_id TEXT,
    detail    TEXT,
    at        INTEGER NOT NULL
) STRICT;

CREATE INDEX job_events_job ON job_events (job_id);
