INSERT INTO spec_revisions (spec_id, revision, body, created_at)
VALUES ($1, $2, $3, $4)
