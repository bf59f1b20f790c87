-- Claim up to $4 due jobs in one statement: lease them to worker $1 until $2 + $3 (ms).
-- FOR UPDATE SKIP LOCKED: concurrent claimers (other worker processes) skip the rows one of
-- them is taking instead of waiting for it, so claims never block each other or overlap.
WITH next AS (
    SELECT id FROM jobs
    WHERE status = 'queued' AND run_at <= $2
    ORDER BY priority, run_at, id
    LIMIT $4
    FOR UPDATE SKIP LOCKED
)
UPDATE jobs j
SET status = 'running',
    locked_by = $1,
    attempt = j.attempt + 1,
    lease_expires_at = $2 + $3,
    started_at = $2,
    progress = 0
FROM next
WHERE j.id = next.id
RETURNING j.id, j.kind, j.input, j.attempt, j.max_attempts
