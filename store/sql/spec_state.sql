-- Whether a spec exists for a writer of scope $3 (NULL: the yard; else only the owner), and
-- its archive time.
SELECT archived_at FROM specs
WHERE id = $1 AND collection = $2 AND ($3 IS NULL OR organisation_id = $3)
