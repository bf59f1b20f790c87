-- Graceful shutdown: give an unfinished (or prefetched, not yet started) job back without
-- spending its attempt, fenced.
UPDATE jobs
SET status = CASE WHEN cancel_requested = 1 THEN 'cancelled' ELSE 'queued' END,
    error = CASE WHEN cancel_requested = 1 THEN 'cancelled by request' ELSE error END,
    finished_at = CASE WHEN cancel_requested = 1 THEN $4 ELSE NULL END,
    attempt = CASE WHEN cancel_requested = 1 THEN attempt ELSE attempt - 1 END,
    run_at = $4, progress = 0, locked_by = NULL, lease_expires_at = NULL
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND (status = 'running' OR (status = 'queued' AND lease_expires_at IS NOT NULL))
