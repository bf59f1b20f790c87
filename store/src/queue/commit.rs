//! A batch of a worker's writes: starts of prefetched jobs and outcomes, each fenced on its
//! lease (`finish`, `commit`).

use super::{Committed, Lease, Outcome, RescueSettings, Start};
use crate::db::{now_ms, on_pool, Pools, WritePool};
use crate::error::{retry_busy, Result, StoreError};
use crate::records::JobId;
use crate::Store;

/// A prefetched job's start (queue_start.sql), fenced on its lease: true if it applied.
macro_rules! start {
    ($conn:expr, $sql:expr, $start:expr, $lease_until:expr) => {
        sqlx::query($sql.queue_start)
            .bind($start.lease.job_id)
            .bind(&$start.lease.worker_id)
            .bind($start.lease.attempt)
            .bind($start.at_ms)
            .bind($lease_until)
            .execute($conn)
            .await?
            .rows_affected()
            == 1
    };
}

/// A completion in one statement (sqlite/queue_succeed_one.sql: the report, and by its
/// trigger the job's state and event), fenced on its lease: true if it applied.
macro_rules! succeed_one {
    ($conn:expr, $statement:expr, $lease:expr, $input_hash:expr, $report:expr, $now:expr) => {
        sqlx::query($statement)
            .bind($lease.job_id)
            .bind(&$lease.worker_id)
            .bind($lease.attempt)
            .bind($now)
            .bind($input_hash)
            .bind($report)
            .fetch_optional($conn)
            .await?
            .is_some()
    };
}

impl Store {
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
        if committed.finished.iter().any(|ok| *ok) {
            self.finished.notify_waiters();
        }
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

    // Long (about 140 lines) on purpose: PostgreSQL's batch is one statement over parallel
    // arrays, and building them, sending it and mapping its rows back to each outcome and
    // start is one piece of bookkeeping whose indices must agree; split up, the halves would
    // pass those arrays and maps back and forth.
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

    /// Applies starts and outcomes in one write transaction, each fenced on its own lease
    /// (with its report and event); a batch of one single-statement write without one.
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
                // One write of one statement (a start, or a completion on SQLite) needs no
                // transaction: BEGIN and COMMIT would be two of its three round trips through
                // sqlx's SQLite thread (~75 µs each on the 2-core machine).
                match (starts, outcomes, sql.queue_succeed_one) {
                    ([st], [], _) => {
                        let ok = start!(pool, sql, st, now + start_lease_ms);
                        return Ok(Committed {
                            started: vec![ok],
                            finished: Vec::new(),
                        });
                    }
                    (
                        [],
                        [Outcome::Succeeded {
                            lease,
                            input_hash,
                            report_json,
                        }],
                        Some(one),
                    ) => {
                        let ok = succeed_one!(pool, one, lease, input_hash, report_json, now);
                        return Ok(Committed {
                            started: Vec::new(),
                            finished: vec![ok],
                        });
                    }
                    _ => {}
                }
                let mut tx = pool.begin_write().await?;
                let mut started = Vec::with_capacity(starts.len());
                for st in starts {
                    started.push(start!(&mut *tx, sql, st, now + start_lease_ms));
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
                            // PostgreSQL writes every completion with queue_succeed_many
                            // (`commit_once`), so only SQLite's completions come here.
                            let Some(one) = sql.queue_succeed_one else {
                                return Err(StoreError::Corrupt(
                                    "a PostgreSQL completion outside its batch statement".into(),
                                ));
                            };
                            succeed_one!(&mut *tx, one, l, input_hash, report_json, now)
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
}
