//! The job repository (API side): enqueue with idempotency and report reuse, read, list,
//! cancel, and the stored report. The worker side is [`crate::queue`].

use sqlx::sqlite::SqlitePool;
use sqlx::Row;

use crate::db::{begin_immediate, now_ms};
use crate::error::{is_unique_violation, retry_busy, Result, StoreError};
use crate::records::{job_from_row, CancelOutcome, Enqueued, JobFilter, JobId, JobRecord, NewJob};
use crate::Store;

impl Store {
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
            let reuse: Option<JobId> = if job.reuse_report {
                sqlx::query_scalar(include_str!("../sql/job_find_report_by_hash.sql"))
                    .bind(&job.input_hash)
                    .bind(job.kind.as_str())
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
                .bind(JobId::new())
                .bind(job.kind.as_str())
                .bind(&input)
                .bind(status)
                .bind(&job.input_hash)
                .bind(job.cabin_id)
                .bind(job.cabin_revision)
                .bind(job.priority)
                .bind(job.max_attempts)
                .bind(job.idempotency.as_ref().map(|(k, _)| k.as_str()))
                .bind(job.idempotency.as_ref().map(|(_, h)| h.as_str()))
                .bind(now)
                .bind(reuse)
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
            if let Some(src) = reuse {
                sqlx::query(include_str!("../sql/event_insert.sql"))
                    .bind(rec.id)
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

    pub async fn get_job(&self, id: JobId) -> Result<Option<JobRecord>> {
        Self::job_on(&self.reader, id).await
    }

    async fn job_on(pool: &SqlitePool, id: JobId) -> Result<Option<JobRecord>> {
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
                .bind(filter.kind.map(|k| k.as_str()))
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
    pub async fn cancel_job(&self, id: JobId) -> Result<CancelOutcome> {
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
            // Read through the writer: it has seen every write of this process.
            None => match Self::job_on(&self.writer, id).await? {
                Some(rec) => Ok(CancelOutcome::AlreadyFinished(rec)),
                None => Err(StoreError::NotFound),
            },
        }
    }

    /// The report JSON text of a succeeded job, `None` until then.
    pub async fn get_report(&self, job_id: JobId) -> Result<Option<String>> {
        let pool = &self.reader;
        retry_busy(|| async {
            Ok(sqlx::query_scalar(include_str!("../sql/report_get.sql"))
                .bind(job_id)
                .fetch_optional(pool)
                .await?)
        })
        .await
    }
}
