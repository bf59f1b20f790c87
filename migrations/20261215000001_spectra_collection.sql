-- Spectra join cabins and vessels as a spec collection: immutable revisions, archiving,
-- cursor pagination, the same rows and statements.
-- SQLite cannot alter a CHECK constraint, so `specs` is rebuilt inside the migration's
-- transaction with foreign keys still enforced: the checks are deferred to commit, the rows
-- wait in a copy while the table is dropped and created again under its own name (so the
-- REFERENCES clauses of spec_revisions and jobs name it unchanged), and re-inserting them
-- settles every reference the drop left open. A row lost on the way fails the commit.
PRAGMA defer_foreign_keys = ON;

CREATE TABLE specs_copy AS SELECT * FROM specs;

DROP TABLE specs;

CREATE TABLE specs (
    id              TEXT    PRIMARY KEY,             -- UUID v7 (time-ordered: the list order)
    collection      TEXT    NOT NULL CHECK (collection IN ('cabin', 'vessel', 'spectrum')),
    latest_revision INTEGER NOT NULL CHECK (latest_revision >= 1),
    created_at      INTEGER NOT NULL,
    updated_at      INTEGER NOT NULL,
    archived_at     INTEGER                          -- NULL = active
) STRICT;

INSERT INTO specs (id, collection, latest_revision, created_at, updated_at, archived_at)
    SELECT id, collection, latest_revision, created_at, updated_at, archived_at FROM specs_copy;

DROP TABLE specs_copy;
CREATE INDEX specs_list ON specs (collection, id);
