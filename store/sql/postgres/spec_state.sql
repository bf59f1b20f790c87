SELECT archived_at FROM specs WHERE id = $1 AND collection = $2
