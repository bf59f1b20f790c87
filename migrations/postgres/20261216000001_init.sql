-- deckvib schema on PostgreSQL: the same tables, columns and rules as the SQLite migrations
-- (../20261214000001_init.sql and later) in their current form. Times are Unix epoch
-- milliseconds (BIGINT) so lease and backoff comparisons are exact; ids are the lowercase
-- hyphenated UUID v7 text the store writes, compared byte-wise (COLLATE "C") so the cursors
-- order as on SQLite; JSON bodies are stored as the text submitted.

CREATE TABLE specs (
    id              TEXT COLLATE "C" PRIMARY KEY,    -- UUID v7 (time-ordered: the list order)
    collection      TEXT    NOT NULL CHECK (collection IN ('cabin', 'vessel', 'spectrum')),
    latest_revision BIGINT  NOT NULL CHECK (latest_revision >= 1),
    created_at      BIGINT  NOT NULL,
    updated_at      BIGINT  NOT NULL,
    archived_at     BIGINT                           -- NULL = active
);

CREATE INDEX specs_list ON specs (collection, id);

CREATE TABLE spec_revisions (
    spec_id    TEXT COLLATE "C" NOT NULL REFERENCES specs (id),
    revision   BIGINT  NOT NULL CHECK (revision >= 1),
    body       TEXT    NOT NULL,                     -- the validated spec JSON as submitted
    created_at BIGINT  NOT NULL,
    PRIMARY KEY (spec_id, revision)
);

-- The queue. The row is the truth: status, attempt, lease and fence live here.
CREATE TABLE jobs (
    id               TEXT COLLATE "C" PRIMARY KEY,   -- UUID v7
    kind             TEXT    NOT NULL,
    status           TEXT    NOT NULL CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    input            TEXT    NOT NULL,               -- resolved inline input the worker runs
    input_hash       TEXT    NOT NULL,
    cabin_id         TEXT COLLATE "C" REFERENCES specs (id),
    cabin_revision   BIGINT,
    priority         BIGINT  NOT NULL DEFAULT 0,     -- lower runs first
    attempt          BIGINT  NOT NULL DEFAULT 0,
    max_attempts     BIGINT  NOT NULL CHECK (max_attempts >= 1),
    progress         DOUBLE PRECISION NOT NULL DEFAULT 0,
    error            TEXT,
    cancel_requested BIGINT  NOT NULL DEFAULT 0,     -- 0/1 as on SQLite
    locked_by        TEXT,                           -- worker id holding the lease
    lease_expires_at BIGINT,
    run_at           BIGINT  NOT NULL,               -- not claimed before (backoff)
    idempotency_key  TEXT    UNIQUE,
    request_hash     TEXT,
    report_job_id    TEXT COLLATE "C",               -- job whose report this one reuses
    created_at       BIGINT  NOT NULL,
    started_at       BIGINT,
    finished_at      BIGINT
);

CREATE INDEX jobs_claim ON jobs (priority, run_at, id) WHERE status = 'queued';
CREATE INDEX jobs_lease ON jobs (lease_expires_at) WHERE status = 'running';
CREATE INDEX jobs_status ON jobs (status, id);
CREATE INDEX jobs_kind ON jobs (kind, id);
CREATE INDEX jobs_hash ON jobs (input_hash) WHERE status = 'succeeded';

-- One report per executed job, written in the same transaction as the completion.
CREATE TABLE reports (
    job_id     TEXT COLLATE "C" PRIMARY KEY REFERENCES jobs (id),
    input_hash TEXT    NOT NULL,
    body       TEXT    NOT NULL,
    created_at BIGINT  NOT NULL
);

-- Append-only log of terminal transitions (and rescues), written in the transaction of the
-- transition itself.
CREATE TABLE job_events (
    id        BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,
    job_id    TEXT COLLATE "C" NOT NULL REFERENCES jobs (id),
    attempt   BIGINT  NOT NULL,
    event     TEXT    NOT NULL,   -- succeeded | failed | cancelled | retry | released | reused
    worker_id TEXT,
    detail    TEXT,
    at        BIGINT  NOT NULL
);

CREATE INDEX job_events_job ON job_events (job_id);
