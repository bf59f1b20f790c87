-- Cancellation: a queued job becomes cancelled at once; a running one is flagged and its
-- worker stops at its next progress check. Terminal jobs are untouched (no row returned), and
-- so are jobs scope $3 does not see (NULL: the yard, every job; else the submitting
-- organisation's).
UPDATE jobs
SET cancel_requested = 1,
    status      = CASE WHEN status = 'queued' THEN 'cancelled' ELSE status END,
    finished_at = CASE WHEN status = 'queued' THEN $2 ELSE finished_at END,
    error       = CASE WHEN status = 'queued' THEN 'cancelled by request' ELSE error END,
    -- a prefetched job's lease ends with it (its worker's start is fenced out)
    lease_expires_at = CASE WHEN status = 'queued' THEN NULL ELSE lease_expires_at END
WHERE id = $1 AND status IN ('queued', 'running') AND ($3 IS NULL OR organisation_id = $3)
RETURNING id, kind, status, input_hash, cabin_id, cabin_revision, priority, attempt, max_attempts, progress, error, cancel_requested, locked_by, report_job_id, created_at, started_at, finished_at, organisation_id
