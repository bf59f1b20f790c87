-- A job, if scope $2 sees it (NULL: the yard, every job; else the submitting organisation).
SELECT id, kind, status, input_hash, cabin_id, cabin_revision, priority, attempt, max_attempts, progress, error, cancel_requested, locked_by, report_job_id, created_at, started_at, finished_at, organisation_id FROM jobs WHERE id = $1 AND ($2 IS NULL OR organisation_id = $2)
