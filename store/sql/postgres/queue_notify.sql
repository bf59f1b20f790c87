-- Wakes idle workers (LISTEN deckvib_jobs). Sent by the store's notifier task after the
-- enqueue (or release) committed, one for any number of them (db.rs, notifier).
--
-- A NOTIFY takes a transaction id, so its commit would wait for a WAL flush like a write;
-- this one does not (synchronous_commit off for this statement's transaction only): a
-- notification lost in a database crash costs nothing (listeners reconnect, and polling
-- finds the jobs), and the flush is the slowest step between an enqueue and its pick-up on
-- a busy disk.
SELECT set_config('synchronous_commit', 'off', true), pg_notify('deckvib_jobs', '')
