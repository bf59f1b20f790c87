INSERT INTO specs (id, collection, latest_revision, created_at, updated_at, archived_at)
VALUES ($1, $2, 1, $3, $3, NULL)
