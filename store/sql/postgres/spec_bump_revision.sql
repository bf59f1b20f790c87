-- A PUT: the next revision number, only for an active spec of this collection.
UPDATE specs
SET latest_revision = latest_revision + 1, updated_at = $3
WHERE id = $1 AND collection = $2 AND archived_at IS NULL
RETURNING latest_revision
