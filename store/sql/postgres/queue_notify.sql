-- Wakes idle workers (LISTEN deckvib_jobs); delivered when the enqueuing transaction commits.
SELECT pg_notify('deckvib_jobs', '')
