//! Errors of the store, and the busy/locked retry every statement runs under.

use std::future::Future;
use std::time::Duration;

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

pub(crate) fn is_unique_violation(e: &sqlx::Error) -> bool {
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
