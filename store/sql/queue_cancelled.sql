-- The analysis stopped on a cancellation request, fenced.
UPDATE jobs
SET status = 'cancelled', error = 'cancelled by request', finished_at = $4, lease_expires_at = NULL
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND status = 'running'
