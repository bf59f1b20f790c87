-- Claim up to ?4 due jobs in one statement: lease them to worker ?1 until ?2 + ?3 (ms).
UPDATE jobs
SET status = 'running',
    locked_by = ?1,
    attempt = attempt + 1,
    lease_expires_at = ?2 + ?3,
    started_at = ?2,
    progress = 0
WHERE id IN (
    SELECT id FROM jobs
    WHERE status = 'queued' AND run_at <= ?2
    ORDER BY priority, run_at, id
    LIMIT ?4
)
RETURNING id, kind, input, attempt, max_attempts
