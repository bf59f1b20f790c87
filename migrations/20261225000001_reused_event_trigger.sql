-- A job that reuses a stored report is written by one INSERT (store/sql/sqlite/job_enqueue.sql,
-- no explicit transaction, so one round trip through the driver instead of four): its `reused`
-- event comes from this trigger, in the same statement and so the same transaction, as the
-- PostgreSQL enqueue writes it in a CTE of its one statement.
CREATE TRIGGER jobs_reused_event AFTER INSERT ON jobs
WHEN NEW.report_job_id IS NOT NULL
BEGIN
    INSERT INTO job_events (job_id, attempt, event, worker_id, detail, at)
    VALUES (NEW.id, 0, 'reused', NULL, 'report of job ' || NEW.report_job_id, NEW.created_at);
END;
