-- Every revision of a spec that scope $3 reads (as spec_get.sql), oldest first, with its
-- author. No row: no such spec, or not visible.
SELECT r.revision, r.created_at, r.author_key_id, r.author_name, r.author_role,
       r.author_organisation_id
FROM specs s
JOIN spec_revisions r ON r.spec_id = s.id
WHERE s.id = $1 AND s.collection = $2
  AND ($3 IS NULL OR s.organisation_id = $3
       OR EXISTS (SELECT 1 FROM spec_shares sh WHERE sh.spec_id = s.id AND sh.organisation_id = $3))
ORDER BY r.revision
