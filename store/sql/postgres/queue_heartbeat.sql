-- Progress write and lease renewal, fenced. No row back = the lease is lost.
UPDATE jobs
SET progress = GREATEST(progress, $4), lease_expires_at = $5
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND status = 'running'
RETURNING cancel_requested
