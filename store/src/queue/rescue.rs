//! Rescue of expired leases.

use super::{Lease, RescueSettings};
use crate::db::{now_ms, on_pool, WritePool};
use crate::error::{retry_busy, Result};
use crate::records::{JobId, JobStatus, StoreRow};
use crate::{Store, StoreError};

impl Store {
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
}
