-- A page of specs at their latest revision, in id (= creation) order after the cursor $2.
SELECT s.id, s.latest_revision, s.created_at, s.updated_at, s.archived_at,
       r.revision, r.body, r.created_at AS revision_created_at
FROM specs s
JOIN spec_revisions r ON r.spec_id = s.id AND r.revision = s.latest_revision
WHERE s.collection = $1
  AND ($2 IS NULL OR s.id > $2)
  AND ($3 OR s.archived_at IS NULL)
ORDER BY s.id
LIMIT $4
