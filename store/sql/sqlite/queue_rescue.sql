-- Rescue of expired leases (the worker died or hung): back to queued with backoff and jitter
-- while attempts remain, else failed with the reason; a job whose cancellation was requested
-- becomes cancelled. $1 = now, $2 = backoff base, $3 = backoff cap (ms).
UPDATE jobs
SET status = CASE WHEN cancel_requested = 1 THEN 'cancelled'
                  WHEN attempt < max_attempts THEN 'queued'
                  ELSE 'failed' END,
    error = CASE WHEN cancel_requested = 1 THEN 'cancelled by request'
                 WHEN attempt < max_attempts THEN 'lease expired: worker ' || COALESCE(locked_by, '?')
                      || ' stopped renewing at attempt ' || attempt || ' of ' || max_attempts || '; retrying'
                 ELSE 'lease expired: worker ' || COALESCE(locked_by, '?') || ' stopped renewing at attempt '
                      || attempt || ' of ' || max_attempts || '; no attempts left' END,
    run_at = $1 + MIN($2 << (attempt - 1), $3) + (ABS(RANDOM()) % ($2 + 1)),
    finished_at = CASE WHEN cancel_requested = 1 OR attempt >= max_attempts THEN $1 ELSE NULL END,
    lease_expires_at = NULL
WHERE status = 'running' AND lease_expires_at < $1
RETURNING id, status, attempt, locked_by
