-- $4 status is 'queued', or 'succeeded' when $13 (report_job_id) reuses a stored report.
-- $14 is the submitting organisation; $10 the organisation-qualified idempotency key.
INSERT INTO jobs (id, kind, input, status, input_hash, cabin_id, cabin_revision, priority,
                  attempt, max_attempts, progress, idempotency_key, request_hash, report_job_id,
                  run_at, created_at, started_at, finished_at, organisation_id)
VALUES ($1, $2, $3, $4, $5, $6, $7, $8, 0, $9, CASE WHEN $13 IS NULL THEN 0 ELSE 1 END, $10, $11, $13,
        $12, $12, CASE WHEN $13 IS NULL THEN NULL ELSE $12 END, CASE WHEN $13 IS NULL THEN NULL ELSE $12 END,
        $14)
RETURNING id, kind, status, input_hash, cabin_id, cabin_revision, priority, attempt, max_attempts, progress, error, cancel_requested, locked_by, report_job_id, created_at, started_at, finished_at, organisation_id
