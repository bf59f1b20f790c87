-- The last use only moves forward (requests finish out of order), and an unchanged value
-- writes nothing.
UPDATE api_keys SET last_used_at = $2
WHERE id = $1 AND (last_used_at IS NULL OR last_used_at < $2)
