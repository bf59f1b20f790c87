//! The job repository (API side): enqueue with idempotency and report reuse, read, list,
//! cancel, and the stored report. The worker side is [`crate::queue`].

use crate::db::now_ms;
use crate::db::on_pool;
use crate::error::{is_unique_violation, retry_busy, Result, StoreError};
use crate::records::{
    job_from_row, CancelOutcome, Enqueued, JobFilter, JobId, JobRecord, JobStatus, NewJob, Scope,
    StoreRow,
};
use crate::Store;

/// What one enqueue transaction did: `Some` job, or `None` when another transaction inserted
/// the same idempotency key first (PostgreSQL, whose transactions do not serialise as
/// SQLite's `BEGIN IMMEDIATE` does): run again, and the lookup finds that job.
type Attempt = Option<(JobRecord, Enqueued)>;

/// The answer to a request whose idempotency key names the stored job `row`: a replay of it,
/// or a conflict when the key came with a different request.
fn replay<R: StoreRow>(row: &R, request_hash: &str) -> Result<(JobRecord, Enqueued)> {
    let stored: Option<String> = row.col("request_hash")?;
    if stored.as_deref() != Some(request_hash) {
        return Err(StoreError::Conflict(
            "this Idempotency-Key was already used with a different request".into(),
        ));
    }
    Ok((job_from_row(row)?, Enqueued::Replayed))
}

impl Store {
    /// Enqueues a job, or returns the job an idempotency key already names. With
    /// `reuse_report`, a stored report of an identical input completes the job at once.
    // Long (about 140 lines) on purpose: both ways of enqueueing (PostgreSQL's one statement,
    // SQLite's transaction) and the idempotency replay sit side by side so that they visibly
    // bind the same parameters in the same order.
    pub async fn enqueue(&self, job: &NewJob) -> Result<(JobRecord, Enqueued)> {
        let input = job.input.to_string();
        // Idempotency keys are per organisation. The key column is UNIQUE on its own (SQLite
        // cannot swap that for a UNIQUE (organisation_id, idempotency_key) without rebuilding
        // `jobs`), so the stored key is qualified: `<organisation id>:<key>`. Ids have a fixed
        // length and no `:`, so two organisations' keys never collide; the key is never read
        // back, only looked up.
        let idempotency = job
            .idempotency
            .as_ref()
            .map(|(key, hash)| (format!("{}:{key}", job.organisation_id), hash.as_str()));
        let idempotency = &idempotency;
        for _ in 0..3 {
            let attempt: Attempt = on_pool!(self, writer, |pool, sql| {
                retry_busy(|| async {
                    let now = now_ms();
                    // One statement, no transaction (both backends: `job_enqueue`). The key
                    // lookup and the insert need not be atomic: the unique key turns a race
                    // into a unique violation, and the caller's next round finds the other
                    // request's job.
                    if let Some((key, request_hash)) = idempotency {
                        let existing = sqlx::query(sql.job_by_idempotency_key)
                            .bind(key)
                            .fetch_optional(pool)
                            .await?;
                        if let Some(row) = existing {
                            return replay(&row, request_hash).map(Some);
                        }
                    }
                    let row = sqlx::query(sql.job_enqueue)
                        .bind(JobId::new())
                        .bind(job.kind.as_str())
                        .bind(&input)
                        .bind(&job.input_hash)
                        .bind(job.cabin_id)
                        .bind(job.cabin_revision)
                        .bind(job.priority)
                        .bind(job.max_attempts)
                        .bind(idempotency.as_ref().map(|(k, _)| k.as_str()))
                        .bind(idempotency.as_ref().map(|(_, h)| *h))
                        .bind(now)
                        .bind(job.reuse_report)
                        .bind(job.organisation_id)
                        .fetch_one(pool)
                        .await;
                    match row {
                        Err(e) if is_unique_violation(&e) => {
                            if job.idempotency.is_some() {
                                Ok(None)
                            } else {
                                Err(StoreError::Conflict(
                                    "idempotency key already in use".into(),
                                ))
                            }
                        }
                        other => Ok(Some((job_from_row(&other?)?, Enqueued::Created))),
                    }
                })
                .await?
            });
            if let Some(done) = attempt {
                if done.1 == Enqueued::Created && done.0.status == JobStatus::Queued {
                    self.wake_workers();
                }
                return Ok(done);
            }
        }
        Err(StoreError::Conflict(
            "idempotency key already in use".into(),
        ))
    }

