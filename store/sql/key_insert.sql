-- A new key, only when its role fits its organisation (admin and engineer keys belong to the
-- yard, supplier keys to a supplier): no row when it does not or the organisation is unknown.
INSERT INTO api_keys (id, organisation_id, role, name, secret_sha256, created_at)
SELECT $1, o.id, $3, $4, $5, $6
FROM organisations o
WHERE o.id = $2 AND (o.kind = 'supplier') = ($3 = 'supplier')
RETURNING id, name, role, organisation_id, created_at, last_used_at, revoked_at
