//! Persistence of deckvib (sqlx over SQLite): specs with immutable revisions, the job queue
//! and the reports. All SQL of the project lives in `store/sql/*.sql` and is bound at run time
//! (`sqlx::query(include_str!(..))`), so a second engine is one more module, not a rewrite.
//!
//! SQLite discipline:
//! - WAL journal, `synchronous = NORMAL`, `busy_timeout`, foreign keys on.
//! - Two pools on the same file: a *writer* with one connection (every write of this process
//!   is serialised here instead of fighting over the file lock) and a *reader* pool. Other
//!   processes (more workers) contend through `busy_timeout`.
//! - Multi-statement writes run in `BEGIN IMMEDIATE` transactions (the write lock is taken at
//!   the start, so a transaction never fails half-way on a lock upgrade), and every write is
//!   retried on `SQLITE_BUSY`/`SQLITE_LOCKED`, so "database is locked" never reaches a caller.

use std::future::Future;
use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteRow,
    SqliteSynchronous,
};
use sqlx::{Row, Sqlite, Transaction};

pub mod queue;
pub use queue::{Claimed, Heartbeat, Lease, Outcome, RescueSettings};

/// Migrations of `migrations/`, applied by [`Store::open`].
pub static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("../migrations");

/// Errors of the store.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The addressed row does not exist.
    #[error("not found")]
    NotFound,
    /// A uniqueness rule or state rule refuses the write (the message says which).
    #[error("conflict: {0}")]
    Conflict(String),
    /// Anything else: the caller logs it and answers 500.
    #[error("database error: {0}")]
    Db(#[from] sqlx::Error),
    #[error("migration error: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("corrupt row: {0}")]
    Corrupt(String),
}

pub type Result<T, E = StoreError> = std::result::Result<T, E>;

/// Options of [`Store::open`].
#[derive(Debug, Clone)]
pub struct StoreOptions {
    /// How long SQLite waits for another process's lock before answering busy.
    pub busy_timeout: Duration,
    /// Size of the read pool.
    pub read_connections: u32,
}

impl Default for StoreOptions {
    fn default() -> Self {
        Self {
            busy_timeout: Duration::from_secs(5),
            read_connections: 8,
        }
    }
}

/// The database handle shared by server and workers (cheap to clone).
#[derive(Clone, Debug)]
pub struct Store {
    writer: SqlitePool,
    reader: SqlitePool,
}

/// Which spec collection a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collection {
    Cabin,
    Vessel,
}

impl Collection {
    pub fn as_str(self) -> &'static str {
        match self {
            Collection::Cabin => "cabin",
            Collection::Vessel => "vessel",
        }
    }
}

/// A spec at one revision.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecRecord {
    pub id: String,
    pub latest_revision: i64,
    pub revision: i64,
    pub body: serde_json::Value,
    pub created_at: i64,
    pub updated_at: i64,
    pub revision_created_at: i64,
    pub archived_at: Option<i64>,
}

