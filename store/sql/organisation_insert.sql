INSERT INTO organisations (id, name, kind, created_at)
VALUES ($1, $2, $3, $4)
RETURNING id, name, kind, created_at
