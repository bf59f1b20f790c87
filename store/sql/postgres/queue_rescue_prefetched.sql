-- Rescue of prefetched jobs whose lease expired (the worker died or hung before starting
-- them): claimable again at once, the attempt given back (it never ran). `locked_by` stays, as
-- in queue_rescue.sql, naming the last holder; the attempt returned is the one that lapsed.
UPDATE jobs
SET attempt = attempt - 1, lease_expires_at = NULL
WHERE status = 'queued' AND lease_expires_at IS NOT NULL AND lease_expires_at < $1
RETURNING id, status, attempt + 1 AS attempt, locked_by
