-- Progress write and lease renewal, fenced. No row back = the lease is lost. A prefetched job
-- (still `queued`, leased) is renewed too while it waits behind a long one.
UPDATE jobs
SET progress = MAX(progress, $4), lease_expires_at = $5
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND (status = 'running' OR (status = 'queued' AND lease_expires_at IS NOT NULL))
RETURNING cancel_requested
