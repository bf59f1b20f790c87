INSERT INTO spec_revisions (spec_id, revision, body, created_at, author_key_id, author_name,
                            author_role, author_organisation_id)
VALUES ($1, $2, $3, $4, $5, $6, $7, $8)
