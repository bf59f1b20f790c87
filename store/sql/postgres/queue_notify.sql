-- Wakes idle workers (LISTEN deckvib_jobs). Sent by the store's notifier task after the
-- enqueue (or release) committed, one for any number of them (db.rs, notifier).
SELECT pg_notify('deckvib_jobs', '')
