-- $1 is the organisation-qualified key (`<organisation id>:<key>`), so one organisation's key
-- never finds another's job.
SELECT id, kind, status, input_hash, cabin_id, cabin_revision, priority, attempt, max_attempts, progress, error, cancel_requested, locked_by, report_job_id, created_at, started_at, finished_at, organisation_id, request_hash FROM jobs WHERE idempotency_key = $1