/// Job status of the queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JobStatus {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl JobStatus {
    pub const ALL: [JobStatus; 5] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Succeeded,
        JobStatus::Failed,
        JobStatus::Cancelled,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Succeeded => "succeeded",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }

    pub fn parse(s: &str) -> Option<JobStatus> {
        JobStatus::ALL.into_iter().find(|x| x.as_str() == s)
    }

    pub fn is_terminal(self) -> bool {
        matches!(
            self,
            JobStatus::Succeeded | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

/// A job row as the API shows it (the input itself is not carried).
#[derive(Debug, Clone, PartialEq)]
pub struct JobRecord {
    pub id: String,
    pub kind: String,
    pub status: JobStatus,
    pub input_hash: String,
    pub cabin_id: Option<String>,
    pub cabin_revision: Option<i64>,
    pub priority: i64,
    pub attempt: i64,
    pub max_attempts: i64,
    pub progress: f64,
    pub error: Option<String>,
    pub cancel_requested: bool,
    pub locked_by: Option<String>,
    pub report_job_id: Option<String>,
    pub created_at: i64,
    pub started_at: Option<i64>,
    pub finished_at: Option<i64>,
}

/// A job to enqueue: the input is already resolved to its inline form and validated.
#[derive(Debug, Clone)]
pub struct NewJob {
    pub kind: String,
    pub input: serde_json::Value,
    pub input_hash: String,
    pub cabin_id: Option<String>,
    pub cabin_revision: Option<i64>,
    pub priority: i64,
    pub max_attempts: i64,
    /// `Idempotency-Key` header and the hash of the request it came with.
    pub idempotency: Option<(String, String)>,
    /// Reuse a stored report of the same kind and input hash instead of running again.
    pub reuse_report: bool,
}

/// Whether [`Store::enqueue`] created the job or found it by its idempotency key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Enqueued {
    Created,
    Replayed,
}

/// What [`Store::cancel_job`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum CancelOutcome {
    /// Queued → cancelled at once, or running → flagged (its worker stops at the next check).
    Accepted(JobRecord),
    /// Already terminal; nothing changed.
    AlreadyFinished(JobRecord),
}

/// Filter of [`Store::list_jobs`].
#[derive(Debug, Clone, Default)]
pub struct JobFilter {
    pub status: Option<JobStatus>,
    pub kind: Option<String>,
    pub after: Option<String>,
    pub limit: i64,
}

/// Row counts, for tests and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Counts {
    pub specs: i64,
    pub spec_revisions: i64,
    pub jobs: i64,
    pub reports: i64,
    pub job_events: i64,
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    chrono::Utc::now().timestamp_millis()
}

/// A new time-ordered id (UUID v7): creation order is id order, which the cursors use.
pub fn new_id() -> String {
    uuid::Uuid::now_v7().to_string()
}

/// True for SQLite's "busy"/"locked" family (primary codes 5 and 6 in the extended code).
pub fn is_busy(e: &sqlx::Error) -> bool {
    match e {
        sqlx::Error::Database(d) => d
            .code()
            .and_then(|c| c.parse::<i64>().ok())
            .is_some_and(|c| matches!(c & 0xff, 5 | 6)),
        sqlx::Error::PoolTimedOut => true,
        _ => false,
    }
}

fn is_unique_violation(e: &sqlx::Error) -> bool {
    matches!(e, sqlx::Error::Database(d) if d.is_unique_violation())
}

/// Runs `f` again while it fails with a busy/locked error (bounded, with growing sleeps).
pub(crate) async fn retry_busy<T, F, Fut>(mut f: F) -> Result<T>
where
    F: FnMut() -> Fut,
    Fut: Future<Output = Result<T>>,
{
    let mut delay_ms = 2u64;
    for attempt in 0.. {
        match f().await {
            Err(StoreError::Db(e)) if is_busy(&e) && attempt < 40 => {
                tracing::debug!(attempt, "database busy, retrying: {e}");
                tokio::time::sleep(Duration::from_millis(delay_ms)).await;
                delay_ms = (delay_ms * 2).min(250);
            }
            other => return other,
        }
    }
    unreachable!()
}

pub(crate) async fn begin_immediate(pool: &SqlitePool) -> Result<Transaction<'static, Sqlite>> {
    Ok(pool.begin_with("BEGIN IMMEDIATE").await?)
}

fn spec_from_row(row: &SqliteRow) -> Result<SpecRecord> {
    let body: String = row.try_get("body")?;
    Ok(SpecRecord {
        id: row.try_get("id")?,
        latest_revision: row.try_get("latest_revision")?,
        revision: row.try_get("revision")?,
        body: serde_json::from_str(&body).map_err(|e| StoreError::Corrupt(e.to_string()))?,
        created_at: row.try_get("created_at")?,
        updated_at: row.try_get("updated_at")?,
        revision_created_at: row.try_get("revision_created_at")?,
        archived_at: row.try_get("archived_at")?,
    })
}

