SELECT id, name, role, organisation_id, created_at, last_used_at, revoked_at FROM api_keys WHERE id = $1
