-- Completions of a batch in one statement (one round trip, one commit, no BEGIN/COMMIT):
-- $1 job ids, $2 workers, $3 attempts, $4 input hashes, $5 report bodies (arrays of the same
-- length, one element per outcome, ids distinct), $6 = now. Each completion is fenced exactly
-- as queue_succeed.sql (lease holder, attempt, `running`); the report and the event are
-- inserted for the completed rows only, in the same statement, so a report exists exactly
-- once. Returns the ids that completed.
WITH o AS (
    SELECT * FROM unnest($1::text[], $2::text[], $3::bigint[], $4::text[], $5::text[])
        AS o(id, worker_id, attempt, input_hash, body)
),
done AS (
    UPDATE jobs j
    SET status = 'succeeded', progress = 1, error = NULL, finished_at = $6, lease_expires_at = NULL
    FROM o
    WHERE j.id = o.id AND j.locked_by = o.worker_id AND j.attempt = o.attempt AND j.status = 'running'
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
SELECT id FROM done
