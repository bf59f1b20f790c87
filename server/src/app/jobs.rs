//! Jobs: references resolved in the caller's scope, validation, enqueue, reads and reports.

use analysis::spectra::sea_state_ref;

use super::*;

/// How the service enqueues (from its configuration).
#[derive(Debug, Clone, Copy)]
pub struct JobPolicy {
    pub max_attempts: i64,
    /// Complete a job at once with the stored report of an identical input.
    pub reuse_reports: bool,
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

/// Takes a stored-spec reference `{name}_id` (+ `{name}_revision`) out of a job input:
/// `None` without an id (then a revision alone is refused). The id must be a string, the
/// inline `{name}` absent, the revision an integer ≥ 1; each error names its field.
pub(super) fn take_reference(
    input: &mut serde_json::Map<String, serde_json::Value>,
    name: &str,
) -> AppResult<Option<(String, Option<i64>)>> {
    let (id_key, rev_key) = (format!("{name}_id"), format!("{name}_revision"));
    let Some(id) = input.remove(&id_key) else {
        if input.contains_key(&rev_key) {
            return Err(invalid(
                &format!("/input/{rev_key}"),
                format!("{rev_key} needs {id_key}"),
            ));
        }
        return Ok(None);
    };
    let Some(id) = id.as_str().map(str::to_string) else {
        return Err(invalid(
            &format!("/input/{id_key}"),
            format!("must be a string (the id of a stored {name})"),
        ));
    };
    if input.contains_key(name) {
        return Err(invalid(
            &format!("/input/{name}"),
            format!("give either `{name}` or `{id_key}`, not both"),
        ));
    }
    let rev = match input.remove(&rev_key) {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => match v.as_i64() {
            Some(n) if n >= 1 => Some(n),
            _ => {
                return Err(invalid(
                    &format!("/input/{rev_key}"),
                    "must be an integer ≥ 1",
                ))
            }
        },
    };
    Ok(Some((id, rev)))
}

/// Replaces `cabin_id` (+ `cabin_revision`) by the stored spec; returns the reference used,
/// so the job records which revision it ran on while the worker sees only the inline input.
pub(super) async fn resolve_cabin(
    store: &Store,
    scope: Scope,
    input: &mut serde_json::Map<String, serde_json::Value>,
) -> AppResult<Option<(SpecId, i64)>> {
    let Some((id, rev)) = take_reference(input, "cabin")? else {
        return Ok(None);
    };
    // A missing reference is a broken input field (422), not a missing resource (404).
    let no_cabin = || invalid("/input/cabin_id", format!("no cabin with id `{id}`"));
    let sid = SpecId::parse(&id).ok_or_else(no_cabin)?;
    let rec = match store.get_spec(Collection::Cabin, sid, rev, scope).await? {
        Some(r) => r,
        None => {
            return Err(match rev {
                Some(n)
                    if store
                        .get_spec(Collection::Cabin, sid, None, scope)
                        .await?
                        .is_some() =>
                {
                    invalid(
                        "/input/cabin_revision",
                        format!("cabin `{id}` has no revision {n}"),
                    )
                }
                _ => no_cabin(),
            })
        }
    };
    if rec.archived_at.is_some() {
        return Err(invalid(
            "/input/cabin_id",
            format!("cabin `{id}` is archived"),
        ));
    }
    input.insert("cabin".into(), rec.body);
    Ok(Some((rec.id, rec.revision)))
}

/// Replaces `vessel_id` (+ `vessel_revision`) by the stored vessel, read in the caller's
/// `scope`.
pub(super) async fn resolve_vessel(
    store: &Store,
    scope: Scope,
    input: &mut serde_json::Map<String, serde_json::Value>,
) -> AppResult<()> {
    if let Some((id, rev)) = take_reference(input, "vessel")? {
        let rec = match get_spec(store, scope, Collection::Vessel, &id, rev).await {
            Ok(r) => r,
            Err(AppError::NotFound(m)) => return Err(invalid("/input/vessel_id", m)),
            Err(e) => return Err(e),
        };
        input.insert("vessel".into(), rec.body);
    }
    Ok(())
}

/// Replaces the input's `spectrum_ids` and the (resolved) vessel's `spectrum_ids` by their
/// stored bodies at their latest revisions (a vessel response with its pinned sea state
/// inline), appended to `spectra`, so the worker sees only inline input.
///
/// The input's own `spectrum_ids` are read in the caller's `scope`; the spectra a visible
/// vessel names come with it (sharing a vessel shares its excitation).
pub(super) async fn resolve_spectra(
    store: &Store,
    scope: Scope,
    input: &mut serde_json::Map<String, serde_json::Value>,
) -> AppResult<()> {
    // (pointer, id, the scope it is read in)
    let mut ids: Vec<(String, String, Scope)> = Vec::new();
    if let Some(v) = input.remove("spectrum_ids") {
        let Some(list) = v.as_array() else {
            return Err(invalid(
                "/input/spectrum_ids",
                "must be an array of spectrum ids",
            ));
        };
        for (i, x) in list.iter().enumerate() {
            let Some(x) = x.as_str() else {
                return Err(invalid(
                    &format!("/input/spectrum_ids/{i}"),
                    "must be a string",
                ));
            };
            ids.push((format!("/input/spectrum_ids/{i}"), x.to_string(), scope));
        }
    }
    if let Some(list) = input
        .get("vessel")
        .and_then(|v| v.get("spectrum_ids"))
        .and_then(|v| v.as_array())
    {
        for (i, x) in list.iter().enumerate() {
            ids.push((
                format!("/input/vessel/spectrum_ids/{i}"),
                x.as_str().unwrap_or_default().to_string(),
                Scope::Yard,
            ));
        }
    }
    if ids.is_empty() {
        return Ok(());
    }
    let mut spectra = match input.remove("spectra") {
        None => Vec::new(),
        Some(serde_json::Value::Array(a)) => a,
        Some(_) => return Err(invalid("/input/spectra", "must be an array")),
    };
    for (pointer, id, scope) in ids {
        let rec = match get_spec(store, scope, Collection::Spectrum, &id, None).await {
            Ok(r) => r,
            Err(AppError::NotFound(m)) => return Err(invalid(&pointer, m)),
            Err(e) => return Err(e),
        };
        let mut body = rec.body;
        if let Some(r) = sea_state_ref(&body).map_err(|e| AppError::Conflict(e.to_string()))? {
            let (sea, _) = resolve_sea_state(store, &r.id, r.revision).await?;
            if let Some(o) = body.as_object_mut() {
                o.remove("sea_state_id");
                o.remove("sea_state_revision");
                o.insert("sea_state".into(), sea);
            }
        }
        spectra.push(serde_json::json!({"id": rec.id.to_string(), "revision": rec.revision, "spectrum": body}));
    }
    input.insert("spectra".into(), serde_json::Value::Array(spectra));
    Ok(())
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
    let priority = req.priority.unwrap_or(0);
    // The request as sent (a cabin reference, not its resolution) is what a key replays.
    let request_hash = analysis::report::input_hash(
        kind.as_str(),
        &serde_json::json!({"input": input, "priority": priority}),
    );
    // Each stored thing the kind may reference; a vessel before the spectra it names.
    let mut cabin = None;
    let order = [Reference::Cabin, Reference::Vessel, Reference::Spectra];
    for r in order.iter().filter(|r| kind.references().contains(r)) {
        match r {
            Reference::Cabin => cabin = resolve_cabin(store, who.scope(), &mut input).await?,
            Reference::Vessel => resolve_vessel(store, who.scope(), &mut input).await?,
            Reference::Spectra => resolve_spectra(store, who.scope(), &mut input).await?,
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

/// The report JSON text of a succeeded job; until then "not ready" with the job's status (an
/// unknown id is not found).
pub async fn get_report(store: &Store, scope: Scope, id: &str) -> AppResult<String> {
    let jid = job_id(id)?;
    if let Some(body) = store.get_report(jid, scope).await? {
        return Ok(body);
    }
    Err(no_report(store, scope, jid, id).await)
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
/// text as stored). The same not-found answers as [`get_report`].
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
