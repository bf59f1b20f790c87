-- Claim up to $4 due jobs in one statement: lease them to worker $1 until $2 + $3 (ms). The
-- first $5 of them (in queue order) start now (`running`, `started_at`); the rest are
-- prefetched: leased and fenced the same way but still `queued` with no `started_at` until
-- queue_start.sql starts them when a slot frees.
--
-- INDEXED BY: without statistics SQLite's planner takes `jobs_status` (the equality on status)
-- over the partial index `jobs_claim`, then reads and sorts every queued row, prefetched ones
-- included, to pick the first few: with a backlog of 5,000 jobs a claim took 1.8 ms instead
-- of 0.25 ms, all of it holding the database's write lock. The partial index holds only the
-- claimable rows in claim order, so the scan stops after $4 of them.
WITH picked AS (
    SELECT id, priority, run_at FROM jobs INDEXED BY jobs_claim
    WHERE status = 'queued' AND lease_expires_at IS NULL AND run_at <= $2
    ORDER BY priority, run_at, id
    LIMIT $4
),
ranked AS (
    SELECT id, row_number() OVER (ORDER BY priority, run_at, id) AS rn FROM picked
)
UPDATE jobs
SET status = CASE WHEN ranked.rn <= $5 THEN 'running' ELSE 'queued' END,
    locked_by = $1,
    attempt = attempt + 1,
    lease_expires_at = $2 + $3,
    started_at = CASE WHEN ranked.rn <= $5 THEN $2 ELSE NULL END,
    progress = 0
FROM ranked
WHERE jobs.id = ranked.id
RETURNING jobs.id, jobs.kind, jobs.input, jobs.attempt, jobs.max_attempts, jobs.status
