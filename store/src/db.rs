//! Opening the database: the backend by URL, the connection options, the pools, migrations.
//!
//! `sqlite://…` (the default) or `postgres://…` (`postgresql://…`) picks the backend; the
//! statements and the logic above them are the same (see [`crate::sql`]).
//!
//! SQLite discipline:
//! - WAL journal, `synchronous = NORMAL`, `busy_timeout`, foreign keys on.
//! - Two pools on the same file: a *writer* with one connection (every write of this process
//!   is serialised here instead of fighting over the file lock) and a *reader* pool. Other
//!   processes (more workers) contend through `busy_timeout`.
//! - Multi-statement writes run in `BEGIN IMMEDIATE` transactions (the write lock is taken at
//!   the start, so a transaction never fails half-way on a lock upgrade), and every write is
//!   retried on `SQLITE_BUSY`/`SQLITE_LOCKED`, so "database is locked" never reaches a caller.
//!
//! PostgreSQL discipline:
//! - One pool of [`StoreOptions::connections`] for reads and writes (the server's row locks,
//!   not a process-local writer, serialise conflicting writes); `READ COMMITTED` transactions.
//! - Migrations of `migrations/postgres/` under sqlx's advisory lock, so processes starting
//!   at once apply them once.
//! - Job notifications (`NOTIFY deckvib_jobs`) come from one task per process after the
//!   enqueue committed, coalesced: a `NOTIFY` inside each enqueue would serialise all their
//!   commits on the server's notification lock.
//! - A lost connection (terminated backend, restart, network) is retried with backoff like a
//!   busy SQLite ([`crate::error::is_busy`]); every queue write is fenced, so a retry after a
//!   commit whose answer was lost applies nothing twice.
//! - The queue's frequent statements (claim, start, completions, heartbeats) run on a few
//!   connections kept out of the pool between them ([`KeptConnections`]): sqlx pings every
//!   connection it gets back (a round trip and a wake-up of the backend per statement, which
//!   cannot be turned off), and a worker sends several such statements per job.

use std::future::Future;
use std::pin::Pin;
use std::str::FromStr;
use std::sync::LazyLock;
use std::time::Duration;

use sqlx::error::BoxDynError;
use sqlx::migrate::{Migration, MigrationSource, MigrationType, Migrator};
use sqlx::pool::PoolConnection;
use sqlx::postgres::{PgConnectOptions, PgConnection, PgPool, PgPoolOptions, Postgres};
use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{ConnectOptions, Connection, Sqlite, Transaction};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tokio::sync::{Mutex as AsyncMutex, Notify, OwnedMutexGuard};

use crate::error::{retry_busy, Result};

/// Migrations of `migrations/` (SQLite), applied by [`Store::open`].
pub static MIGRATOR: LazyLock<Migrator> = LazyLock::new(|| embedded_migrator(embedded::SQLITE));

/// Migrations of `migrations/postgres/`, applied by [`Store::open`] on a PostgreSQL URL.
pub static PG_MIGRATOR: LazyLock<Migrator> =
    LazyLock::new(|| embedded_migrator(embedded::POSTGRES));

mod embedded {
    // `(file name, SQL)` of each migration folder, written by build.rs.
    include!(concat!(env!("OUT_DIR"), "/migrations.rs"));
}

