SELECT id, name, kind, created_at FROM organisations WHERE id = $1
