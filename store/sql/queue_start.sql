-- A prefetched job starts (a slot of its worker is free), fenced on its lease: `running`,
-- `started_at` = ?4, lease renewed to ?5. No row: the lease was lost (rescued) or the job was
-- cancelled while it waited; the worker then drops it.
UPDATE jobs
SET status = 'running', started_at = ?4, lease_expires_at = ?5, progress = 0
WHERE id = ?1 AND locked_by = ?2 AND attempt = ?3 AND status = 'queued'
  AND lease_expires_at IS NOT NULL
