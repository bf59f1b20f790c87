-- A job's completion on SQLite is one statement (store/sql/sqlite/queue_succeed_one.sql): the
-- fenced INSERT of its report, one round trip through sqlx's SQLite thread and one implicit
-- transaction instead of BEGIN, UPDATE, INSERT, INSERT, COMMIT. Inserting the report completes
-- the job and writes its `succeeded` event here, in that same statement, as the PostgreSQL
-- batch (postgres/queue_succeed_many.sql) does in the CTEs of its one statement.
--
-- Invariant: a report is inserted only by that statement, which inserts it only for a job
-- whose lease it holds (`running`, this worker, this attempt); so a report exists exactly
-- once per succeeded job, and every succeeded job that ran has its report and its event.
CREATE TRIGGER reports_complete_job AFTER INSERT ON reports
BEGIN
    INSERT INTO job_events (job_id, attempt, event, worker_id, detail, at)
    SELECT id, attempt, 'succeeded', locked_by, NULL, NEW.created_at FROM jobs WHERE id = NEW.job_id;
    UPDATE jobs
    SET status = 'succeeded', progress = 1, error = NULL, finished_at = NEW.created_at,
        lease_expires_at = NULL
    WHERE id = NEW.job_id;
END;