/// Migration files compiled into the binary, as sqlx's folder resolver reads a folder
/// (`<version>_<description>.sql`, `-- no-transaction` first line), so the versions and
/// checksums are those `sqlx::migrate!` recorded in existing databases.
#[derive(Debug)]
struct Embedded(&'static [(&'static str, &'static str)]);

impl<'s> MigrationSource<'s> for Embedded {
    fn resolve(
        self,
    ) -> Pin<Box<dyn Future<Output = std::result::Result<Vec<Migration>, BoxDynError>> + Send + 's>>
    {
        let parsed = self.0.iter().map(|&(name, sql)| {
            let (version, rest) = name
                .split_once('_')
                .ok_or_else(|| format!("migration `{name}`: no `<version>_` prefix"))?;
            let version: i64 = version
                .parse()
                .map_err(|_| format!("migration `{name}`: the version is not an integer"))?;
            let kind = MigrationType::from_filename(rest);
            let description = rest.trim_end_matches(kind.suffix()).replace('_', " ");
            let no_tx = sql.starts_with("-- no-transaction");
            Ok(Migration::new(
                version,
                description.into(),
                kind,
                sql.into(),
                no_tx,
            ))
        });
        let out: std::result::Result<Vec<Migration>, BoxDynError> = parsed.collect();
        let out = out.map(|mut v| {
            v.sort_by_key(|m| m.version);
            v
        });
        Box::pin(std::future::ready(out))
    }
}

/// A `Migrator` over embedded files (sorted by version, as sqlx sorts a folder).
fn embedded_migrator(files: &'static [(&'static str, &'static str)]) -> Migrator {
    // `Migrator::new` is async only for folder sources; this source's future is ready at once.
    let mut fut = std::pin::pin!(Migrator::new(Embedded(files)));
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    match fut.as_mut().poll(&mut cx) {
        std::task::Poll::Ready(m) => m.expect("the embedded migrations are well named"),
        std::task::Poll::Pending => unreachable!("an embedded source resolves at once"),
    }
}

/// Options of [`Store::open_with`].
#[derive(Debug, Clone)]
pub struct StoreOptions {
    /// How long SQLite waits for another process's lock before answering busy.
    pub busy_timeout: Duration,
    /// Connections: SQLite's read pool (the writer is always one), PostgreSQL's pool.
    pub connections: u32,
    /// How long a statement waits for a free (or re-established) connection before it counts
    /// as a transient failure and is retried.
    pub acquire_timeout: Duration,
}

impl Default for StoreOptions {
    fn default() -> Self {
        Self {
            busy_timeout: Duration::from_secs(5),
            connections: 8,
            acquire_timeout: Duration::from_secs(5),
        }
    }
}

/// Which database a [`Store`] runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    Sqlite,
    Postgres,
}

impl Backend {
    /// The backend a database URL names: `postgres://` / `postgresql://`, else SQLite.
    pub fn of_url(url: &str) -> Backend {
        if url.starts_with("postgres://") || url.starts_with("postgresql://") {
            Backend::Postgres
        } else {
            Backend::Sqlite
        }
    }
}

#[derive(Clone, Debug)]
pub(crate) enum Pools {
    Sqlite {
        writer: SqlitePool,
        reader: SqlitePool,
    },
    Postgres {
        pool: PgPool,
        /// Wakes the notifier task ([`Store::wake_workers`]).
        wake: Arc<Notify>,
        /// The queue's connections kept out of the pool.
        kept: Arc<KeptConnections>,
    },
}

