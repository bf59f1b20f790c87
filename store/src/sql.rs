//! The statements of each backend: `store/sql/*.sql` for SQLite, `store/sql/postgres/*.sql`
//! for PostgreSQL, the same names and meaning (the PostgreSQL ones use `$n` placeholders and
//! its dialect: `FOR UPDATE SKIP LOCKED`, `LEAST`/`GREATEST`, `pg_notify`). The store's logic
//! is written once and picks its statements from the backend's [`Sql`].

/// One backend's statements.
pub(crate) struct Sql {
    #[cfg_attr(not(any(test, feature = "test-diagnostics")), allow(dead_code))]
    pub diag_completions: &'static str,
    #[cfg_attr(not(any(test, feature = "test-diagnostics")), allow(dead_code))]
    pub diag_counts: &'static str,
    pub event_insert: &'static str,
    pub job_by_idempotency_key: &'static str,
    pub job_cancel: &'static str,
    pub job_find_report_by_hash: &'static str,
    pub job_get: &'static str,
    pub job_insert: &'static str,
    pub job_list: &'static str,
    pub key_count_active: &'static str,
    pub key_get: &'static str,
    pub key_insert: &'static str,
    pub key_list: &'static str,
    pub key_revoke: &'static str,
    pub key_secret: &'static str,
    pub key_touch: &'static str,
    pub organisation_get: &'static str,
    pub organisation_insert: &'static str,
    pub organisation_list: &'static str,
    pub queue_cancelled: &'static str,
    pub queue_claim: &'static str,
    pub queue_fail: &'static str,
    pub queue_heartbeat: &'static str,
    pub queue_release: &'static str,
    pub queue_report_insert: &'static str,
    pub queue_rescue: &'static str,
    pub queue_rescue_prefetched: &'static str,
    pub queue_start: &'static str,
    pub queue_succeed: &'static str,
    pub report_get: &'static str,
    pub report_with_input_get: &'static str,
    pub share_delete: &'static str,
    pub share_insert: &'static str,
    pub share_list: &'static str,
    pub spec_archive: &'static str,
    pub spec_bump_revision: &'static str,
    pub spec_get: &'static str,
    pub spec_insert: &'static str,
    pub spec_list: &'static str,
    pub spec_revision_insert: &'static str,
    pub spec_revision_list: &'static str,
    pub spec_state: &'static str,
    /// Wakes listening workers (PostgreSQL's `NOTIFY`, sent by the store's notifier task after
    /// the enqueue committed); SQLite has none (in-process `Notify` and polling).
    pub queue_notify: Option<&'static str>,
    /// An enqueue without an idempotency key as one statement (lookup, insert, event in
    /// CTEs: one round trip and no BEGIN/COMMIT), where the backend has data-modifying CTEs
    /// (PostgreSQL). SQLite runs the transaction of job_insert.sql on its in-process writer,
    /// where round trips cost nothing.
    pub job_enqueue: Option<&'static str>,
    /// A batch of completions as one statement over arrays (PostgreSQL); SQLite runs
    /// queue_succeed.sql per job in the batch's transaction.
    pub queue_succeed_many: Option<&'static str>,
}

