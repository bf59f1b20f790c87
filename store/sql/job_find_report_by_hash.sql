-- A succeeded job of the same kind, input hash and organisation ($3) whose report can be
-- reused: a job names the job whose report it reuses, which must not point into another
-- organisation.
SELECT j.id
FROM jobs j
JOIN reports r ON r.job_id = j.id
WHERE j.input_hash = $1 AND j.kind = $2 AND j.status = 'succeeded' AND j.organisation_id = $3
LIMIT 1
