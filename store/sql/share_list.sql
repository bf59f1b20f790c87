-- The organisations a spec is shared with, by name.
SELECT o.id, o.name, o.kind, o.created_at
FROM spec_shares sh
JOIN organisations o ON o.id = sh.organisation_id
WHERE sh.spec_id = $1
ORDER BY o.name
