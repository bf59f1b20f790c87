INSERT INTO specs (id, collection, organisation_id, latest_revision, created_at, updated_at, archived_at)
VALUES ($1, $2, $4, 1, $3, $3, NULL)
