-- A succeeded job of the same kind and input hash whose report can be reused.
SELECT j.id
FROM jobs j
JOIN reports r ON r.job_id = j.id
WHERE j.input_hash = $1 AND j.kind = $2 AND j.status = 'succeeded'
LIMIT 1
