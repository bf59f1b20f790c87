-- Completion, fenced: only the lease holder at this attempt completes; the report is inserted
-- in the same transaction (queue_report_insert.sql) only when this affected a row.
UPDATE jobs
SET status = 'succeeded', progress = 1, error = NULL, finished_at = $4, lease_expires_at = NULL
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND status = 'running'
