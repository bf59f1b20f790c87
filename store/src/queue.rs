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

use sqlx::postgres::PgListener;

use crate::db::{now_ms, Pools, WritePool};
use crate::error::{retry_busy, Result};
use crate::records::{json_column, kind_column, JobId, JobStatus, KindName, StoreRow};
use crate::db::on_pool;
use crate::{Store, StoreError};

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
            Pools::Sqlite { writer, .. } => {
                let $sql: &crate::sql::Sql = &crate::sql::SQLITE;
                let $out = retry_busy(|| async {
                    let $exec = writer;
                    Ok($run.await?)
                })
                .await?;
                $then
            }
            Pools::Postgres { pool, kept, .. } => {
                let $sql: &crate::sql::Sql = &crate::sql::POSTGRES;
                let $out = retry_busy(|| async {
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

impl Store {
    /// Claims up to `n` due jobs for `worker_id`, leased for `lease_ms`: the first `start_now`
    /// of them (queue order) start at once, the others are prefetched (see [`Claimed::started`]).
    pub async fn claim(
        &self,
        worker_id: &str,
        n: i64,
        start_now: i64,
        lease_ms: i64,
    ) -> Result<Vec<Claimed>> {
        let mut out = queue_statement!(
            self,
            |exec, sql| sqlx::query(sql.queue_claim)
                .bind(worker_id)
                .bind(now_ms())
                .bind(lease_ms)
                .bind(n)
                .bind(start_now)
                .fetch_all(exec),
            |rows| {
                let mut out = Vec::with_capacity(rows.len());
                for row in rows {
                    let status: String = row.col("status")?;
                    out.push(Claimed {
                        lease: Lease {
                            job_id: row.col("id")?,
                            worker_id: worker_id.to_string(),
                            attempt: row.col("attempt")?,
                        },
                        kind: kind_column(&row)?,
                        input: json_column(&row, "input")?,
                        max_attempts: row.col("max_attempts")?,
                        started: status == "running",
                    });
                }
                out
            }
        );
        // Claim order is the queue order (RETURNING has none of its own); those started
        // first, as the statement chose them in queue order.
        out.sort_by_key(|c| (!c.started, c.lease.job_id));
        Ok(out)
    }

    /// Starts a prefetched job: `running`, `started_at` now, lease renewed until now +
    /// `lease_ms`, fenced on the lease. False when the lease was lost or the job was cancelled
    /// while it waited (the worker drops it; nothing was written).
    pub async fn start(&self, lease: &Lease, lease_ms: i64) -> Result<bool> {
        let affected = queue_statement!(
            self,
            |exec, sql| {
                let now = now_ms();
                sqlx::query(sql.queue_start)
                    .bind(lease.job_id)
                    .bind(&lease.worker_id)
                    .bind(lease.attempt)
                    .bind(now)
                    .bind(now + lease_ms)
                    .execute(exec)
            },
            |done| done.rows_affected()
        );
        Ok(affected == 1)
    }

    /// Writes progress (monotone) and renews the lease until now + `lease_ms`, fenced.
    pub async fn heartbeat(
        &self,
        lease: &Lease,
        progress: f64,
        lease_ms: i64,
    ) -> Result<Heartbeat> {
        let progress = if progress.is_finite() {
            progress.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let row: Option<i64> = queue_statement!(
            self,
            |exec, sql| sqlx::query_scalar(sql.queue_heartbeat)
                .bind(lease.job_id)
                .bind(&lease.worker_id)
                .bind(lease.attempt)
                .bind(progress)
                .bind(now_ms() + lease_ms)
                .fetch_optional(exec),
            |row| row
        );
        Ok(match row {
            Some(c) => Heartbeat {
                alive: true,
                cancel_requested: c != 0,
            },
            None => Heartbeat {
                alive: false,
                cancel_requested: false,
            },
        })
    }

    /// Applies outcomes in one write transaction; each is fenced on its lease. Returns, per
    /// outcome, whether it was applied (false: the lease had been lost, nothing written).
    ///
    /// A retry after a lost connection is safe: if the first commit did land, every outcome is
    /// fenced out on the retry (answered false), so nothing is completed or reported twice.
    pub async fn finish(&self, outcomes: &[Outcome], retry: RescueSettings) -> Result<Vec<bool>> {
        Ok(self.commit(&[], 0, outcomes, retry).await?.finished)
    }

    /// One batch of a worker's writes: the starts of prefetched jobs (each as [`Store::start`],
    /// `started_at` its [`Start::at_ms`], the lease renewed for `start_lease_ms`) and outcomes
    /// (as [`Store::finish`]), each fenced on its own lease; the starts apply before the
    /// outcomes. On PostgreSQL the starts and the successes are one statement, so a start costs
    /// no round trip of its own; it commits durably when the batch holds a completion and
    /// without waiting for a flush otherwise (as [`Store::start`]). A success whose start is in
    /// the same batch (a short analysis that ended before its start was written) is started and
    /// completed in one write: the job goes from prefetched to succeeded, with its start time.
    pub async fn commit(
        &self,
        starts: &[Start],
        start_lease_ms: i64,
        outcomes: &[Outcome],
        retry: RescueSettings,
    ) -> Result<Committed> {
        let committed = self
            .commit_once(starts, start_lease_ms, outcomes, retry)
            .await?;
        // A released job is due at once: wake the listening workers.
        if outcomes
            .iter()
            .zip(&committed.finished)
            .any(|(o, ok)| *ok && matches!(o, Outcome::Released { .. }))
        {
            self.wake_workers();
        }
        Ok(committed)
    }

    async fn commit_once(
        &self,
        starts: &[Start],
        start_lease_ms: i64,
        outcomes: &[Outcome],
        retry: RescueSettings,
    ) -> Result<Committed> {
        // Arrays are PostgreSQL's: only its statements have the batch form.
        let (Pools::Postgres { pool, kept, .. }, Some(statement)) =
            (&self.pools, crate::sql::POSTGRES.queue_succeed_many)
        else {
            return self
                .commit_in_transaction(starts, start_lease_ms, outcomes, retry)
                .await;
        };
        // PostgreSQL: the starts and the successes (nearly every outcome) in one statement,
        // the rest in a transaction as on SQLite. Each write is fenced on its own, so the two
        // commits need not be one.
        let mut finished = vec![false; outcomes.len()];
        // A success whose start is in this batch takes the start into its own write.
        let start_of: std::collections::HashMap<&Lease, i64> =
            starts.iter().map(|s| (&s.lease, s.at_ms)).collect();
        let mut merged = std::collections::HashMap::new();
        let mut seen = std::collections::HashSet::new();
        let (mut ids, mut workers, mut attempts, mut hashes, mut bodies, mut started_at) = (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
            Vec::new(),
        );
        let mut others = Vec::new();
        let mut other_at = Vec::new();
        for (i, o) in outcomes.iter().enumerate() {
            match o {
                // The same lease twice in a batch applies once (the second is fenced out),
                // as it would in sequence; the arrays must name each job once.
                Outcome::Succeeded { lease, .. } if !seen.insert(lease.job_id) => {}
                Outcome::Succeeded {
                    lease,
                    input_hash,
                    report_json,
                } => {
                    ids.push(lease.job_id.to_string());
                    workers.push(lease.worker_id.as_str());
                    attempts.push(lease.attempt);
                    hashes.push(input_hash.as_str());
                    bodies.push(report_json.as_str());
                    let at = start_of.get(lease).copied();
                    if at.is_some() {
                        merged.insert(lease, i);
                    }
                    started_at.push(at);
                }
                other => {
                    others.push(other.clone());
                    other_at.push(i);
                }
            }
        }
        let mut start_seen = std::collections::HashSet::new();
        let (mut start_ids, mut start_workers, mut start_attempts, mut start_at) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for st in starts {
            let l = &st.lease;
            // The same start twice is one (idempotent). Two leases of one job may both be sent:
            // the fence lets at most one of them match the row.
            if !merged.contains_key(l)
                && start_seen.insert((l.job_id, l.worker_id.as_str(), l.attempt))
            {
                start_ids.push(l.job_id.to_string());
                start_workers.push(l.worker_id.as_str());
                start_attempts.push(l.attempt);
                start_at.push(st.at_ms);
            }
        }
        let mut started_ids = std::collections::HashSet::new();
        if !ids.is_empty() || !start_ids.is_empty() {
            let rows: Vec<(JobId, bool, i64, String)> = retry_busy(|| async {
                let now = now_ms();
                let mut c = kept.get(pool).await?;
                let rows = sqlx::query_as(statement)
                    .bind(&ids)
                    .bind(&workers)
                    .bind(&attempts)
                    .bind(&hashes)
                    .bind(&bodies)
                    .bind(now)
                    .bind(&start_ids)
                    .bind(&start_workers)
                    .bind(&start_attempts)
                    .bind(now + start_lease_ms)
                    .bind(&started_at)
                    .bind(&start_at)
                    .fetch_all(c.conn())
                    .await?;
                c.succeeded();
                Ok(rows)
            })
            .await?;
            let mut done = std::collections::HashSet::new();
            for (id, started, attempt, worker) in rows {
                if started {
                    started_ids.insert((id, worker, attempt));
                } else {
                    done.insert(id);
                }
            }
            let mut first = std::collections::HashSet::new();
            for (i, o) in outcomes.iter().enumerate() {
                if let Outcome::Succeeded { lease, .. } = o {
                    finished[i] = done.contains(&lease.job_id) && first.insert(lease.job_id);
                }
            }
        }
        // A merged start applied if its completion did.
        let started = starts
            .iter()
            .map(|st| match merged.get(&st.lease) {
                Some(&i) => finished[i],
                None => {
                    let l = &st.lease;
                    started_ids.contains(&(l.job_id, l.worker_id.clone(), l.attempt))
                }
            })
            .collect();
        if !others.is_empty() {
            let rest = self
                .commit_in_transaction(&[], 0, &others, retry)
                .await?
                .finished;
            for (i, ok) in other_at.into_iter().zip(rest) {
                finished[i] = ok;
            }
        }
        Ok(Committed { started, finished })
    }

    /// Applies starts and outcomes in one write transaction, one fenced statement (and its
    /// report and event) each.
    async fn commit_in_transaction(
        &self,
        starts: &[Start],
        start_lease_ms: i64,
        outcomes: &[Outcome],
        retry: RescueSettings,
    ) -> Result<Committed> {
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                let now = now_ms();
                let mut tx = pool.begin_write().await?;
                let mut started = Vec::with_capacity(starts.len());
                for st in starts {
                    let l = &st.lease;
                    let n = sqlx::query(sql.queue_start)
                        .bind(l.job_id)
                        .bind(&l.worker_id)
                        .bind(l.attempt)
                        .bind(st.at_ms)
                        .bind(now + start_lease_ms)
                        .execute(&mut *tx)
                        .await?
                        .rows_affected();
                    started.push(n == 1);
                }
                let mut applied = Vec::with_capacity(outcomes.len());
                for o in outcomes {
                    let l = o.lease();
                    let ok = match o {
                        Outcome::Succeeded {
                            input_hash,
                            report_json,
                            ..
                        } => {
                            let ok = fenced_transition!(tx, sql.queue_succeed, l, now);
                            if ok {
                                sqlx::query(sql.queue_report_insert)
                                    .bind(l.job_id)
                                    .bind(input_hash)
                                    .bind(report_json)
                                    .bind(now)
                                    .execute(&mut *tx)
                                    .await?;
                                event!(tx, sql, l, "succeeded", None::<&str>, now);
                            }
                            ok
                        }
                        Outcome::Failed {
                            error, retryable, ..
                        } => {
                            let status: Option<String> = sqlx::query_scalar(sql.queue_fail)
                                .bind(l.job_id)
                                .bind(&l.worker_id)
                                .bind(l.attempt)
                                .bind(now)
                                .bind(*retryable)
                                .bind(error)
                                .bind(retry.backoff_base_ms)
                                .bind(retry.backoff_cap_ms)
                                .fetch_optional(&mut *tx)
                                .await?;
                            if let Some(status) = &status {
                                let ev = if status == "queued" {
                                    "retry"
                                } else {
                                    "failed"
                                };
                                event!(tx, sql, l, ev, Some(error.as_str()), now);
                            }
                            status.is_some()
                        }
                        Outcome::Cancelled { .. } | Outcome::Released { .. } => {
                            let (stmt, ev, detail) = match o {
                                Outcome::Cancelled { .. } => {
                                    (sql.queue_cancelled, "cancelled", None)
                                }
                                _ => (sql.queue_release, "released", Some("worker shut down")),
                            };
                            let ok = fenced_transition!(tx, stmt, l, now);
                            if ok {
                                event!(tx, sql, l, ev, detail, now);
                            }
                            ok
                        }
                    };
                    applied.push(ok);
                }
                tx.commit().await?;
                Ok(Committed {
                    started,
                    finished: applied,
                })
            })
            .await
        })
    }

    /// Rescues jobs whose lease expired. Returns `(job_id, new_status)` of each.
    pub async fn rescue_expired(
        &self,
        settings: RescueSettings,
    ) -> Result<Vec<(JobId, JobStatus)>> {
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                let now = now_ms();
                let mut tx = pool.begin_write().await?;
                let rows = sqlx::query(sql.queue_rescue)
                    .bind(now)
                    .bind(settings.backoff_base_ms)
                    .bind(settings.backoff_cap_ms)
                    .fetch_all(&mut *tx)
                    .await?;
                let mut out = Vec::with_capacity(rows.len());
                for row in &rows {
                    let lease = Lease {
                        job_id: row.col("id")?,
                        worker_id: row.col::<Option<String>>("locked_by")?.unwrap_or_default(),
                        attempt: row.col("attempt")?,
                    };
                    let status: String = row.col("status")?;
                    let status = JobStatus::parse(&status)
                        .ok_or_else(|| StoreError::Corrupt(format!("job status `{status}`")))?;
                    let ev = match status {
                        JobStatus::Queued => "retry",
                        other => other.as_str(),
                    };
                    event!(tx, sql, lease, ev, Some("lease expired"), now);
                    out.push((lease.job_id, status));
                }
                let rows = sqlx::query(sql.queue_rescue_prefetched)
                    .bind(now)
                    .fetch_all(&mut *tx)
                    .await?;
                for row in &rows {
                    let lease = Lease {
                        job_id: row.col("id")?,
                        worker_id: row.col::<Option<String>>("locked_by")?.unwrap_or_default(),
                        attempt: row.col("attempt")?,
                    };
                    let detail = Some("lease expired before it started");
                    event!(tx, sql, lease, "released", detail, now);
                    out.push((lease.job_id, JobStatus::Queued));
                }
                tx.commit().await?;
                Ok(out)
            })
            .await
        })
    }

    /// Wake-ups for an idle worker: on PostgreSQL a `LISTEN deckvib_jobs` connection of its
    /// own (every enqueue and release notifies on commit), `None` on SQLite (the worker polls;
    /// in-process enqueues wake the server's own pool directly).
    pub async fn job_wakeups(&self) -> Result<Option<JobWakeups>> {
        match &self.pools {
            Pools::Sqlite { .. } => Ok(None),
            Pools::Postgres { pool, .. } => {
                let mut listener = PgListener::connect_with(pool).await?;
                listener.listen(NOTIFY_CHANNEL).await?;
                Ok(Some(JobWakeups {
                    listener,
                    failures: 0,
                }))
            }
        }
    }
}

