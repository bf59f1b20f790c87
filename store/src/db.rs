//! Opening the database: the connection options, the writer and reader pools, migrations.
//!
//! SQLite discipline:
//! - WAL journal, `synchronous = NORMAL`, `busy_timeout`, foreign keys on.
//! - Two pools on the same file: a *writer* with one connection (every write of this process
//!   is serialised here instead of fighting over the file lock) and a *reader* pool. Other
//!   processes (more workers) contend through `busy_timeout`.
//! - Multi-statement writes run in `BEGIN IMMEDIATE` transactions (the write lock is taken at
//!   the start, so a transaction never fails half-way on a lock upgrade), and every write is
//!   retried on `SQLITE_BUSY`/`SQLITE_LOCKED`, so "database is locked" never reaches a caller.

use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous,
};
use sqlx::{Sqlite, Transaction};

use crate::error::{retry_busy, Result};

/// Migrations of `migrations/`, applied by [`Store::open`].
pub static MIGRATOR: sqlx::migrate::Migrator = sqlx::migrate!("../migrations");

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
    pub(crate) writer: SqlitePool,
    pub(crate) reader: SqlitePool,
}

/// Milliseconds since the Unix epoch.
pub fn now_ms() -> i64 {
    chrono::Utc::now().timestamp_millis()
}

pub(crate) async fn begin_immediate(pool: &SqlitePool) -> Result<Transaction<'static, Sqlite>> {
    Ok(pool.begin_with("BEGIN IMMEDIATE").await?)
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
}
