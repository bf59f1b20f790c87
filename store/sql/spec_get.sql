-- One spec at a revision ($3) or at its latest revision ($3 NULL), if scope $4 reads it:
-- NULL is the yard (every spec), else a supplier reads its own specs and those shared with
-- it. An invisible spec answers as a missing one.
SELECT s.id, s.organisation_id, s.latest_revision, s.created_at, s.updated_at, s.archived_at,
       r.revision, r.body, r.created_at AS revision_created_at, r.author_key_id, r.author_name,
       r.author_role, r.author_organisation_id
FROM specs s
JOIN spec_revisions r ON r.spec_id = s.id AND r.revision = COALESCE($3, s.latest_revision)
WHERE s.id = $1 AND s.collection = $2
  AND ($4 IS NULL OR s.organisation_id = $4
       OR EXISTS (SELECT 1 FROM spec_shares sh WHERE sh.spec_id = s.id AND sh.organisation_id = $4))
