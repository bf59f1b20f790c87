-- Failure, fenced. $5 = retryable: back to queued with backoff while attempts remain
-- (run_at = now + min(base · 2^(attempt−1), cap) + jitter), else failed for good.
UPDATE jobs
SET status = CASE WHEN $5 AND attempt < max_attempts THEN 'queued' ELSE 'failed' END,
    error = $6,
    run_at = $4 + MIN($7 << (attempt - 1), $8) + (ABS(RANDOM()) % ($7 + 1)),
    finished_at = CASE WHEN $5 AND attempt < max_attempts THEN NULL ELSE $4 END,
    lease_expires_at = NULL
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND status = 'running'
RETURNING status
