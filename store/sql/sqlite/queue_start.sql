-- A prefetched job starts (a slot of its worker is free), fenced on its lease: `running`,
-- `started_at` = $4, lease renewed to $5. No row: the lease was lost (rescued) or the job was
-- cancelled while it waited; the worker then drops it. Starting again the same lease (a retry
-- after a lost answer) answers a row again and changes nothing: idempotent.
UPDATE jobs
SET started_at = CASE WHEN status = 'queued' THEN $4 ELSE started_at END,
    progress = CASE WHEN status = 'queued' THEN 0 ELSE progress END,
    status = 'running', lease_expires_at = $5
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND lease_expires_at IS NOT NULL
  AND status IN ('queued', 'running')
