-- Claim up to $4 due jobs in one statement: lease them to worker $1 until $2 + $3 (ms). The
-- first $5 of them (in queue order) start now (`running`, `started_at`); the rest are
-- prefetched: leased and fenced the same way but still `queued` with no `started_at` until
-- queue_start.sql starts them when a slot frees.
-- FOR UPDATE SKIP LOCKED: concurrent claimers (other worker processes) skip the rows one of
-- them is taking instead of waiting for it, so claims never block each other or overlap.
-- (The rank is taken in a second step: PostgreSQL allows no window function beside FOR UPDATE.)
--
-- The claim's commit does not wait for its WAL flush (synchronous_commit off for this
-- statement's transaction only): a claim lost in a database crash is safe to lose. The jobs
-- then read queued and unleased again and are claimed anew; the worker that ran them meanwhile
-- is fenced out of every write (start, heartbeat, completion need `locked_by`, `attempt` and
-- `running` as the lost claim wrote them), and a completion that did commit durably flushed
-- the claim's WAL before its own. Nothing is completed or reported twice.
WITH picked AS (
    SELECT id, priority, run_at FROM jobs
    WHERE status = 'queued' AND lease_expires_at IS NULL AND run_at <= $2
    ORDER BY priority, run_at, id
    LIMIT $4
    FOR UPDATE SKIP LOCKED
),
ranked AS (
    SELECT id, row_number() OVER (ORDER BY priority, run_at, id) AS rn FROM picked
)
UPDATE jobs j
SET status = CASE WHEN r.rn <= $5 THEN 'running' ELSE 'queued' END,
    locked_by = $1,
    attempt = j.attempt + 1,
    lease_expires_at = $2 + $3,
    started_at = CASE WHEN r.rn <= $5 THEN $2 ELSE NULL END,
    progress = 0
FROM ranked r
WHERE j.id = r.id AND set_config('synchronous_commit', 'off', true) IS NOT NULL
RETURNING j.id, j.kind, j.input, j.attempt, j.max_attempts, j.status
