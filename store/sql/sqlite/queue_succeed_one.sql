-- A job's completion in one statement, fenced as every transition: only the lease holder
-- ($2) at this attempt ($3) of a `running` job ($1) inserts its report ($5 input hash, $6 body,
-- $4 now); the trigger `reports_complete_job` then marks the job succeeded and writes its
-- `succeeded` event in the same statement (SQLite has no data-modifying CTEs). A row comes
-- back when it applied; none when the lease was lost, and then nothing is written. A retry
-- after a lost answer finds the job `succeeded` and is fenced out the same way.
INSERT INTO reports (job_id, input_hash, body, created_at)
SELECT id, $5, $6, $4 FROM jobs
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND status = 'running'
RETURNING job_id
