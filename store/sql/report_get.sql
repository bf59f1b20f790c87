-- The report of a succeeded job (its own, or the stored one it reuses), if scope $2 sees the
-- job (NULL: the yard; else the submitting organisation).
SELECT r.body
FROM jobs j
JOIN reports r ON r.job_id = COALESCE(j.report_job_id, j.id)
WHERE j.id = $1 AND j.status = 'succeeded' AND ($2 IS NULL OR j.organisation_id = $2)
