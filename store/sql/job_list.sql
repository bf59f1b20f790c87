-- A page of jobs in id (= creation) order after the cursor $3, optionally by status and kind,
-- of those scope $5 sees (NULL: the yard, every job; else the submitting organisation's).
SELECT id, kind, status, input_hash, cabin_id, cabin_revision, priority, attempt, max_attempts, progress, error, cancel_requested, locked_by, report_job_id, created_at, started_at, finished_at, organisation_id FROM jobs
WHERE ($1 IS NULL OR status = $1)
  AND ($2 IS NULL OR kind = $2)
  AND ($3 IS NULL OR id > $3)
  AND ($5 IS NULL OR organisation_id = $5)
ORDER BY id
LIMIT $4
