SELECT id, name, role, organisation_id, created_at, last_used_at, revoked_at, secret_sha256 FROM api_keys WHERE id = $1
