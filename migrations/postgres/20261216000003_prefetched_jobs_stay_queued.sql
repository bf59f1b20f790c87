-- A job a worker has claimed ahead of a free slot (prefetched) stays `queued` until it starts:
-- it carries the worker (`locked_by`), the attempt and a lease, and `lease_expires_at IS NOT
-- NULL` is what marks it taken. Claims skip such rows; rescue gives back those whose lease
-- expired (the worker died before starting them).
DROP INDEX jobs_claim;
CREATE INDEX jobs_claim ON jobs (priority, run_at, id) WHERE status = 'queued' AND lease_expires_at IS NULL;
CREATE INDEX jobs_prefetched ON jobs (lease_expires_at) WHERE status = 'queued' AND lease_expires_at IS NOT NULL;
