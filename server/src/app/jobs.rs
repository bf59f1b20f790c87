//! Jobs: references resolved in the caller's scope (`references.rs`), validation, enqueue,
//! reads and reports.

use super::*;

/// How the service enqueues (from its configuration).
#[derive(Debug, Clone, Copy)]
pub struct JobPolicy {
    pub max_attempts: i64,
    /// Complete a job at once with the stored report of an identical input.
    pub reuse_reports: bool,
    /// The most urgent priority a supplier may ask for (and its default).
    pub supplier_min_priority: i64,
}

/// The range of `priority` (lower runs first), for every role.
pub const PRIORITY_MIN: i64 = -1000;
pub const PRIORITY_MAX: i64 = 1000;

/// The job's priority: within the range, and for a supplier no more urgent than its cap —
/// the order of the queue is the yard's to set.
fn priority(who: &Author, policy: JobPolicy, asked: Option<i64>) -> AppResult<i64> {
    let supplier = who.role == store::Role::Supplier;
    let floor = if supplier {
        policy.supplier_min_priority
    } else {
        PRIORITY_MIN
    };
    let p = asked.unwrap_or(if supplier { floor.max(0) } else { 0 });
    if !(PRIORITY_MIN..=PRIORITY_MAX).contains(&p) {
        return Err(invalid(
            "/priority",
            format!("must be within {PRIORITY_MIN} … {PRIORITY_MAX} (lower runs first); got {p}"),
        ));
    }
    if p < floor {
        return Err(invalid(
            "/priority",
            format!("a supplier's job may not be more urgent than priority {floor} (lower runs first; the yard sets the order of the queue); got {p}"),
        ));
    }
    Ok(p)
}

/// A submitted job and whether it was new or found by its idempotency key.
#[derive(Debug, Clone)]
pub struct Submitted {
    pub job: JobRecord,
    pub replayed: bool,
}

impl Submitted {
    /// True when a worker has something new to do (not replayed, not completed by reuse).
    pub fn wants_worker(&self) -> bool {
        !self.replayed && self.job.status == store::JobStatus::Queued
    }
}

/// Points the analysis crate's pointers (relative to the input) into the request body.
pub(super) fn prefix_input(e: analysis::InputError) -> analysis::InputError {
    analysis::InputError {
        errors: e
            .errors
            .into_iter()
            .map(|mut f| {
                f.pointer = format!("/input{}", f.pointer);
                f
            })
            .collect(),
    }
}

/// Validates and enqueues a job. A bad request or input is an [`AppError::Invalid`] and
/// leaves no row. With an idempotency key the same request again returns the first job; the
/// same key with a different request is a conflict.
pub async fn submit_job(
    store: &Store,
    who: &Author,
    policy: JobPolicy,
    req: JobRequest,
    idempotency_key: Option<String>,
) -> AppResult<Submitted> {
    let kind = Kind::parse(&req.kind)?;
    let serde_json::Value::Object(mut input) = req.input else {
        return Err(invalid("/input", "must be an object"));
    };
    let priority = priority(who, policy, req.priority)?;
    // The request as sent (a cabin reference, not its resolution) is what a key replays.
    let request_hash = analysis::report::input_hash(
        kind.as_str(),
        &serde_json::json!({"input": input, "priority": priority}),
    );
    // Each stored thing the kind may reference; a vessel before the spectra it names.
    // Every reference goes through one resolver in the caller's scope (`references.rs`).
    let caller = Resolver::new(store, who.scope());
    let (mut cabin, mut vessel) = (None, caller);
    let order = [Reference::Cabin, Reference::Vessel, Reference::Spectra];
    for r in order.iter().filter(|r| kind.references().contains(r)) {
        match r {
            Reference::Cabin => cabin = resolve_cabin(caller, &mut input).await?,
            Reference::Vessel => vessel = resolve_vessel(caller, &mut input).await?,
            Reference::Spectra => resolve_spectra(caller, vessel, &mut input).await?,
        }
    }
    let input = serde_json::Value::Object(input);
    analysis::validate(kind, &input).map_err(prefix_input)?;
    let input_hash = analysis::report::input_hash(kind.as_str(), &input);
    let job = NewJob {
        kind: kind.as_str().into(),
        input,
        input_hash,
        cabin_id: cabin.map(|c| c.0),
        cabin_revision: cabin.map(|c| c.1),
        priority,
        max_attempts: policy.max_attempts,
        idempotency: idempotency_key.map(|k| (k, request_hash)),
        reuse_report: policy.reuse_reports,
        organisation_id: who.organisation_id,
    };
    let (job, how) = store.enqueue(&job).await?;
    Ok(Submitted {
        job,
        replayed: how == Enqueued::Replayed,
    })
}

pub(super) fn job_not_found(id: &str) -> AppError {
    AppError::NotFound(format!("no job with id `{id}`"))
}

/// A job id as a client wrote it; one the store cannot have made names no job.
pub(super) fn job_id(id: &str) -> AppResult<JobId> {
    JobId::parse(id).ok_or_else(|| job_not_found(id))
}