pub(crate) fn job_from_row(row: &SqliteRow) -> Result<JobRecord> {
    let status: String = row.try_get("status")?;
    Ok(JobRecord {
        id: row.try_get("id")?,
        kind: row.try_get("kind")?,
        status: JobStatus::parse(&status)
            .ok_or_else(|| StoreError::Corrupt(format!("job status `{status}`")))?,
        input_hash: row.try_get("input_hash")?,
        cabin_id: row.try_get("cabin_id")?,
        cabin_revision: row.try_get("cabin_revision")?,
        priority: row.try_get("priority")?,
        attempt: row.try_get("attempt")?,
        max_attempts: row.try_get("max_attempts")?,
        progress: row.try_get("progress")?,
        error: row.try_get("error")?,
        cancel_requested: row.try_get::<i64, _>("cancel_requested")? != 0,
        locked_by: row.try_get("locked_by")?,
        report_job_id: row.try_get("report_job_id")?,
        created_at: row.try_get("created_at")?,
        started_at: row.try_get("started_at")?,
        finished_at: row.try_get("finished_at")?,
    })
}

impl Store {
    /// Opens (creating if missing) the database at `url` (`sqlite://path` or `sqlite::memory:`
    /// is not supported: the queue needs a file shared by processes) and applies migrations.
    pub async fn open(url: &str) -> Result<Store> {
        Self::open_with(url, StoreOptions::default()).await
    }

    pub async fn open_with(url: &str, opts: StoreOptions) -> Result<Store> {
        let base = SqliteConnectOptions::from_str(url)?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .busy_timeout(opts.busy_timeout)
            .foreign_keys(true)
            .pragma("temp_store", "memory");
        // Switching a new file to WAL needs the file lock, and SQLite answers busy at once
        // (no busy handler) when another process holds it: retried like any write.
        let writer = retry_busy(|| async {
            Ok(SqlitePoolOptions::new()
                .test_before_acquire(false)
                .max_connections(1)
                .min_connections(1)
                .acquire_timeout(Duration::from_secs(60))
                .idle_timeout(None)
                .max_lifetime(None)
                .connect_with(base.clone())
                .await?)
        })
        .await?;
        // Several processes may start at once on a new file: one applies the migrations, the
        // others wait for the lock (busy) or fail on the half-seen state ("table exists") and
        // then find everything applied on the next try.
        let mut tries = 0;
        loop {
            match retry_busy(|| async { Ok(MIGRATOR.run(&writer).await?) }).await {
                Ok(()) => break,
                Err(e) if tries < 5 => {
                    tries += 1;
                    tracing::debug!("migration attempt {tries} failed, retrying: {e}");
                    tokio::time::sleep(Duration::from_millis(100 * tries)).await;
                }
                Err(e) => return Err(e),
            }
        }
        let read_options = base.read_only(true);
        let reader = retry_busy(|| async {
            Ok(SqlitePoolOptions::new()
                .test_before_acquire(false)
                .max_connections(opts.read_connections.max(1))
                .min_connections(1)
                .acquire_timeout(Duration::from_secs(60))
                .connect_with(read_options.clone())
                .await?)
        })
        .await?;
        Ok(Store { writer, reader })
    }

    /// Closes both pools (checkpointing the WAL on the last connection).
    pub async fn close(&self) {
        self.reader.close().await;
        self.writer.close().await;
    }

    /// `SELECT 1` on the read pool.
    pub async fn ping(&self) -> Result<()> {
        sqlx::query("SELECT 1").execute(&self.reader).await?;
        Ok(())
    }

    // ---- specs --------------------------------------------------------------------------

