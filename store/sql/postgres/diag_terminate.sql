-- Cuts one database connection of the client named $1 (its `application_name`), the busiest
-- first: the chaos test's lost connection. Returns whether one was terminated.
SELECT pg_terminate_backend(pid)
FROM pg_stat_activity
WHERE application_name = $1 AND datname = current_database() AND pid <> pg_backend_pid()
ORDER BY (state = 'active') DESC, state_change DESC
LIMIT 1
