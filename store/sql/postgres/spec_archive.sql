-- A DELETE: archive once (the first archive time stays), keep every row.
UPDATE specs
SET archived_at = COALESCE(archived_at, $3)
WHERE id = $1 AND collection = $2