    /// Stores a new spec at revision 1.
    pub async fn create_spec(
        &self,
        collection: Collection,
        body: &serde_json::Value,
    ) -> Result<SpecRecord> {
        let id = new_id();
        let text = body.to_string();
        let pool = &self.writer;
        retry_busy(|| async {
            let now = now_ms();
            let mut tx = begin_immediate(pool).await?;
            sqlx::query(include_str!("../sql/spec_insert.sql"))
                .bind(&id)
                .bind(collection.as_str())
                .bind(now)
                .execute(&mut *tx)
                .await?;
            sqlx::query(include_str!("../sql/spec_revision_insert.sql"))
                .bind(&id)
                .bind(1i64)
                .bind(&text)
                .bind(now)
                .execute(&mut *tx)
                .await?;
            tx.commit().await?;
            Ok(())
        })
        .await?;
        self.get_spec_on(&self.writer, collection, &id, None)
            .await?
            .ok_or(StoreError::NotFound)
    }

    /// Adds a revision (the old ones stay). An archived spec refuses ([`StoreError::Conflict`]).
    pub async fn revise_spec(
        &self,
        collection: Collection,
        id: &str,
        body: &serde_json::Value,
    ) -> Result<SpecRecord> {
        let text = body.to_string();
        let pool = &self.writer;
        retry_busy(|| async {
            let now = now_ms();
            let mut tx = begin_immediate(pool).await?;
            let rev: Option<i64> =
                sqlx::query_scalar(include_str!("../sql/spec_bump_revision.sql"))
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(now)
                    .fetch_optional(&mut *tx)
                    .await?;
            let Some(rev) = rev else {
                let state: Option<Option<i64>> =
                    sqlx::query_scalar(include_str!("../sql/spec_state.sql"))
                        .bind(id)
                        .bind(collection.as_str())
                        .fetch_optional(&mut *tx)
                        .await?;
                return Err(match state {
                    None => StoreError::NotFound,
                    Some(_) => StoreError::Conflict(format!(
                        "{} {id} is archived; archived specs take no new revisions",
                        collection.as_str()
                    )),
                });
            };
            sqlx::query(include_str!("../sql/spec_revision_insert.sql"))
                .bind(id)
                .bind(rev)
                .bind(&text)
                .bind(now)
                .execute(&mut *tx)
                .await?;
            tx.commit().await?;
            Ok(())
        })
        .await?;
        self.get_spec_on(&self.writer, collection, id, None)
            .await?
            .ok_or(StoreError::NotFound)
    }

    /// A spec at `revision` (None = latest).
    pub async fn get_spec(
        &self,
        collection: Collection,
        id: &str,
        revision: Option<i64>,
    ) -> Result<Option<SpecRecord>> {
        self.get_spec_on(&self.reader, collection, id, revision)
            .await
    }

