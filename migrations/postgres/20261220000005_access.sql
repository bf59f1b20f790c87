-- Access control on PostgreSQL: the same tables, columns and rules as
-- ../20261220000005_access.sql (organisations, API keys, owners of specs and jobs, shares,
-- revision authors; existing rows belong to the yard). PostgreSQL takes the REFERENCES
-- clauses on the added columns directly.

CREATE TABLE organisations (
    id         TEXT COLLATE "C" PRIMARY KEY,         -- UUID v7
    name       TEXT    NOT NULL UNIQUE,
    kind       TEXT    NOT NULL CHECK (kind IN ('yard', 'supplier')),
    created_at BIGINT  NOT NULL
);

-- One yard per deployment, with a fixed id (the store's `YARD`).
CREATE UNIQUE INDEX organisations_one_yard ON organisations (kind) WHERE kind = 'yard';

-- 2026-12-20T00:00:00Z; the id has a zero timestamp, so the yard lists first.
INSERT INTO organisations (id, name, kind, created_at)
VALUES ('00000000-0000-7000-8000-000000000001', 'yard', 'yard', 1797724800000);

-- The server hashes the secret (SHA-256, hex); only the hash is stored.
CREATE TABLE api_keys (
    id              TEXT COLLATE "C" PRIMARY KEY,    -- UUID v7
    organisation_id TEXT COLLATE "C" NOT NULL REFERENCES organisations (id),
    role            TEXT    NOT NULL CHECK (role IN ('admin', 'engineer', 'supplier')),
    name            TEXT    NOT NULL,
    secret_sha256   TEXT    NOT NULL CHECK (length(secret_sha256) = 64),
    created_at      BIGINT  NOT NULL,
    last_used_at    BIGINT,
    revoked_at      BIGINT                           -- NULL = active
);

-- Admin and engineer keys belong to the yard, supplier keys to a supplier.
CREATE FUNCTION api_keys_role_matches_organisation() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
    IF (NEW.role = 'supplier') IS DISTINCT FROM
       ((SELECT kind FROM organisations WHERE id = NEW.organisation_id) = 'supplier') THEN
        RAISE EXCEPTION 'api key role does not match its organisation'
            USING ERRCODE = 'check_violation';
    END IF;
    RETURN NEW;
END;
$$;

CREATE TRIGGER api_keys_role_matches_organisation
BEFORE INSERT OR UPDATE OF role, organisation_id ON api_keys
FOR EACH ROW EXECUTE FUNCTION api_keys_role_matches_organisation();

-- The owner of a spec.
ALTER TABLE specs ADD COLUMN organisation_id TEXT COLLATE "C" NOT NULL
    DEFAULT '00000000-0000-7000-8000-000000000001' REFERENCES organisations (id);

CREATE INDEX specs_owner ON specs (organisation_id, collection, id);

-- Who made each revision, denormalised so the record stands after the key is revoked or
-- renamed: the key (NULL for the local engineer and migrations), its name, role and
-- organisation at the time.
ALTER TABLE spec_revisions ADD COLUMN author_key_id TEXT COLLATE "C" REFERENCES api_keys (id);
ALTER TABLE spec_revisions ADD COLUMN author_name TEXT NOT NULL DEFAULT 'migration';
ALTER TABLE spec_revisions ADD COLUMN author_role TEXT NOT NULL DEFAULT 'engineer'
    CHECK (author_role IN ('admin', 'engineer', 'supplier'));
ALTER TABLE spec_revisions ADD COLUMN author_organisation_id TEXT COLLATE "C" NOT NULL
    DEFAULT '00000000-0000-7000-8000-000000000001' REFERENCES organisations (id);

-- Before this migration every write came without a key, from the local engineer; only the
-- default catalogue (the ids with a zero timestamp) was written by a migration.
UPDATE spec_revisions SET author_name = 'local engineer'
WHERE spec_id NOT IN ('00000000-0000-7000-8000-000000000001',
                      '00000000-0000-7000-8000-000000000101',
                      '00000000-0000-7000-8000-000000000102');

-- A spec the yard shares with a supplier (vessels and spectra): the supplier reads it.
CREATE TABLE spec_shares (
    spec_id         TEXT COLLATE "C" NOT NULL REFERENCES specs (id),
    organisation_id TEXT COLLATE "C" NOT NULL REFERENCES organisations (id),
    created_at      BIGINT  NOT NULL,
    PRIMARY KEY (spec_id, organisation_id)
);

CREATE INDEX spec_shares_organisation ON spec_shares (organisation_id, spec_id);

-- The organisation that submitted a job.
ALTER TABLE jobs ADD COLUMN organisation_id TEXT COLLATE "C" NOT NULL
    DEFAULT '00000000-0000-7000-8000-000000000001' REFERENCES organisations (id);

CREATE INDEX jobs_owner ON jobs (organisation_id, id);

-- Idempotency keys are per organisation: the store keeps them as `<organisation id>:<key>`
-- (as on SQLite, where the column-level UNIQUE of `jobs` cannot be replaced without
-- rebuilding the table), so the keys stored so far, all the yard's, get the yard's prefix.
UPDATE jobs SET idempotency_key = '00000000-0000-7000-8000-000000000001:' || idempotency_key
WHERE idempotency_key IS NOT NULL;
