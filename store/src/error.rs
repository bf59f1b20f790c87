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
    /// The request breaks a rule of the data (a key's role that does not fit its organisation,
    /// an unknown organisation, …): the server answers 422 with the message.
    #[error("invalid: {0}")]
    Invalid(String),
    /// Anything else: the caller logs it and answers 500.
    #[error("database error: {0}")]
    Db(#[from] sqlx::Error),
    #[error("migration error: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("corrupt row: {0}")]
    Corrupt(String),
}

pub type Result<T, E = StoreError> = std::result::Result<T, E>;

/// True for a transient failure worth retrying: SQLite's "busy"/"locked" family (primary
/// codes 5 and 6 in the extended code); on PostgreSQL a lost or refused connection (class 08,
/// `57P01`-`57P03` as `pg_terminate_backend` or a restart sends them, too many connections),
/// a serialization failure or a deadlock; and, on both, no connection within the acquire
/// timeout or a broken socket.
pub fn is_busy(e: &sqlx::Error) -> bool {
    match e {
        sqlx::Error::Database(d) => {
            if let Some(pg) = d.try_downcast_ref::<sqlx::postgres::PgDatabaseError>() {
                let code = pg.code();
                code.starts_with("08")
                    || matches!(
                        code,
                        "57P01" | "57P02" | "57P03" | "53300" | "40001" | "40P01"
                    )
            } else {
                d.try_downcast_ref::<sqlx::sqlite::SqliteError>().is_some()
                    && d.code()
                        .and_then(|c| c.parse::<i64>().ok())
                        .is_some_and(|c| matches!(c & 0xff, 5 | 6))
            }
        }
        sqlx::Error::PoolTimedOut | sqlx::Error::Io(_) => true,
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
                if attempt >= 3 {
                    tracing::warn!(attempt, "database unavailable, retrying: {e}");
                } else {
                    tracing::debug!(attempt, "database busy, retrying: {e}");
                }
                tokio::time::sleep(Duration::from_millis(delay_ms)).await;
                delay_ms = (delay_ms * 2).min(250);
            }
            other => return other,
        }
    }
    unreachable!()
}
