-- One spec at a revision ($3) or at its latest revision ($3 NULL).
SELECT s.id, s.latest_revision, s.created_at, s.updated_at, s.archived_at,
       r.revision, r.body, r.created_at AS revision_created_at
FROM specs s
JOIN spec_revisions r ON r.spec_id = s.id AND r.revision = COALESCE($3, s.latest_revision)
WHERE s.id = $1 AND s.collection = $2
