-- The report of a succeeded job (its own, or the stored one it reuses).
SELECT r.body
FROM jobs j
JOIN reports r ON r.job_id = COALESCE(j.report_job_id, j.id)
WHERE j.id = $1 AND j.status = 'succeeded'