/// The channel of [`Store::job_wakeups`] (`queue_notify.sql` notifies it).
const NOTIFY_CHANNEL: &str = "deckvib_jobs";

/// A `LISTEN` connection that tells an idle worker when to claim (see [`Store::job_wakeups`]).
pub struct JobWakeups {
    listener: PgListener,
    failures: u32,
}

impl std::fmt::Debug for JobWakeups {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JobWakeups")
            .field("failures", &self.failures)
            .finish()
    }
}

impl JobWakeups {
    /// Resolves when a job may be due: a notification arrived, or the listening connection
    /// was lost (a notification may have been missed while it was down; sqlx reconnects and
    /// listens again on the next call). While the database cannot be reached it retries with
    /// backoff (up to 5 s) and never returns an error: polling covers that time.
    pub async fn wait(&mut self) {
        loop {
            match self.listener.try_recv().await {
                Ok(Some(_)) => {
                    self.failures = 0;
                    return;
                }
                Ok(None) => {
                    tracing::warn!("job notifications: connection lost; listening again");
                    return;
                }
                Err(e) => {
                    self.failures += 1;
                    let delay = (50u64 << self.failures.min(7)).min(5_000);
                    tracing::warn!(
                        failures = self.failures,
                        "job notifications unavailable, retrying in {delay} ms: {e}"
                    );
                    tokio::time::sleep(std::time::Duration::from_millis(delay)).await;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Counts, NewJob};

    async fn store() -> (Store, crate::diag::TestDatabase) {
        crate::diag::TestDatabase::open().await
    }

    fn job(n: i64) -> NewJob {
        NewJob {
            kind: "modal".into(),
            input: serde_json::json!({"n": n}),
            input_hash: format!("h{n}"),
            cabin_id: None,
            cabin_revision: None,
            priority: 0,
            max_attempts: 2,
            idempotency: None,
            reuse_report: false,
            organisation_id: crate::YARD,
        }
    }

    fn success(lease: &Lease) -> Outcome {
        Outcome::Succeeded {
            lease: lease.clone(),
            input_hash: "h".into(),
            report_json: "{}".into(),
        }
    }

    const FAST: RescueSettings = RescueSettings {
        backoff_base_ms: 0,
        backoff_cap_ms: 0,
    };

    #[tokio::test]
    async fn a_stale_lease_cannot_complete_and_the_report_exists_once() {
        let (s, _d) = store().await;
        s.enqueue(&job(1)).await.unwrap();
        let a = s.claim("a", 10, 10, 0).await.unwrap();
        assert_eq!(a.len(), 1);
        assert_eq!(a[0].lease.attempt, 1);
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
        // The lease (0 ms) has expired: rescue puts it back, b claims attempt 2.
        let rescued = s.rescue_expired(FAST).await.unwrap();
        assert_eq!(rescued[0].1, JobStatus::Queued);
        let b = s.claim("b", 10, 10, 60_000).await.unwrap();
        assert_eq!(b[0].lease.attempt, 2);
        assert!(!s.heartbeat(&a[0].lease, 0.5, 60_000).await.unwrap().alive);
        assert!(s.heartbeat(&b[0].lease, 0.5, 60_000).await.unwrap().alive);
        // a's late completion is fenced out; b's lands; a second b completion is a no-op.
        assert_eq!(
            s.finish(&[success(&a[0].lease)], FAST).await.unwrap(),
            vec![false]
        );
        assert_eq!(
            s.finish(&[success(&b[0].lease)], FAST).await.unwrap(),
            vec![true]
        );
        assert_eq!(
            s.finish(&[success(&b[0].lease)], FAST).await.unwrap(),
            vec![false]
        );
        let j = s
            .get_job(b[0].lease.job_id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!((j.status, j.attempt), (JobStatus::Succeeded, 2));
        let c: Counts = s.counts().await.unwrap();
        assert_eq!(c.reports, 1);
    }

    #[tokio::test]
    async fn attempts_run_out_and_input_errors_fail_at_once() {
        let (s, _d) = store().await;
        s.enqueue(&job(1)).await.unwrap();
        s.enqueue(&job(2)).await.unwrap();
        let c = s.claim("a", 1, 1, 0).await.unwrap();
        assert_eq!(c.len(), 1, "claims at most n");
        let bad = Outcome::Failed {
            lease: c[0].lease.clone(),
            error: "invalid input: /cabin/mass_kg: mass must be > 0".into(),
            retryable: false,
        };
        assert_eq!(s.finish(&[bad], FAST).await.unwrap(), vec![true]);
        let j = s
            .get_job(c[0].lease.job_id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!((j.status, j.attempt), (JobStatus::Failed, 1));
        assert!(j.error.unwrap().contains("mass_kg"));

        // Job 2: two expired leases with max_attempts = 2 → failed with the reason.
        for attempt in 1..=2 {
            let c = s.claim("w", 1, 1, 0).await.unwrap();
            assert_eq!(c[0].lease.attempt, attempt);
            tokio::time::sleep(std::time::Duration::from_millis(5)).await;
            s.rescue_expired(FAST).await.unwrap();
        }
        assert!(s.claim("w", 1, 1, 0).await.unwrap().is_empty());
        let jobs = s
            .list_jobs(&crate::JobFilter {
                limit: 10,
                ..Default::default()
            })
            .await
            .unwrap();
        let j2 = &jobs[1];
        assert_eq!((j2.status, j2.attempt), (JobStatus::Failed, 2));
        assert!(
            j2.error.as_deref().unwrap().contains("no attempts left"),
            "{j2:?}"
        );
    }

    #[tokio::test]
    async fn release_gives_the_attempt_back_and_cancel_flags_running_jobs() {
        let (s, _d) = store().await;
        let (queued, _) = s.enqueue(&job(1)).await.unwrap();
        let c = s.claim("a", 1, 1, 60_000).await.unwrap();
        let cancel = s.cancel_job(queued.id, crate::Scope::Yard).await.unwrap();
        match cancel {
            crate::CancelOutcome::Accepted(j) => {
                assert_eq!(j.status, JobStatus::Running);
                assert!(j.cancel_requested);
            }
            other => panic!("{other:?}"),
        }
        let hb = s.heartbeat(&c[0].lease, 0.3, 60_000).await.unwrap();
        assert!(hb.alive && hb.cancel_requested);
        // A release of a job whose cancellation was requested cancels it.
        s.finish(
            &[Outcome::Released {
                lease: c[0].lease.clone(),
            }],
            FAST,
        )
        .await
        .unwrap();
        let j = s
            .get_job(queued.id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(j.status, JobStatus::Cancelled);

        let (other, _) = s.enqueue(&job(2)).await.unwrap();
        let c = s.claim("a", 1, 1, 60_000).await.unwrap();
        s.finish(
            &[Outcome::Released {
                lease: c[0].lease.clone(),
            }],
            FAST,
        )
        .await
        .unwrap();
        let j = s
            .get_job(other.id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(
            (j.status, j.attempt, j.locked_by),
            (JobStatus::Queued, 0, None)
        );
    }

    #[tokio::test]
    async fn a_prefetched_job_stays_queued_until_it_starts() {
        let (s, _d) = store().await;
        let (first, _) = s.enqueue(&job(1)).await.unwrap();
        let (second, _) = s.enqueue(&job(2)).await.unwrap();
        // One slot free, room for two: the first starts, the second is prefetched.
        let c = s.claim("a", 2, 1, 60_000).await.unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!((c[0].lease.job_id, c[0].started), (first.id, true));
        assert_eq!((c[1].lease.job_id, c[1].started), (second.id, false));
        let j1 = s
            .get_job(first.id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(j1.status, JobStatus::Running);
        assert!(j1.started_at.is_some());
        let j2 = s
            .get_job(second.id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!((j2.status, j2.started_at), (JobStatus::Queued, None));
        assert_eq!(j2.attempt, 1, "the attempt is the lease's fence");
        // Taken: another worker does not claim it.
        assert!(s.claim("b", 10, 10, 60_000).await.unwrap().is_empty());
        // Its lease is renewed while it waits; a success before it starts is fenced out.
        assert!(s.heartbeat(&c[1].lease, 0.0, 60_000).await.unwrap().alive);
        assert_eq!(
            s.finish(&[success(&c[1].lease)], FAST).await.unwrap(),
            vec![false]
        );
        // Started: running with its started_at, and then it completes.
        assert!(s.start(&c[1].lease, 60_000).await.unwrap());
        let j2 = s
            .get_job(second.id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(j2.status, JobStatus::Running);
        assert!(j2.started_at.unwrap() >= j2.created_at);
        // A retried start (its answer lost) applies again and changes nothing.
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
        assert!(s.start(&c[1].lease, 60_000).await.unwrap(), "idempotent");
        let again = s
            .get_job(second.id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(again.started_at, j2.started_at);
        assert_eq!(
            s.finish(&[success(&c[1].lease), success(&c[0].lease)], FAST)
                .await
                .unwrap(),
            vec![true, true]
        );
        assert_eq!(s.counts().await.unwrap().reports, 2);
    }

    #[tokio::test]
    async fn a_cancelled_or_expired_prefetched_job_is_never_started_by_its_worker() {
        let (s, _d) = store().await;
        let (a, _) = s.enqueue(&job(1)).await.unwrap();
        let (b, _) = s.enqueue(&job(2)).await.unwrap();
        let (c, _) = s.enqueue(&job(3)).await.unwrap();
        let claimed = s.claim("w", 3, 0, 60_000).await.unwrap();
        assert!(claimed.iter().all(|c| !c.started));
        let lease = |id: JobId| {
            claimed
                .iter()
                .find(|c| c.lease.job_id == id)
                .unwrap()
                .lease
                .clone()
        };
        // Cancel while prefetched: cancelled at once, as any queued job; the start is fenced
        // out and so is the heartbeat.
        match s.cancel_job(a.id, crate::Scope::Yard).await.unwrap() {
            crate::CancelOutcome::Accepted(j) => assert_eq!(j.status, JobStatus::Cancelled),
            other => panic!("{other:?}"),
        }
        assert!(!s.start(&lease(a.id), 60_000).await.unwrap());
        assert!(!s.heartbeat(&lease(a.id), 0.0, 60_000).await.unwrap().alive);
        // Released at shutdown before it started: claimable again, the attempt given back.
        assert_eq!(
            s.finish(&[Outcome::Released { lease: lease(b.id) }], FAST)
                .await
                .unwrap(),
            vec![true]
        );
        let jb = s.get_job(b.id, crate::Scope::Yard).await.unwrap().unwrap();
        assert_eq!((jb.status, jb.attempt), (JobStatus::Queued, 0));
        // The worker died with c prefetched: once the lease expires, rescue gives it back
        // (attempt not spent) and the dead worker's start is fenced out.
        let again = s.claim("x", 1, 1, 60_000).await.unwrap();
        assert_eq!(again[0].lease.job_id, b.id);
        assert!(
            s.rescue_expired(FAST).await.unwrap().is_empty(),
            "not yet expired"
        );
        let short = s.claim("x", 1, 0, 0).await.unwrap();
        assert!(short.is_empty(), "c is still leased to w");
        // Expire w's lease on c through a heartbeat with a lease of 0 ms.
        assert!(s.heartbeat(&lease(c.id), 0.0, -1).await.unwrap().alive);
        let rescued = s.rescue_expired(FAST).await.unwrap();
        assert_eq!(rescued, vec![(c.id, JobStatus::Queued)]);
        let jc = s.get_job(c.id, crate::Scope::Yard).await.unwrap().unwrap();
        assert_eq!(
            (jc.status, jc.attempt, jc.started_at),
            (JobStatus::Queued, 0, None)
        );
        assert!(!s.start(&lease(c.id), 60_000).await.unwrap());
        let y = s.claim("y", 1, 1, 60_000).await.unwrap();
        assert_eq!((y[0].lease.job_id, y[0].lease.attempt), (c.id, 1));
        assert!(!s.finish(&[success(&lease(c.id))], FAST).await.unwrap()[0]);
        assert!(s.finish(&[success(&y[0].lease)], FAST).await.unwrap()[0]);
    }

    fn start(lease: &Lease, at_ms: i64) -> Start {
        Start {
            lease: lease.clone(),
            at_ms,
        }
    }

    #[tokio::test]
    async fn starts_ride_in_the_completions_batch_and_stay_fenced() {
        let (s, _d) = store().await;
        let (a, _) = s.enqueue(&job(1)).await.unwrap();
        let (b, _) = s.enqueue(&job(2)).await.unwrap();
        let (c, _) = s.enqueue(&job(3)).await.unwrap();
        // One slot: a starts with the claim, b and c are prefetched.
        let claimed = s.claim("w", 3, 1, 60_000).await.unwrap();
        let lease = |id: JobId| {
            claimed
                .iter()
                .find(|c| c.lease.job_id == id)
                .unwrap()
                .lease
                .clone()
        };
        assert!(claimed[0].started && !claimed[1].started && !claimed[2].started);
        // c is cancelled while it waits; a start of b by another worker and one of an older
        // attempt are fenced out, in the same batch as b's own start and a's completion.
        assert!(matches!(
            s.cancel_job(c.id, crate::Scope::Yard).await.unwrap(),
            crate::CancelOutcome::Accepted(_)
        ));
        let other_worker = Lease {
            worker_id: "x".into(),
            ..lease(b.id)
        };
        let older = Lease {
            attempt: 0,
            ..lease(b.id)
        };
        let at = now_ms() - 7;
        let batch = s
            .commit(
                &[
                    start(&other_worker, at),
                    start(&lease(b.id), at),
                    start(&lease(c.id), at),
                    start(&older, at),
                    start(&lease(b.id), at),
                ],
                60_000,
                &[success(&lease(a.id))],
                FAST,
            )
            .await
            .unwrap();
        assert_eq!(batch.started, vec![false, true, false, false, true]);
        assert_eq!(batch.finished, vec![true]);
        let jb = s.get_job(b.id, crate::Scope::Yard).await.unwrap().unwrap();
        assert_eq!(
            (jb.status, jb.attempt, jb.started_at),
            (JobStatus::Running, 1, Some(at))
        );
        let jc = s.get_job(c.id, crate::Scope::Yard).await.unwrap().unwrap();
        assert_eq!((jc.status, jc.started_at), (JobStatus::Cancelled, None));
        // A started job completes; the completion of a job that never started is fenced out.
        let batch = s
            .commit(
                &[],
                0,
                &[success(&lease(b.id)), success(&lease(c.id))],
                FAST,
            )
            .await
            .unwrap();
        assert_eq!(batch.finished, vec![true, false]);
        assert!(batch.started.is_empty());
        assert_eq!(s.counts().await.unwrap().reports, 2);
        // A batch of starts alone applies too (nothing to complete).
        let (d, _) = s.enqueue(&job(4)).await.unwrap();
        let pre = s.claim("w", 1, 0, 60_000).await.unwrap();
        assert_eq!((pre[0].lease.job_id, pre[0].started), (d.id, false));
        let batch = s
            .commit(&[start(&pre[0].lease, at)], 60_000, &[], FAST)
            .await
            .unwrap();
        assert_eq!(batch.started, vec![true]);
        let jd = s.get_job(d.id, crate::Scope::Yard).await.unwrap().unwrap();
        assert_eq!(jd.status, JobStatus::Running);
    }

    #[tokio::test]
    async fn a_short_job_is_started_and_completed_in_one_batch() {
        let (s, _d) = store().await;
        let (a, _) = s.enqueue(&job(1)).await.unwrap();
        let (b, _) = s.enqueue(&job(2)).await.unwrap();
        let pre = s.claim("w", 2, 0, 60_000).await.unwrap();
        assert!(pre.iter().all(|c| !c.started));
        let (la, lb) = (pre[0].lease.clone(), pre[1].lease.clone());
        assert_eq!((la.job_id, lb.job_id), (a.id, b.id));
        // b is cancelled while prefetched: its start and completion in one batch are fenced
        // out together; a's apply together (it never reads running, its start time is kept).
        assert!(matches!(
            s.cancel_job(b.id, crate::Scope::Yard).await.unwrap(),
            crate::CancelOutcome::Accepted(_)
        ));
        let at = now_ms() - 5;
        let batch = s
            .commit(
                &[start(&la, at), start(&lb, at)],
                60_000,
                &[success(&la), success(&lb)],
                FAST,
            )
            .await
            .unwrap();
        assert_eq!(batch.started, vec![true, false]);
        assert_eq!(batch.finished, vec![true, false]);
        let ja = s.get_job(a.id, crate::Scope::Yard).await.unwrap().unwrap();
        assert_eq!((ja.status, ja.started_at), (JobStatus::Succeeded, Some(at)));
        assert!(ja.finished_at.unwrap() >= at);
        assert_eq!(
            s.get_job(b.id, crate::Scope::Yard)
                .await
                .unwrap()
                .unwrap()
                .status,
            JobStatus::Cancelled
        );
        assert_eq!(s.counts().await.unwrap().reports, 1);
        // Without its start, a prefetched job's completion stays fenced out (`running` needed).
        let (c, _) = s.enqueue(&job(3)).await.unwrap();
        let pre = s.claim("w", 1, 0, 60_000).await.unwrap();
        assert_eq!(pre[0].lease.job_id, c.id);
        assert_eq!(
            s.commit(&[], 0, &[success(&pre[0].lease)], FAST)
                .await
                .unwrap()
                .finished,
            vec![false]
        );
        // A retried batch (its answer lost after the commit) applies nothing twice.
        let (d, _) = s.enqueue(&job(4)).await.unwrap();
        let pre = s.claim("v", 1, 0, 60_000).await.unwrap();
        assert_eq!(pre[0].lease.job_id, d.id);
        let once = s
            .commit(
                &[start(&pre[0].lease, at)],
                60_000,
                &[success(&pre[0].lease)],
                FAST,
            )
            .await
            .unwrap();
        assert_eq!((once.started, once.finished), (vec![true], vec![true]));
        let again = s
            .commit(
                &[start(&pre[0].lease, at)],
                60_000,
                &[success(&pre[0].lease)],
                FAST,
            )
            .await
            .unwrap();
        assert_eq!(again.finished, vec![false]);
        assert_eq!(s.counts().await.unwrap().reports, 2);
    }
}
