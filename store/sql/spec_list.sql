-- A page of specs at their latest revision, in id (= creation) order after the cursor $2,
-- of those scope $5 reads (NULL: the yard, every spec; else a supplier's own and shared
-- specs). The filter is part of the query, so a page is full whenever enough visible specs
-- follow the cursor.
SELECT s.id, s.organisation_id, s.latest_revision, s.created_at, s.updated_at, s.archived_at,
       r.revision, r.body, r.created_at AS revision_created_at, r.author_key_id, r.author_name,
       r.author_role, r.author_organisation_id
FROM specs s
JOIN spec_revisions r ON r.spec_id = s.id AND r.revision = s.latest_revision
WHERE s.collection = $1
  AND ($2 IS NULL OR s.id > $2)
  AND ($3 OR s.archived_at IS NULL)
  AND ($5 IS NULL OR s.organisation_id = $5
       OR EXISTS (SELECT 1 FROM spec_shares sh WHERE sh.spec_id = s.id AND sh.organisation_id = $5))
ORDER BY s.id
LIMIT $4
