-- One batch of a worker's writes in one statement (one round trip, one commit, no
-- BEGIN/COMMIT): the completions ($1 job ids, $2 workers, $3 attempts, $4 input hashes,
-- $5 report bodies, $11 start times: arrays of the same length, ids distinct; $6 = now) and
-- the starts of prefetched jobs ($7 job ids, $8 workers, $9 attempts, $12 start times, ids
-- distinct; leases renewed to $10).
-- Each completion is fenced exactly as sqlite/queue_succeed_one.sql (lease holder, attempt, `running`);
-- the report and the event are inserted for the completed rows only, in the same statement, so
-- a report exists exactly once. Each start is fenced exactly as queue_start.sql. A completion
-- with a start time ($11 not NULL) is a prefetched job whose start had not been written when
-- its analysis ended (the store leaves that start out of the batch): it is started and
-- completed in this one write, fenced as its start would have been (lease holder, attempt,
-- still leased and `queued`, or `running` if a retry finds the start applied).
-- Returns each completed job with `started` false and each started one with true, with the
-- attempt and the worker of its lease.
--
-- A batch of starts alone does not wait for its WAL flush (synchronous_commit off for this
-- statement's transaction only, as queue_start.sql explains); with a completion in it, the
-- commit is durable.
WITH o AS (
    SELECT * FROM unnest($1::text[], $2::text[], $3::bigint[], $4::text[], $5::text[], $11::bigint[])
        AS o(id, worker_id, attempt, input_hash, body, started_at)
),
s AS (
    SELECT * FROM unnest($7::text[], $8::text[], $9::bigint[], $12::bigint[])
        AS s(id, worker_id, attempt, started_at)
),
started AS (
    UPDATE jobs j
    SET started_at = CASE WHEN j.status = 'queued' THEN s.started_at ELSE j.started_at END,
        progress = CASE WHEN j.status = 'queued' THEN 0 ELSE j.progress END,
        status = 'running', lease_expires_at = $10
    FROM s
    WHERE j.id = s.id AND j.locked_by = s.worker_id AND j.attempt = s.attempt
      AND j.lease_expires_at IS NOT NULL AND j.status IN ('queued', 'running')
      AND set_config('synchronous_commit',
                     CASE WHEN cardinality($1::text[]) = 0 THEN 'off'
                          ELSE current_setting('synchronous_commit') END, true) IS NOT NULL
    RETURNING j.id, j.attempt, j.locked_by
),
done AS (
    UPDATE jobs j
    SET status = 'succeeded', progress = 1, error = NULL, finished_at = $6, lease_expires_at = NULL,
        started_at = COALESCE(j.started_at, o.started_at)
    FROM o
    WHERE j.id = o.id AND j.locked_by = o.worker_id AND j.attempt = o.attempt
      AND (j.status = 'running'
           OR (o.started_at IS NOT NULL AND j.status = 'queued' AND j.lease_expires_at IS NOT NULL))
    RETURNING j.id, j.attempt, j.locked_by
),
report AS (
    INSERT INTO reports (job_id, input_hash, body, created_at)
    SELECT done.id, o.input_hash, o.body, $6 FROM done JOIN o ON o.id = done.id
),
event AS (
    INSERT INTO job_events (job_id, attempt, event, worker_id, detail, at)
    SELECT done.id, done.attempt, 'succeeded', done.locked_by, NULL, $6 FROM done
)
SELECT id, false AS started, attempt, locked_by FROM done
UNION ALL
SELECT id, true AS started, attempt, locked_by FROM started
