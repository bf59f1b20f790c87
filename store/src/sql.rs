//! The statements of each backend. A statement both backends run as written is one file,
//! `store/sql/<name>.sql`, shared by both. Its placeholders are numbered `$1, $2, …`, which
//! PostgreSQL takes natively and sqlx's SQLite driver binds too (SQLite reads `$1` as a named
//! parameter and sqlx maps the name `$NNN` to argument NNN; a name used twice, like `$2` in
//! `($2 IS NULL OR organisation_id = $2)`, is one parameter, as with `?2`). A shared statement
//! must not put `::` or `(` right after a placeholder: SQLite would read either as part of the
//! parameter's name.
//!
//! Only statements that really differ in dialect have one file per backend,
//! `store/sql/sqlite/<name>.sql` and `store/sql/postgres/<name>.sql`:
//!
//! - `queue_claim`: PostgreSQL takes the due rows `FOR UPDATE SKIP LOCKED` (concurrent
//!   claimers in other processes skip each other's rows; SQLite has one writer per file and no
//!   row locks), ranks them in a second step (no window function beside `FOR UPDATE`) and does
//!   not wait for the WAL flush (`set_config('synchronous_commit', 'off', true)`);
//! - `queue_start`: the same `synchronous_commit` off (a PostgreSQL setting);
//! - `queue_fail`, `queue_rescue`: the retry backoff, `MIN`, `<<` and `ABS(RANDOM()) % n` on
//!   SQLite (64-bit integer `RANDOM()`), `LEAST`, `2::bigint ^` and `floor(random() * n)` on
//!   PostgreSQL (`random()` is a float in [0, 1));
//! - `queue_rescue_prefetched` (and `queue_claim`): `INDEXED BY` the partial index on
//!   SQLite, whose planner (no statistics) would otherwise scan every queued row through
//!   `jobs_status` under the write lock; PostgreSQL plans from its statistics and has no such
//!   clause;
//! - `queue_heartbeat`: the monotonic progress, scalar `MAX(a, b)` on SQLite, `GREATEST` on
//!   PostgreSQL (neither has the other's);
//! - `job_enqueue`: the enqueue as one statement, its `reused` event in a data-modifying CTE
//!   on PostgreSQL and from the trigger `jobs_reused_event` on SQLite (which has no such
//!   CTEs). One statement, not a transaction of four: each statement is a round trip through
//!   sqlx's SQLite thread (~75 µs on the 2-core machine), so this was most of an enqueue;
//!
//! Three exist on PostgreSQL only (`store/sql/postgres/`), for what SQLite does otherwise:
//!
//! - `queue_succeed_many`: a batch of completions and starts in one statement over `unnest`ed
//!   arrays (SQLite has no arrays; it runs `queue_succeed_one` per job);
//! - `queue_notify`: `pg_notify` (SQLite wakes workers with an in-process `Notify` and polling);
//! - `diag_terminate`: `pg_terminate_backend`, the chaos test's lost connection (`diag.rs`);
//!
//! and one on SQLite only (`store/sql/sqlite/`), for what PostgreSQL's batch does:
//!
//! - `queue_succeed_one`: one completion as one statement, the fenced insert of its report; the
//!   trigger `reports_complete_job` completes the job and writes its event in that statement.
//!
//! The store's logic is written once and picks its statements from the backend's [`Sql`].

/// One backend's statements.
pub(crate) struct Sql {
    #[cfg_attr(not(any(test, feature = "test-diagnostics")), allow(dead_code))]
    pub diag_completions: &'static str,
    #[cfg_attr(not(any(test, feature = "test-diagnostics")), allow(dead_code))]
    pub diag_counts: &'static str,
    pub event_insert: &'static str,
    pub job_by_idempotency_key: &'static str,
    pub job_cancel: &'static str,
    pub job_get: &'static str,
    /// An enqueue without an idempotency key's replay as one statement: the reuse lookup,
    /// the insert and a reused report's event (a CTE on PostgreSQL, a trigger on SQLite).
    pub job_enqueue: &'static str,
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
    pub queue_rescue: &'static str,
    pub queue_rescue_prefetched: &'static str,
    pub queue_start: &'static str,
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
    /// A batch of completions as one statement over arrays (PostgreSQL); SQLite runs
    /// `queue_succeed_one` per job instead.
    pub queue_succeed_many: Option<&'static str>,
    /// One completion as one statement (SQLite: the fenced report insert and its trigger);
    /// PostgreSQL completes every job through `queue_succeed_many`.
    pub queue_succeed_one: Option<&'static str>,
}

