-- The report of a succeeded job with the job's resolved input (the printable report draws
-- the cabin from it), if scope $2 sees the job (NULL: the yard; else the submitting
-- organisation). A reused report has the same input hash, so its input is equivalent.
SELECT j.input, r.body
FROM jobs j
JOIN reports r ON r.job_id = COALESCE(j.report_job_id, j.id)
WHERE j.id = $1 AND j.status = 'succeeded' AND ($2 IS NULL OR j.organisation_id = $2)
