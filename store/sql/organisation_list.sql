-- Every organisation in id (= creation) order: the yard first.
SELECT id, name, kind, created_at FROM organisations ORDER BY id
