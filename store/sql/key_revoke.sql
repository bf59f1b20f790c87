-- Revoking is idempotent: the first revocation time stays.
UPDATE api_keys SET revoked_at = COALESCE(revoked_at, $2)
WHERE id = $1
RETURNING id, name, role, organisation_id, created_at, last_used_at, revoked_at
