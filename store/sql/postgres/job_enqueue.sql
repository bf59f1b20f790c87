-- An enqueue in one statement (one round trip, one commit, no BEGIN/COMMIT): the report-reuse
-- lookup (when $12 is true), the insert (`succeeded` at once on a reused report, else
-- `queued`) and, for a reused report, its `reused` event. $1 id, $2 kind, $3 input,
-- $4 input hash, $5 cabin id, $6 cabin revision, $7 priority, $8 max attempts,
-- $9 idempotency key (organisation-qualified), $10 request hash, $11 now, $13 the submitting
-- organisation (a report is reused only from its own jobs). A duplicate idempotency key fails
-- the insert with a unique violation. SQLite runs the same in sqlite/job_enqueue.sql.
WITH src AS (
    SELECT j.id
    FROM jobs j
    JOIN reports r ON r.job_id = j.id
    WHERE $12 AND j.input_hash = $4 AND j.kind = $2 AND j.status = 'succeeded'
      AND j.organisation_id = $13
    LIMIT 1
),
ins AS (
    INSERT INTO jobs (id, kind, input, status, input_hash, cabin_id, cabin_revision, priority,
                      attempt, max_attempts, progress, idempotency_key, request_hash, report_job_id,
                      run_at, created_at, started_at, finished_at, organisation_id)
    SELECT $1, $2, $3, CASE WHEN src.id IS NULL THEN 'queued' ELSE 'succeeded' END, $4, $5, $6, $7,
           0, $8, CASE WHEN src.id IS NULL THEN 0 ELSE 1 END, $9, $10, src.id,
           $11, $11, CASE WHEN src.id IS NULL THEN NULL ELSE $11 END,
           CASE WHEN src.id IS NULL THEN NULL ELSE $11 END, $13
    FROM (SELECT 1) AS one LEFT JOIN src ON true
    RETURNING id, kind, status, input_hash, cabin_id, cabin_revision, priority, attempt, max_attempts, progress, error, cancel_requested, locked_by, report_job_id, created_at, started_at, finished_at, organisation_id
),
reused AS (
    INSERT INTO job_events (job_id, attempt, event, worker_id, detail, at)
    SELECT id, 0, 'reused', NULL, 'report of job ' || report_job_id, $11 FROM ins
    WHERE report_job_id IS NOT NULL
)
SELECT * FROM ins
