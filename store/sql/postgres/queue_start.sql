-- A prefetched job starts (a slot of its worker is free), fenced on its lease: `running`,
-- `started_at` = $4, lease renewed to $5. No row: the lease was lost (rescued) or the job was
-- cancelled while it waited; the worker then drops it.
--
-- This one commit does not wait for its WAL flush (synchronous_commit off for this statement's
-- transaction only): losing it in a database crash is safe. The job then reads queued-and-
-- leased again, the worker's completion is fenced out (`status = 'running'` fails) and the
-- lease expires and is rescued, so the job runs again; and any later durable commit (the
-- completion) flushes this WAL first, so a completion that stuck never lacks its start.
UPDATE jobs
SET status = 'running', started_at = $4, lease_expires_at = $5, progress = 0
WHERE id = $1 AND locked_by = $2 AND attempt = $3 AND status = 'queued'
  AND lease_expires_at IS NOT NULL
  AND set_config('synchronous_commit', 'off', true) IS NOT NULL
