-- Access control: organisations (the yard that operates the deployment and the suppliers it
-- works with), API keys, the owner of every spec and job, shares of specs with suppliers,
-- and the author of every revision. Existing rows belong to the yard.
--
-- SQLite refuses `ADD COLUMN … REFERENCES` with a non-NULL default while foreign keys are
-- on, and rebuilding `specs` and `jobs` would drop indexes other migrations own; so the
-- owner columns added to existing tables carry no REFERENCES clause, and triggers check the
-- reference instead (organisations are never deleted, so inserts and updates suffice).

CREATE TABLE organisations (
    id         TEXT    PRIMARY KEY,                  -- UUID v7
    name       TEXT    NOT NULL UNIQUE,
    kind       TEXT    NOT NULL CHECK (kind IN ('yard', 'supplier')),
    created_at INTEGER NOT NULL
) STRICT;

-- One yard per deployment, with a fixed id (the store's `YARD`).
CREATE UNIQUE INDEX organisations_one_yard ON organisations (kind) WHERE kind = 'yard';

-- 2026-12-20T00:00:00Z; the id has a zero timestamp, so the yard lists first.
INSERT INTO organisations (id, name, kind, created_at)
VALUES ('00000000-0000-7000-8000-000000000001', 'yard', 'yard', 1797724800000);

-- The server hashes the secret (SHA-256, hex); only the hash is stored.
CREATE TABLE api_keys (
    id              TEXT    PRIMARY KEY,             -- UUID v7
    organisation_id TEXT    NOT NULL REFERENCES organisations (id),
    role            TEXT    NOT NULL CHECK (role IN ('admin', 'engineer', 'supplier')),
    name            TEXT    NOT NULL,
    secret_sha256   TEXT    NOT NULL CHECK (length(secret_sha256) = 64),
    created_at      INTEGER NOT NULL,
    last_used_at    INTEGER,
    revoked_at      INTEGER                          -- NULL = active
) STRICT;

-- Admin and engineer keys belong to the yard, supplier keys to a supplier.
CREATE TRIGGER api_keys_role_matches_organisation
BEFORE INSERT ON api_keys
WHEN (NEW.role = 'supplier')
     IS NOT ((SELECT kind FROM organisations WHERE id = NEW.organisation_id) = 'supplier')
BEGIN
    SELECT RAISE(ABORT, 'api key role does not match its organisation');
END;

CREATE TRIGGER api_keys_role_stays_matched
BEFORE UPDATE OF role, organisation_id ON api_keys
WHEN (NEW.role = 'supplier')
     IS NOT ((SELECT kind FROM organisations WHERE id = NEW.organisation_id) = 'supplier')
BEGIN
    SELECT RAISE(ABORT, 'api key role does not match its organisation');
END;

-- The owner of a spec.
ALTER TABLE specs ADD COLUMN organisation_id TEXT NOT NULL
    DEFAULT '00000000-0000-7000-8000-000000000001';

CREATE TRIGGER specs_organisation_exists
BEFORE INSERT ON specs
WHEN NOT EXISTS (SELECT 1 FROM organisations WHERE id = NEW.organisation_id)
BEGIN
    SELECT RAISE(ABORT, 'FOREIGN KEY constraint failed: specs.organisation_id');
END;

CREATE TRIGGER specs_organisation_stays
BEFORE UPDATE OF organisation_id ON specs
WHEN NOT EXISTS (SELECT 1 FROM organisations WHERE id = NEW.organisation_id)
BEGIN
    SELECT RAISE(ABORT, 'FOREIGN KEY constraint failed: specs.organisation_id');
END;

CREATE INDEX specs_owner ON specs (organisation_id, collection, id);

-- Who made each revision, denormalised so the record stands after the key is revoked or
-- renamed: the key (NULL for the local engineer and migrations), its name, role and
-- organisation at the time.
ALTER TABLE spec_revisions ADD COLUMN author_key_id TEXT REFERENCES api_keys (id);
ALTER TABLE spec_revisions ADD COLUMN author_name TEXT NOT NULL DEFAULT 'migration';
ALTER TABLE spec_revisions ADD COLUMN author_role TEXT NOT NULL DEFAULT 'engineer'
    CHECK (author_role IN ('admin', 'engineer', 'supplier'));
ALTER TABLE spec_revisions ADD COLUMN author_organisation_id TEXT NOT NULL
    DEFAULT '00000000-0000-7000-8000-000000000001';

CREATE TRIGGER spec_revisions_author_organisation_exists
BEFORE INSERT ON spec_revisions
WHEN NOT EXISTS (SELECT 1 FROM organisations WHERE id = NEW.author_organisation_id)
BEGIN
    SELECT RAISE(ABORT, 'FOREIGN KEY constraint failed: spec_revisions.author_organisation_id');
END;

-- Before this migration every write came without a key, from the local engineer; only the
-- default catalogue (the ids with a zero timestamp) was written by a migration.
UPDATE spec_revisions SET author_name = 'local engineer'
WHERE spec_id NOT IN ('00000000-0000-7000-8000-000000000001',
                      '00000000-0000-7000-8000-000000000101',
                      '00000000-0000-7000-8000-000000000102');

-- A spec the yard shares with a supplier (vessels and spectra): the supplier reads it.
CREATE TABLE spec_shares (
    spec_id         TEXT    NOT NULL REFERENCES specs (id),
    organisation_id TEXT    NOT NULL REFERENCES organisations (id),
    created_at      INTEGER NOT NULL,
    PRIMARY KEY (spec_id, organisation_id)
) STRICT;

CREATE INDEX spec_shares_organisation ON spec_shares (organisation_id, spec_id);

-- The organisation that submitted a job.
ALTER TABLE jobs ADD COLUMN organisation_id TEXT NOT NULL
    DEFAULT '00000000-0000-7000-8000-000000000001';

CREATE TRIGGER jobs_organisation_exists
BEFORE INSERT ON jobs
WHEN NOT EXISTS (SELECT 1 FROM organisations WHERE id = NEW.organisation_id)
BEGIN
    SELECT RAISE(ABORT, 'FOREIGN KEY constraint failed: jobs.organisation_id');
END;

CREATE INDEX jobs_owner ON jobs (organisation_id, id);

-- Idempotency keys are per organisation: the store keeps them as `<organisation id>:<key>`
-- (the column-level UNIQUE of `jobs` cannot be replaced without rebuilding the table), so
-- the keys stored so far, all the yard's, get the yard's prefix.
UPDATE jobs SET idempotency_key = '00000000-0000-7000-8000-000000000001:' || idempotency_key
WHERE idempotency_key IS NOT NULL;
