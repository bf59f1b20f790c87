//! Claiming jobs, starting a prefetched one, heartbeats.

use super::{Claimed, Heartbeat, Lease};
use crate::db::now_ms;
use crate::error::Result;
use crate::records::{json_column, kind_column, StoreRow};
use crate::Store;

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
}
