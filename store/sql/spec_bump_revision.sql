-- A PUT: the next revision number, only for an active spec of this collection that scope $4
-- may write (NULL: the yard; else only the owner).
UPDATE specs
SET latest_revision = latest_revision + 1, updated_at = $3
WHERE id = $1 AND collection = $2 AND archived_at IS NULL
  AND ($4 IS NULL OR organisation_id = $4)
RETURNING latest_revision