/// One backend's [`Sql`]: the shared statements (`store/sql/<name>.sql`, listed here once),
/// the dialect's own (`store/sql/<dir>/<name>.sql`, named by the caller) and the optional
/// statements given as expressions. A name in neither list, or in both, does not compile.
macro_rules! statements {
    ($dir:literal, own: [$($own:ident),* $(,)?], $($field:ident: $value:expr),* $(,)?) => {
        statements!(@build $dir,
            shared: [
                diag_completions, diag_counts, event_insert, job_by_idempotency_key, job_cancel,
                job_get, job_list, key_count_active, key_get,
                key_insert, key_list, key_revoke, key_secret, key_touch, organisation_get,
                organisation_insert, organisation_list, queue_cancelled, queue_release,
                report_get, report_with_input_get,
                share_delete, share_insert, share_list, spec_archive,
                spec_bump_revision, spec_get, spec_insert, spec_list, spec_revision_insert,
                spec_revision_list, spec_state
            ],
            own: [$($own),*],
            $($field: $value),*
        )
    };
    (@build $dir:literal, shared: [$($shared:ident),*], own: [$($own:ident),*],
        $($field:ident: $value:expr),*) => {
        Sql {
            $($shared: include_str!(concat!("../sql/", stringify!($shared), ".sql")),)*
            $($own: include_str!(concat!("../sql/", $dir, "/", stringify!($own), ".sql")),)*
            $($field: $value,)*
        }
    };
}

pub(crate) static SQLITE: Sql = statements!(
    "sqlite",
    own: [
        job_enqueue, queue_claim, queue_fail, queue_heartbeat, queue_rescue,
        queue_rescue_prefetched, queue_start
    ],
    queue_notify: None,
    queue_succeed_many: None,
    queue_succeed_one: Some(include_str!("../sql/sqlite/queue_succeed_one.sql")),
);
pub(crate) static POSTGRES: Sql = statements!(
    "postgres",
    own: [
        job_enqueue, queue_claim, queue_fail, queue_heartbeat, queue_rescue,
        queue_rescue_prefetched, queue_start
    ],
    queue_notify: Some(include_str!("../sql/postgres/queue_notify.sql")),
    queue_succeed_many: Some(include_str!("../sql/postgres/queue_succeed_many.sql")),
    queue_succeed_one: None,
);

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;
    use std::path::Path;

    fn names(dir: &Path) -> BTreeSet<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| {
                let name = e.unwrap().file_name().into_string().unwrap();
                name.strip_suffix(".sql").map(str::to_owned)
            })
            .collect()
    }

    /// A statement is either shared or has a file on each backend that runs it; the dialect
    /// twins exist in pairs, and only the statements the module doc names exist on one
    /// backend alone.
    #[test]
    fn statement_files_are_shared_or_per_backend() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sql");
        let shared = names(&root);
        let sqlite = names(&root.join("sqlite"));
        let postgres = names(&root.join("postgres"));
        assert!(
            shared.is_disjoint(&sqlite),
            "{:?}",
            shared.intersection(&sqlite)
        );
        assert!(
            shared.is_disjoint(&postgres),
            "{:?}",
            shared.intersection(&postgres)
        );
        // The statements one backend has for what the other does otherwise (module doc).
        let only = |a: &BTreeSet<String>, b: &BTreeSet<String>| -> Vec<String> {
            a.difference(b).cloned().collect()
        };
        assert_eq!(only(&sqlite, &postgres), ["queue_succeed_one"]);
        assert_eq!(
            only(&postgres, &sqlite),
            ["diag_terminate", "queue_notify", "queue_succeed_many"]
        );
    }

    /// Shared statements use `$n` placeholders only, never `?`, and none is followed by `::`,
    /// `(` or an identifier character, which SQLite would read as part of the parameter's
    /// name (its Tcl-style `$name::x(…)` variables).
    #[test]
    fn shared_statements_use_numbered_dollar_placeholders() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sql");
        for name in names(&root) {
            let text = std::fs::read_to_string(root.join(format!("{name}.sql"))).unwrap();
            for line in text.lines() {
                let code = line.split("--").next().unwrap();
                // `?` may appear inside a string literal, not as a placeholder.
                let outside_strings: String =
                    code.split('\'').step_by(2).collect::<Vec<_>>().concat();
                assert!(
                    !outside_strings.contains('?'),
                    "{name}.sql: `?` placeholder: {line}"
                );
                let bytes = outside_strings.as_bytes();
                for (i, _) in outside_strings.match_indices('$') {
                    let digits = bytes[i + 1..]
                        .iter()
                        .take_while(|b| b.is_ascii_digit())
                        .count();
                    assert!(digits > 0, "{name}.sql: `$` without a number: {line}");
                    let next = bytes.get(i + 1 + digits).copied();
                    assert!(
                        !matches!(next, Some(b':' | b'(' | b'_') | Some(b'a'..=b'z' | b'A'..=b'Z')),
                        "{name}.sql: placeholder followed by {:?}: {line}",
                        next.map(char::from)
                    );
                }
            }
        }
    }
}
