-- Every key in id (= creation) order, revoked ones too (the hashes stay in the table).
SELECT id, name, role, organisation_id, created_at, last_used_at, revoked_at FROM api_keys ORDER BY id
