//! The job queue (worker side), after River/Oban: the job row is the truth.
//!
//! - [`Store::claim`]: one `UPDATE … WHERE id IN (SELECT … ORDER BY priority, run_at, id
//!   LIMIT n) RETURNING …` sets the worker, `attempt + 1` and the lease (on PostgreSQL the
//!   inner select is `FOR UPDATE SKIP LOCKED`, so concurrent claimers skip each other's rows).
//! - [`Store::heartbeat`]: progress + lease renewal, fenced on `(locked_by, attempt)`; tells the
//!   worker whether it still holds the lease and whether cancellation was requested.
//! - [`Store::finish`]: completions, failures and cancellations, each fenced, in one
//!   write transaction per batch (`BEGIN IMMEDIATE` on SQLite); a success inserts its report in that same
//!   transaction, so a report exists exactly once.
//! - [`Store::rescue_expired`]: expired leases back to queued with backoff (or failed).
//! - [`Store::job_wakeups`]: `LISTEN/NOTIFY` wake-ups on PostgreSQL (polling stays the
//!   fallback).
//!
//! The module is split by concern: `claim.rs` (claim, start, heartbeat), `commit.rs` (the
//! batch of starts and outcomes: `finish`, `commit`), `rescue.rs` (expired leases),
//! `wakeups.rs` (`LISTEN`), and the tests in `tests.rs`. The types and the statement macros
//! shared by them are here.

use crate::records::{JobId, KindName};

/// The fence of one claimed attempt: only this `(job, worker, attempt)` may write the result.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Lease {
    pub job_id: JobId,
    pub worker_id: String,
    pub attempt: i64,
}

/// A job handed to a worker by [`Store::claim`].
#[derive(Debug, Clone)]
pub struct Claimed {
    pub lease: Lease,
    /// The kind as stored. The worker parses it; one this build cannot run (a row written by a
    /// newer build) fails that one job instead of the whole claim failing.
    pub kind: KindName,
    pub input: serde_json::Value,
    pub max_attempts: i64,
    /// True when the claim started it (`running`); false when it is prefetched (still
    /// `queued`, leased to this worker): the worker calls [`Store::start`] when a slot frees.
    pub started: bool,
}

/// Answer of a heartbeat.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Heartbeat {
    /// False when the lease was lost (rescued, released or the job finished elsewhere).
    pub alive: bool,
    pub cancel_requested: bool,
}

/// The start of a prefetched job (see [`Store::commit`]): its lease and when its slot took it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Start {
    pub lease: Lease,
    pub at_ms: i64,
}

/// Answer of [`Store::commit`]: per start and per outcome, whether it applied.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Committed {
    pub started: Vec<bool>,
    pub finished: Vec<bool>,
}

/// Backoff of retries: `base · 2^(attempt−1)` capped at `cap`, plus up to `base` of jitter.
#[derive(Debug, Clone, Copy)]
pub struct RescueSettings {
    pub backoff_base_ms: i64,
    pub backoff_cap_ms: i64,
}

impl Default for RescueSettings {
    fn default() -> Self {
        Self {
            backoff_base_ms: 1_000,
            backoff_cap_ms: 60_000,
        }
    }
}

/// The end of one attempt.
#[derive(Debug, Clone)]
pub enum Outcome {
    Succeeded {
        lease: Lease,
        input_hash: String,
        report_json: String,
    },
    /// `retryable`: back to the queue while attempts remain; otherwise failed at once
    /// (input errors are not retryable).
    Failed {
        lease: Lease,
        error: String,
        retryable: bool,
    },
    /// The analysis stopped because cancellation was requested.
    Cancelled { lease: Lease },
    /// Graceful shutdown: back to the queue without spending the attempt.
    Released { lease: Lease },
}

impl Outcome {
    pub fn lease(&self) -> &Lease {
        match self {
            Outcome::Succeeded { lease, .. }
            | Outcome::Failed { lease, .. }
            | Outcome::Cancelled { lease }
            | Outcome::Released { lease } => lease,
        }
    }
}

/// One queue statement, retried while busy: `$run` (given the executor and the backend's
/// statements) is sent, and `$then` maps its answer `$out`. On PostgreSQL on a kept connection
/// ([`crate::db::KeptConnections`]: no ping after each statement), on SQLite on the writer.
macro_rules! queue_statement {
    ($store:expr, |$exec:ident, $sql:ident| $run:expr, |$out:ident| $then:expr) => {
        match &$store.pools {
            $crate::db::Pools::Sqlite { writer, .. } => {
                let $sql: &$crate::sql::Sql = &$crate::sql::SQLITE;
                let $out = $crate::error::retry_busy(|| async {
                    let $exec = writer;
                    Ok($run.await?)
                })
                .await?;
                $then
            }
            $crate::db::Pools::Postgres { pool, kept, .. } => {
                let $sql: &$crate::sql::Sql = &$crate::sql::POSTGRES;
                let $out = $crate::error::retry_busy(|| async {
                    let mut connection = kept.get(pool).await?;
                    let $exec = connection.conn();
                    let out = $run.await?;
                    connection.succeeded();
                    Ok(out)
                })
                .await?;
                $then
            }
        }
    };
}

/// Runs one fenced transition (`… WHERE id = ? AND locked_by = ? AND attempt = ? AND
/// status = 'running'`, binding job, worker, attempt and now) on `$tx`; true when it applied.
macro_rules! fenced_transition {
    ($tx:expr, $sql:expr, $lease:expr, $now:expr) => {
        sqlx::query($sql)
            .bind($lease.job_id)
            .bind(&$lease.worker_id)
            .bind($lease.attempt)
            .bind($now)
            .execute(&mut *$tx)
            .await?
            .rows_affected()
            == 1
    };
}

/// Appends one `job_events` row on `$tx`.
macro_rules! event {
    ($tx:expr, $sql:expr, $lease:expr, $event:expr, $detail:expr, $now:expr) => {
        sqlx::query($sql.event_insert)
            .bind($lease.job_id)
            .bind($lease.attempt)
            .bind($event)
            .bind(&$lease.worker_id)
            .bind($detail)
            .bind($now)
            .execute(&mut *$tx)
            .await?
    };
}

mod claim;
mod commit;
mod rescue;
#[cfg(test)]
mod tests;
mod wakeups;

pub use wakeups::JobWakeups;
