-- A DELETE: archive once (the first archive time stays), keep every row. Only the yard
-- ($4 NULL) or the owner ($4) may archive.
UPDATE specs
SET archived_at = COALESCE(archived_at, $3)
WHERE id = $1 AND collection = $2 AND ($4 IS NULL OR organisation_id = $4)