pub async fn get_job(store: &Store, scope: Scope, id: &str) -> AppResult<JobRecord> {
    store
        .get_job(job_id(id)?, scope)
        .await?
        .ok_or_else(|| job_not_found(id))
}

/// One page of jobs and the cursor of the next (None on the last page).
pub async fn list_jobs(
    store: &Store,
    scope: Scope,
    status: Option<store::JobStatus>,
    kind: Option<Kind>,
    cursor: Option<String>,
    limit: i64,
) -> AppResult<(Vec<JobRecord>, Option<String>)> {
    let items = store
        .list_jobs(&JobFilter {
            status,
            kind: kind.map(|k| k.as_str().into()),
            after: cursor,
            limit: limit + 1,
            scope,
        })
        .await?;
    Ok(page(items, limit, |j| j.id.to_string()))
}

/// Cancels a job. Cancelling a cancelled job answers it again; a succeeded or failed job is a
/// conflict.
pub async fn cancel_job(store: &Store, scope: Scope, id: &str) -> AppResult<JobRecord> {
    match store.cancel_job(job_id(id)?, scope).await {
        Ok(CancelOutcome::Accepted(j)) => Ok(j),
        Ok(CancelOutcome::AlreadyFinished(j)) if j.status == store::JobStatus::Cancelled => Ok(j),
        Ok(CancelOutcome::AlreadyFinished(j)) => Err(AppError::Conflict(format!(
            "job `{id}` already {}; it cannot be cancelled",
            j.status.as_str()
        ))),
        Err(StoreError::NotFound) => Err(job_not_found(id)),
        Err(e) => Err(e.into()),
    }
}

/// How often a waiting report request re-reads its job besides being woken: jobs finished
/// by worker processes (not this process's pool) are heard of only this way.
pub const REPORT_WAIT_RECHECK: std::time::Duration = std::time::Duration::from_millis(100);

/// The report JSON text of a succeeded job; until then "not ready" with the job's status (an
/// unknown id is not found). While the job is still queued or running, waits up to `wait` for
/// it to finish: woken as this process's pool commits a job (or a cancel), and re-reading every
/// [`REPORT_WAIT_RECHECK`] for jobs other processes run. Past `wait`, once the job is final
/// without a report, or once `stopping` turns true, the same answer as without waiting.
pub async fn get_report_waiting(
    store: &Store,
    scope: Scope,
    id: &str,
    wait: std::time::Duration,
    mut stopping: tokio::sync::watch::Receiver<bool>,
) -> AppResult<String> {
    let jid = job_id(id)?;
    let deadline = tokio::time::Instant::now() + wait;
    let mut reread = false;
    loop {
        // Listening before reading, so a commit between the read and the wait still wakes.
        let finished = store.finished_jobs().notified();
        tokio::pin!(finished);
        finished.as_mut().enable();
        if let Some(body) = store.get_report(jid, scope).await? {
            return Ok(body);
        }
        let why = no_report(store, scope, jid, id).await;
        // Succeeded between the two reads: its report is there now (read once more).
        if !reread
            && matches!(
                why,
                AppError::ReportNotReady {
                    status: store::JobStatus::Succeeded,
                    ..
                }
            )
        {
            reread = true;
            continue;
        }
        let pending = matches!(
            why,
            AppError::ReportNotReady {
                status: store::JobStatus::Queued | store::JobStatus::Running,
                ..
            }
        );
        let now = tokio::time::Instant::now();
        if !pending || now >= deadline || *stopping.borrow() {
            return Err(why);
        }
        let until = deadline.min(now + REPORT_WAIT_RECHECK);
        tokio::select! {
            _ = &mut finished => {}
            _ = tokio::time::sleep_until(until) => {}
            // Stopping, or no one left to say so (the server is gone): answer now.
            _ = stopping.changed() => return Err(why),
        }
    }
}

/// Why a job has no report: it does not exist (404), or it has not succeeded yet (409
/// `report-not-ready`, with its status).
pub(super) async fn no_report(store: &Store, scope: Scope, jid: JobId, id: &str) -> AppError {
    match store.get_job(jid, scope).await {
        Err(e) => e.into(),
        Ok(None) => job_not_found(id),
        Ok(Some(j)) => AppError::ReportNotReady {
            detail: format!("job `{id}` has no report: it is {}", j.status.as_str()),
            status: j.status,
        },
    }
}

/// What the printable report needs: the job, its resolved input and its report (both JSON
/// text as stored). The same not-found answers as [`get_report_waiting`].
pub async fn get_report_with_input(
    store: &Store,
    scope: Scope,
    id: &str,
) -> AppResult<(JobRecord, String, String)> {
    let jid = job_id(id)?;
    let Some((input, body)) = store.get_report_with_input(jid, scope).await? else {
        return Err(no_report(store, scope, jid, id).await);
    };
    // A succeeded job is terminal: the row read now is the one the report belongs to.
    let job = store
        .get_job(jid, scope)
        .await?
        .ok_or_else(|| job_not_found(id))?;
    Ok((job, input, body))
}