/// Runs `$body` once per backend arm with `$pool` bound to the backend's pool for `$role`
/// (`writer` or `reader`; PostgreSQL has one pool for both) and `$sql` to its statements.
/// The body is written once and type-checked against both drivers. It lives beside [`Pools`],
/// whose arms it matches; [`crate::sql`] only holds the statements (so `sql` depends on nothing).
macro_rules! on_pool {
    ($store:expr, $role:ident, |$pool:ident, $sql:ident| $body:expr) => {
        match &$store.pools {
            $crate::db::Pools::Sqlite { writer, reader } => {
                let _ = (&writer, &reader);
                let $pool = $crate::db::on_pool!(@role writer reader $role);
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

/// A few connections of the pool that the queue's statements keep between uses instead of
/// giving them back: sqlx pings each connection given back to its pool (one more round trip
/// and backend wake-up per statement). A kept connection is filled from the pool on first
/// use, so a process that never claims (a server without workers) holds none; when all are
/// busy a statement takes one from the pool as usual. A statement that fails or is
/// cancelled gives its connection back to the pool (which pings it and drops it if broken),
/// so a lost connection is replaced by the next use.
#[derive(Debug)]
pub(crate) struct KeptConnections {
    slots: Vec<Arc<AsyncMutex<Option<PoolConnection<Postgres>>>>>,
    /// Set by [`Store::close`]: the pool cannot close while connections are kept.
    closed: AtomicBool,
}

impl KeptConnections {
    /// Half the pool, at most 4 (claim, completions, starts and heartbeats run at once), so
    /// that the API's statements keep most of the pool.
    fn for_pool(connections: u32) -> KeptConnections {
        let n = (connections / 2).clamp(1, 4) as usize;
        KeptConnections {
            slots: (0..n).map(|_| Arc::new(AsyncMutex::new(None))).collect(),
            closed: AtomicBool::new(false),
        }
    }

    /// A connection for one statement: a free kept one (filled from the pool if empty),
    /// else one of the pool's.
    pub(crate) async fn get(&self, pool: &PgPool) -> Result<QueueConnection> {
        if !self.closed.load(Ordering::Acquire) {
            for slot in &self.slots {
                if let Ok(mut guard) = slot.clone().try_lock_owned() {
                    if guard.is_none() {
                        *guard = Some(pool.acquire().await?);
                    }
                    return Ok(QueueConnection::Kept {
                        slot: guard,
                        ok: false,
                    });
                }
            }
        }
        Ok(QueueConnection::Pooled(pool.acquire().await?))
    }

    /// Gives every kept connection back to the pool (before it closes).
    async fn release_all(&self) {
        self.closed.store(true, Ordering::Release);
        for slot in &self.slots {
            slot.lock().await.take();
        }
    }
}

/// A connection of [`KeptConnections::get`]. Call [`QueueConnection::succeeded`] after the
/// statement answered; a kept connection that was not (an error, a cancelled future) goes
/// back to the pool instead of staying kept.
pub(crate) enum QueueConnection {
    Kept {
        slot: OwnedMutexGuard<Option<PoolConnection<Postgres>>>,
        ok: bool,
    },
    Pooled(PoolConnection<Postgres>),
}

impl QueueConnection {
    pub(crate) fn conn(&mut self) -> &mut PgConnection {
        match self {
            QueueConnection::Kept { slot, .. } => slot.as_mut().expect("filled by get"),
            QueueConnection::Pooled(c) => c,
        }
    }

    /// The statement answered: the connection is fine to keep.
    pub(crate) fn succeeded(&mut self) {
        if let QueueConnection::Kept { ok, .. } = self {
            *ok = true;
        }
    }
}

impl Drop for QueueConnection {
    fn drop(&mut self) {
        if let QueueConnection::Kept { slot, ok: false } = self {
            // Back to the pool, which tests it (and drains an interrupted exchange).
            slot.take();
        }
    }
}

/// The database handle shared by server and workers (cheap to clone).
#[derive(Clone, Debug)]
pub struct Store {
    pub(crate) pools: Pools,
    /// Woken (every waiter) after a write of this process that finished jobs: what a
    /// report request that waits for its job listens to ([`Store::finished_jobs`]).
    pub(crate) finished: Arc<Notify>,
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    chrono::Utc::now().timestamp_millis()
}

/// A pool that opens write transactions: `BEGIN IMMEDIATE` on SQLite (the write lock at the
/// start), a plain `BEGIN` on PostgreSQL (row locks as the statements go).
pub(crate) trait WritePool {
    type Db: sqlx::Database;
    fn begin_write(&self) -> impl Future<Output = Result<Transaction<'static, Self::Db>>> + Send;
}

impl WritePool for SqlitePool {
    type Db = Sqlite;
    async fn begin_write(&self) -> Result<Transaction<'static, Sqlite>> {
        Ok(self.begin_with("BEGIN IMMEDIATE").await?)
    }
}

impl WritePool for PgPool {
    type Db = Postgres;
    async fn begin_write(&self) -> Result<Transaction<'static, Postgres>> {
        Ok(self.begin().await?)
    }
}

/// Sends the job notifications of one process. A `NOTIFY` serialises the commits of every
/// notifying transaction on the server (with their WAL flush), so it is not part of the
/// enqueue transactions: those commit in parallel, and this task sends one notification per
/// round trip for all the enqueues since the last one. Ends when the store is closed or
/// dropped.
async fn notifier(pool: PgPool, wake: Arc<Notify>) {
    let Some(statement) = crate::sql::POSTGRES.queue_notify else {
        return;
    };
    loop {
        tokio::select! {
            _ = wake.notified() => {}
            _ = tokio::time::sleep(Duration::from_secs(1)) => {
                // Only this task holds the handle: every clone of the store is gone.
                if Arc::strong_count(&wake) == 1 {
                    return;
                }
                continue;
            }
        }
        if pool.is_closed() {
            return;
        }
        let sent = retry_busy(|| async { Ok(sqlx::query(statement).execute(&pool).await?) }).await;
        if let Err(e) = sent {
            if pool.is_closed() {
                return;
            }
            tracing::warn!("job notification not sent (idle workers poll instead): {e}");
        }
    }
}

impl Store {
    /// Opens (creating a SQLite file if missing) the database at `url` and applies its
    /// backend's migrations. `sqlite::memory:` is not supported: the queue needs a database
    /// shared by processes.
    pub async fn open(url: &str) -> Result<Store> {
        Self::open_with(url, StoreOptions::default()).await
    }

    pub async fn open_with(url: &str, opts: StoreOptions) -> Result<Store> {
        match Backend::of_url(url) {
            Backend::Sqlite => Self::open_sqlite(url, opts).await,
            Backend::Postgres => Self::open_postgres(url, opts).await,
        }
    }

    /// Which backend this store runs on.
    pub fn backend(&self) -> Backend {
        match self.pools {
            Pools::Sqlite { .. } => Backend::Sqlite,
            Pools::Postgres { .. } => Backend::Postgres,
        }
    }

    async fn open_postgres(url: &str, opts: StoreOptions) -> Result<Store> {
        let mut options = PgConnectOptions::from_str(url)?;
        // Reports (about 12 KB of JSON for a modal analysis) are compressed when stored; lz4
        // costs the database about a third of the CPU of the default pglz (measured: 44
        // against 124 µs per report), and a report is written once per job. Only where the
        // server was built with it; reading needs no setting (each value names its method).
        let lz4 = retry_busy(|| async {
            let mut conn = options.connect().await?;
            let lz4: bool = sqlx::query_scalar(
                "SELECT COALESCE(bool_or(m = 'lz4'), false) FROM pg_settings, unnest(enumvals) AS m \
                 WHERE name = 'default_toast_compression'",
            )
            .fetch_one(&mut conn)
            .await?;
            let _ = conn.close().await;
            Ok(lz4)
        })
        .await?;
        if lz4 {
            options = options.options([("default_toast_compression", "lz4")]);
        }
        // Connecting is retried like any transient failure (the server may be starting).
        let pool = retry_busy(|| async {
            Ok(PgPoolOptions::new()
                .max_connections(opts.connections.max(2))
                .min_connections(1)
                .acquire_timeout(opts.acquire_timeout)
                // No ping before each use (a round trip per statement): sqlx pings a
                // connection when it goes back to the pool and drops a broken one, and a
                // statement that meets a connection cut while idle (`pg_terminate_backend`, a
                // restart) fails as transient and is retried on a fresh one.
                .test_before_acquire(false)
                .connect_with(options.clone())
                .await?)
        })
        .await?;
        retry_busy(|| async { Ok(PG_MIGRATOR.run(&pool).await?) }).await?;
        let wake = Arc::new(Notify::new());
        tokio::spawn(notifier(pool.clone(), wake.clone()));
        let kept = Arc::new(KeptConnections::for_pool(opts.connections.max(2)));
        Ok(Store {
            pools: Pools::Postgres { pool, wake, kept },
            finished: Arc::new(Notify::new()),
        })
    }

    /// Notified after every write of this process (this `Store` and its clones) that moved a
    /// job to a final state: an in-process pool's completions and cancels. Jobs finished by
    /// other processes are not heard of here; a waiter re-reads on a timer as well.
    pub fn finished_jobs(&self) -> &Notify {
        &self.finished
    }

    /// Tells idle workers that a job is due (after the transaction that made it due has
    /// committed): on PostgreSQL a `NOTIFY deckvib_jobs` from the notifier task, coalesced
    /// (one notification in flight, however many enqueues asked for it meanwhile); nothing on
    /// SQLite.
    pub(crate) fn wake_workers(&self) {
        if let Pools::Postgres { wake, .. } = &self.pools {
            wake.notify_one();
        }
    }

    async fn open_sqlite(url: &str, opts: StoreOptions) -> Result<Store> {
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
                .max_connections(opts.connections.max(1))
                .min_connections(1)
                .acquire_timeout(Duration::from_secs(60))
                .connect_with(read_options.clone())
                .await?)
        })
        .await?;
        Ok(Store {
            pools: Pools::Sqlite { writer, reader },
            finished: Arc::new(Notify::new()),
        })
    }

    /// Closes the pools (on SQLite checkpointing the WAL on the last connection).
    pub async fn close(&self) {
        match &self.pools {
            Pools::Sqlite { writer, reader } => {
                reader.close().await;
                writer.close().await;
            }
            Pools::Postgres { pool, wake, kept } => {
                kept.release_all().await;
                pool.close().await;
                wake.notify_one(); // the notifier sees the closed pool and ends
            }
        }
    }

    /// `SELECT 1` on the read pool.
    pub async fn ping(&self) -> Result<()> {
        on_pool!(self, reader, |pool, _sql| {
            sqlx::query("SELECT 1").execute(pool).await?;
        });
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn processes_opening_a_new_database_at_once_all_succeed() {
        let db = crate::diag::TestDatabase::create().await;
        let handles: Vec<_> = (0..4)
            .map(|_| {
                let url = db.url.clone();
                tokio::spawn(async move { Store::open(&url).await })
            })
            .collect();
        for h in handles {
            h.await.unwrap().unwrap().ping().await.unwrap();
        }
    }

    #[test]
    fn both_default_catalogues_carry_the_same_rows() {
        // The PostgreSQL migration is the SQLite one with ON CONFLICT for INSERT OR IGNORE.
        let rows = |sql: &str| {
            sql.lines()
                .filter(|l| !l.trim_start().starts_with("--"))
                .collect::<Vec<_>>()
                .join("\n")
                .replace("INSERT OR IGNORE INTO", "INSERT INTO")
                .replace("\nON CONFLICT DO NOTHING;", ";")
        };
        let sqlite = rows(include_str!(
            "../../migrations/20261215000002_default_catalogue.sql"
        ));
        let postgres = rows(include_str!(
            "../../migrations/postgres/20261216000002_default_catalogue.sql"
        ));
        assert!(sqlite.contains("INSERT INTO spec_revisions"));
        assert_eq!(sqlite, postgres);
    }

    #[test]
    fn the_url_picks_the_backend() {
        assert_eq!(Backend::of_url("sqlite://x.db"), Backend::Sqlite);
        assert_eq!(Backend::of_url("postgres://h/db"), Backend::Postgres);
        assert_eq!(Backend::of_url("postgresql://h/db"), Backend::Postgres);
    }
}