    /// A job, if `scope` sees it (the yard every job, a supplier its own); `None` otherwise,
    /// as for a missing one.
    pub async fn get_job(&self, id: JobId, scope: Scope) -> Result<Option<JobRecord>> {
        self.job_on(false, id, scope).await
    }

    /// A job read through the reader, or (`written`) through the writer, which on SQLite has
    /// seen every write of this process.
    async fn job_on(&self, written: bool, id: JobId, scope: Scope) -> Result<Option<JobRecord>> {
        let org = scope.org_filter();
        macro_rules! read {
            ($pool:expr, $sql:expr) => {{
                let row = retry_busy(|| async {
                    Ok(sqlx::query($sql.job_get)
                        .bind(id)
                        .bind(org)
                        .fetch_optional($pool)
                        .await?)
                })
                .await?;
                row.as_ref().map(job_from_row).transpose()
            }};
        }
        if written {
            on_pool!(self, writer, |pool, sql| read!(pool, sql))
        } else {
            on_pool!(self, reader, |pool, sql| read!(pool, sql))
        }
    }

    /// A page of the jobs `filter.scope` sees.
    pub async fn list_jobs(&self, filter: &JobFilter) -> Result<Vec<JobRecord>> {
        let org = filter.scope.org_filter();
        on_pool!(self, reader, |pool, sql| {
            let rows = retry_busy(|| async {
                Ok(sqlx::query(sql.job_list)
                    .bind(filter.status.map(|s| s.as_str()))
                    .bind(filter.kind.as_ref().map(|k| k.as_str()))
                    .bind(filter.after.as_deref())
                    .bind(filter.limit)
                    .bind(org)
                    .fetch_all(pool)
                    .await?)
            })
            .await?;
            rows.iter().map(job_from_row).collect()
        })
    }

    /// Requests cancellation: a queued job is cancelled at once, a running one at its worker's
    /// next progress check. [`StoreError::NotFound`] when `scope` does not see the job.
    pub async fn cancel_job(&self, id: JobId, scope: Scope) -> Result<CancelOutcome> {
        let org = scope.org_filter();
        let rec = on_pool!(self, writer, |pool, sql| {
            let row = retry_busy(|| async {
                Ok(sqlx::query(sql.job_cancel)
                    .bind(id)
                    .bind(now_ms())
                    .bind(org)
                    .fetch_optional(pool)
                    .await?)
            })
            .await?;
            row.as_ref().map(job_from_row).transpose()?
        });
        match rec {
            Some(rec) => {
                // A queued job is cancelled now: whoever waits for it hears so.
                self.finished.notify_waiters();
                Ok(CancelOutcome::Accepted(rec))
            }
            None => match self.job_on(true, id, scope).await? {
                Some(rec) => Ok(CancelOutcome::AlreadyFinished(rec)),
                None => Err(StoreError::NotFound),
            },
        }
    }

    /// The report JSON text of a succeeded job `scope` sees, `None` until then (and for a job
    /// it does not see).
    pub async fn get_report(&self, job_id: JobId, scope: Scope) -> Result<Option<String>> {
        let org = scope.org_filter();
        on_pool!(self, reader, |pool, sql| {
            retry_busy(|| async {
                Ok(sqlx::query_scalar(sql.report_get)
                    .bind(job_id)
                    .bind(org)
                    .fetch_optional(pool)
                    .await?)
            })
            .await
        })
    }

    /// `(input JSON text, report JSON text)` of a succeeded job `scope` sees, `None` until
    /// then (and for a job it does not see).
    pub async fn get_report_with_input(
        &self,
        job_id: JobId,
        scope: Scope,
    ) -> Result<Option<(String, String)>> {
        let org = scope.org_filter();
        on_pool!(self, reader, |pool, sql| {
            retry_busy(|| async {
                Ok(sqlx::query_as(sql.report_with_input_get)
                    .bind(job_id)
                    .bind(org)
                    .fetch_optional(pool)
                    .await?)
            })
            .await
        })
    }
}