    async fn get_spec_on(
        &self,
        pool: &SqlitePool,
        collection: Collection,
        id: &str,
        revision: Option<i64>,
    ) -> Result<Option<SpecRecord>> {
        let row = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/spec_get.sql"))
                .bind(id)
                .bind(collection.as_str())
                .bind(revision)
                .fetch_optional(pool)
                .await?)
        })
        .await?;
        row.as_ref().map(spec_from_row).transpose()
    }

    /// A page of specs after the cursor `after` (an id), at most `limit`.
    pub async fn list_specs(
        &self,
        collection: Collection,
        after: Option<&str>,
        limit: i64,
        include_archived: bool,
    ) -> Result<Vec<SpecRecord>> {
        let pool = &self.reader;
        let rows = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/spec_list.sql"))
                .bind(collection.as_str())
                .bind(after)
                .bind(include_archived)
                .bind(limit)
                .fetch_all(pool)
                .await?)
        })
        .await?;
        rows.iter().map(spec_from_row).collect()
    }

    /// Archives a spec (idempotent). [`StoreError::NotFound`] when there is none.
    pub async fn archive_spec(&self, collection: Collection, id: &str) -> Result<()> {
        let pool = &self.writer;
        let done = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/spec_archive.sql"))
                .bind(id)
                .bind(collection.as_str())
                .bind(now_ms())
                .execute(pool)
                .await?
                .rows_affected())
        })
        .await?;
        if done == 0 {
            Err(StoreError::NotFound)
        } else {
            Ok(())
        }
    }

    // ---- jobs (API side) ----------------------------------------------------------------

    /// Enqueues a job, or returns the job an idempotency key already names. With
    /// `reuse_report`, a stored report of an identical input completes the job at once.
    pub async fn enqueue(&self, job: &NewJob) -> Result<(JobRecord, Enqueued)> {
        let input = job.input.to_string();
        let pool = &self.writer;
        retry_busy(|| async {
            let now = now_ms();
            let mut tx = begin_immediate(pool).await?;
            if let Some((key, request_hash)) = &job.idempotency {
                let existing = sqlx::query(include_str!("../sql/job_by_idempotency_key.sql"))
                    .bind(key)
                    .fetch_optional(&mut *tx)
                    .await?;
                if let Some(row) = existing {
                    let stored: Option<String> = row.try_get("request_hash")?;
                    let rec = job_from_row(&row)?;
                    tx.rollback().await?;
                    if stored.as_deref() != Some(request_hash.as_str()) {
                        return Err(StoreError::Conflict(
                            "this Idempotency-Key was already used with a different request".into(),
                        ));
                    }
                    return Ok((rec, Enqueued::Replayed));
                }
            }
            let reuse: Option<String> = if job.reuse_report {
                sqlx::query_scalar(include_str!("../sql/job_find_report_by_hash.sql"))
                    .bind(&job.input_hash)
                    .bind(&job.kind)
                    .fetch_optional(&mut *tx)
                    .await?
            } else {
                None
            };
            let status = if reuse.is_some() {
                "succeeded"
            } else {
                "queued"
            };
            let row = sqlx::query(include_str!("../sql/job_insert.sql"))
                .bind(new_id())
                .bind(&job.kind)
                .bind(&input)
                .bind(status)
                .bind(&job.input_hash)
                .bind(&job.cabin_id)
                .bind(job.cabin_revision)
                .bind(job.priority)
                .bind(job.max_attempts)
                .bind(job.idempotency.as_ref().map(|(k, _)| k.as_str()))
                .bind(job.idempotency.as_ref().map(|(_, h)| h.as_str()))
                .bind(now)
                .bind(&reuse)
                .fetch_one(&mut *tx)
                .await;
            let row = match row {
                Err(e) if is_unique_violation(&e) => {
                    return Err(StoreError::Conflict(
                        "idempotency key already in use".into(),
                    ))
                }
                other => other?,
            };
            let rec = job_from_row(&row)?;
            if let Some(src) = &reuse {
                sqlx::query(include_str!("../sql/event_insert.sql"))
                    .bind(&rec.id)
                    .bind(0i64)
                    .bind("reused")
                    .bind(None::<String>)
                    .bind(format!("report of job {src}"))
                    .bind(now)
                    .execute(&mut *tx)
                    .await?;
            }
            tx.commit().await?;
            Ok((rec, Enqueued::Created))
        })
        .await
    }

    pub async fn get_job(&self, id: &str) -> Result<Option<JobRecord>> {
        let pool = &self.reader;
        let row = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/job_get.sql"))
                .bind(id)
                .fetch_optional(pool)
                .await?)
        })
        .await?;
        row.as_ref().map(job_from_row).transpose()
    }

    pub async fn list_jobs(&self, filter: &JobFilter) -> Result<Vec<JobRecord>> {
        let pool = &self.reader;
        let rows = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/job_list.sql"))
                .bind(filter.status.map(|s| s.as_str()))
                .bind(filter.kind.as_deref())
                .bind(filter.after.as_deref())
                .bind(filter.limit)
                .fetch_all(pool)
                .await?)
        })
        .await?;
        rows.iter().map(job_from_row).collect()
    }

    /// Requests cancellation: a queued job is cancelled at once, a running one at its worker's
    /// next progress check.
    pub async fn cancel_job(&self, id: &str) -> Result<CancelOutcome> {
        let pool = &self.writer;
        let row = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/job_cancel.sql"))
                .bind(id)
                .bind(now_ms())
                .fetch_optional(pool)
                .await?)
        })
        .await?;
        match row {
            Some(row) => Ok(CancelOutcome::Accepted(job_from_row(&row)?)),
            None => {
                // Read through the writer: it has seen every write of this process.
                let row = sqlx::query(include_str!("../sql/job_get.sql"))
                    .bind(id)
                    .fetch_optional(&self.writer)
                    .await?;
                match row {
                    Some(row) => Ok(CancelOutcome::AlreadyFinished(job_from_row(&row)?)),
                    None => Err(StoreError::NotFound),
                }
            }
        }
    }

    /// The report JSON text of a succeeded job, `None` until then.
    pub async fn get_report(&self, job_id: &str) -> Result<Option<String>> {
        let pool = &self.reader;
        retry_busy(|| async {
            Ok(sqlx::query_scalar(include_str!("../sql/report_get.sql"))
                .bind(job_id)
                .fetch_optional(pool)
                .await?)
        })
        .await
    }

    // ---- diagnostics --------------------------------------------------------------------

    pub async fn counts(&self) -> Result<Counts> {
        let row = sqlx::query(include_str!("../sql/diag_counts.sql"))
            .fetch_one(&self.writer)
            .await?;
        Ok(Counts {
            specs: row.try_get("specs")?,
            spec_revisions: row.try_get("spec_revisions")?,
            jobs: row.try_get("jobs")?,
            reports: row.try_get("reports")?,
            job_events: row.try_get("job_events")?,
        })
    }

    /// Per job: `(job_id, completions, reports)` — the exactly-once check of the tests.
    pub async fn completions(&self) -> Result<Vec<(String, i64, i64)>> {
        let rows = sqlx::query(include_str!("../sql/diag_completions.sql"))
            .fetch_all(&self.writer)
            .await?;
        rows.iter()
            .map(|r| {
                Ok((
                    r.try_get("job_id")?,
                    r.try_get("completions")?,
                    r.try_get("reports")?,
                ))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn processes_opening_a_new_database_at_once_all_succeed() {
        let dir = tempfile::tempdir().unwrap();
        let url = format!("sqlite://{}", dir.path().join("new.db").display());
        let handles: Vec<_> = (0..4)
            .map(|_| {
                let url = url.clone();
                tokio::spawn(async move { Store::open(&url).await })
            })
            .collect();
        for h in handles {
            h.await.unwrap().unwrap().ping().await.unwrap();
        }
    }

    #[tokio::test]
    async fn revisions_keep_old_bodies_and_archived_specs_refuse_new_ones() {
        let dir = tempfile::tempdir().unwrap();
        let s = Store::open(&format!("sqlite://{}", dir.path().join("s.db").display()))
            .await
            .unwrap();
        let a = s
            .create_spec(Collection::Vessel, &serde_json::json!({"v": 1}))
            .await
            .unwrap();
        let b = s
            .revise_spec(Collection::Vessel, &a.id, &serde_json::json!({"v": 2}))
            .await
            .unwrap();
        assert_eq!((b.revision, b.latest_revision), (2, 2));
        let old = s
            .get_spec(Collection::Vessel, &a.id, Some(1))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(old.body, serde_json::json!({"v": 1}));
        assert!(
            s.get_spec(Collection::Cabin, &a.id, None)
                .await
                .unwrap()
                .is_none(),
            "collections are separate"
        );
        s.archive_spec(Collection::Vessel, &a.id).await.unwrap();
        assert!(matches!(
            s.revise_spec(Collection::Vessel, &a.id, &serde_json::json!({"v": 3}))
                .await,
            Err(StoreError::Conflict(_))
        ));
        assert!(matches!(
            s.revise_spec(Collection::Vessel, "nope", &serde_json::json!({}))
                .await,
            Err(StoreError::NotFound)
        ));
        assert_eq!(s.counts().await.unwrap().spec_revisions, 2);
    }
}