macro_rules! statements {
    ($dir:literal, $notify:expr, $enqueue:expr, $succeed_many:expr) => {
        Sql {
            diag_completions: include_str!(concat!("../sql/", $dir, "diag_completions.sql")),
            diag_counts: include_str!(concat!("../sql/", $dir, "diag_counts.sql")),
            event_insert: include_str!(concat!("../sql/", $dir, "event_insert.sql")),
            job_by_idempotency_key: include_str!(concat!(
                "../sql/",
                $dir,
                "job_by_idempotency_key.sql"
            )),
            job_cancel: include_str!(concat!("../sql/", $dir, "job_cancel.sql")),
            job_find_report_by_hash: include_str!(concat!(
                "../sql/",
                $dir,
                "job_find_report_by_hash.sql"
            )),
            job_get: include_str!(concat!("../sql/", $dir, "job_get.sql")),
            job_insert: include_str!(concat!("../sql/", $dir, "job_insert.sql")),
            job_list: include_str!(concat!("../sql/", $dir, "job_list.sql")),
            key_count_active: include_str!(concat!("../sql/", $dir, "key_count_active.sql")),
            key_get: include_str!(concat!("../sql/", $dir, "key_get.sql")),
            key_insert: include_str!(concat!("../sql/", $dir, "key_insert.sql")),
            key_list: include_str!(concat!("../sql/", $dir, "key_list.sql")),
            key_revoke: include_str!(concat!("../sql/", $dir, "key_revoke.sql")),
            key_secret: include_str!(concat!("../sql/", $dir, "key_secret.sql")),
            key_touch: include_str!(concat!("../sql/", $dir, "key_touch.sql")),
            organisation_get: include_str!(concat!("../sql/", $dir, "organisation_get.sql")),
            organisation_insert: include_str!(concat!("../sql/", $dir, "organisation_insert.sql")),
            organisation_list: include_str!(concat!("../sql/", $dir, "organisation_list.sql")),
            share_delete: include_str!(concat!("../sql/", $dir, "share_delete.sql")),
            share_insert: include_str!(concat!("../sql/", $dir, "share_insert.sql")),
            share_list: include_str!(concat!("../sql/", $dir, "share_list.sql")),
            queue_cancelled: include_str!(concat!("../sql/", $dir, "queue_cancelled.sql")),
            queue_claim: include_str!(concat!("../sql/", $dir, "queue_claim.sql")),
            queue_fail: include_str!(concat!("../sql/", $dir, "queue_fail.sql")),
            queue_heartbeat: include_str!(concat!("../sql/", $dir, "queue_heartbeat.sql")),
            queue_release: include_str!(concat!("../sql/", $dir, "queue_release.sql")),
            queue_report_insert: include_str!(concat!("../sql/", $dir, "queue_report_insert.sql")),
            queue_rescue: include_str!(concat!("../sql/", $dir, "queue_rescue.sql")),
            queue_rescue_prefetched: include_str!(concat!(
                "../sql/",
                $dir,
                "queue_rescue_prefetched.sql"
            )),
            queue_start: include_str!(concat!("../sql/", $dir, "queue_start.sql")),
            queue_succeed: include_str!(concat!("../sql/", $dir, "queue_succeed.sql")),
            report_get: include_str!(concat!("../sql/", $dir, "report_get.sql")),
            report_with_input_get: include_str!(concat!(
                "../sql/",
                $dir,
                "report_with_input_get.sql"
            )),
            spec_archive: include_str!(concat!("../sql/", $dir, "spec_archive.sql")),
            spec_bump_revision: include_str!(concat!("../sql/", $dir, "spec_bump_revision.sql")),
            spec_get: include_str!(concat!("../sql/", $dir, "spec_get.sql")),
            spec_insert: include_str!(concat!("../sql/", $dir, "spec_insert.sql")),
            spec_list: include_str!(concat!("../sql/", $dir, "spec_list.sql")),
            spec_revision_insert: include_str!(concat!(
                "../sql/",
                $dir,
                "spec_revision_insert.sql"
            )),
            spec_revision_list: include_str!(concat!("../sql/", $dir, "spec_revision_list.sql")),
            spec_state: include_str!(concat!("../sql/", $dir, "spec_state.sql")),
            queue_notify: $notify,
            job_enqueue: $enqueue,
            queue_succeed_many: $succeed_many,
        }
    };
}

pub(crate) static SQLITE: Sql = statements!("", None, None, None);
pub(crate) static POSTGRES: Sql = statements!(
    "postgres/",
    Some(include_str!("../sql/postgres/queue_notify.sql")),
    Some(include_str!("../sql/postgres/job_enqueue.sql")),
    Some(include_str!("../sql/postgres/queue_succeed_many.sql"))
);

/// Runs `$body` once per backend arm with `$pool` bound to the backend's pool for `$role`
/// (`writer` or `reader`; PostgreSQL has one pool for both) and `$sql` to its statements.
/// The body is written once and type-checked against both drivers.
macro_rules! on_pool {
    ($store:expr, $role:ident, |$pool:ident, $sql:ident| $body:expr) => {
        match &$store.pools {
            $crate::db::Pools::Sqlite { writer, reader } => {
                let _ = (&writer, &reader);
                let $pool = $crate::sql::on_pool!(@role writer reader $role);
                let $sql: &$crate::sql::Sql = &$crate::sql::SQLITE;
                $body
            }
            $crate::db::Pools::Postgres { pool, .. } => {
                let $pool = pool;
                let $sql: &$crate::sql::Sql = &$crate::sql::POSTGRES;
                $body
            }
        }
    };
    (@role $w:ident $r:ident writer) => {
        $w
    };
    (@role $w:ident $r:ident reader) => {
        $r
    };
}
pub(crate) use on_pool;
