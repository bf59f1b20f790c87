//! The application layer: what a request means, apart from HTTP. Resolving spec references,
//! validating with the analysis crate before anything is written, idempotency and report
//! reuse, and the domain answers (not found, conflict) as [`AppError`]. Handlers in
//! [`crate::api`] only extract, call one function here and map the result to a response.

use analysis::{Kind, Reference};
use store::{
    CancelOutcome, Collection, Enqueued, JobFilter, JobId, JobRecord, NewJob, OrgId,
    OrganisationRecord, RevisionRecord, Scope, ShareRefused, SpecId, SpecRecord, Store, StoreError,
};

use std::sync::Arc;

use crate::auth::Principal;
use crate::spectrum_cache::SpectrumCache;
use crate::views::JobRequest;

/// Failures of an application operation; [`crate::error::ApiError`] maps them to statuses.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The request or its input broke a rule (the pointers name the fields).
    #[error(transparent)]
    Invalid(#[from] analysis::InputError),
    #[error("{0}")]
    NotFound(String),
    /// A state rule refuses the operation (archived spec, finished job, reused key).
    #[error("{0}")]
    Conflict(String),
    /// The job exists but has no report (it has not succeeded, or not yet).
    #[error("{detail}")]
    ReportNotReady {
        detail: String,
        status: store::JobStatus,
    },
    /// The database failed: not the client's business.
    #[error(transparent)]
    Store(StoreError),
}

impl From<StoreError> for AppError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::NotFound => AppError::NotFound("not found".into()),
            StoreError::Conflict(m) => AppError::Conflict(m),
            StoreError::Invalid(m) => AppError::Invalid(analysis::InputError::new("", m)),
            other => AppError::Store(other),
        }
    }
}

pub type AppResult<T> = Result<T, AppError>;

fn invalid(pointer: &str, detail: impl Into<String>) -> AppError {
    AppError::Invalid(analysis::InputError::new(pointer, detail))
}

// ---- specs ------------------------------------------------------------------------------------

fn spec_not_found(collection: Collection, id: &str) -> AppError {
    AppError::NotFound(format!("no {} with id `{id}`", collection.as_str()))
}

/// A spec id as a client wrote it; one the store cannot have made names no spec.
fn spec_id(collection: Collection, id: &str) -> AppResult<SpecId> {
    SpecId::parse(id).ok_or_else(|| spec_not_found(collection, id))
}

/// The full validation of a spec body (every broken rule, by pointer): nothing invalid is stored.
fn validate_spec(collection: Collection, body: &serde_json::Value) -> AppResult<()> {
    match collection {
        Collection::Cabin => analysis::cabin::Cabin::from_json(body, "").map(|_| ())?,
        Collection::Vessel => analysis::vessel::Vessel::from_json(body, "").map(|_| ())?,
        // Provenance and kind together; a `sea_state_id` must have been resolved first
        // ([`create_spectrum`]), so one left here is refused at its pointer.
        Collection::Spectrum => analysis::spectra::SpectrumEntry::from_json(body).map(|_| ())?,
    }
    Ok(())
}

/// Stores a new, validated spec at revision 1.
/// The caller's organisation owns it; a supplier's cabin is seen by its organisation and the
/// yard only.
pub async fn create_spec(
    store: &Store,
    who: &Principal,
    collection: Collection,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    validate_spec(collection, &body)?;
    check_vessel_references(store, collection, &body).await?;
    Ok(store
        .create_spec(collection, &body, who.organisation_id, &who.author())
        .await?)
}

/// A spec at `revision` (None = latest); the error tells a missing spec from a missing revision.
/// A spec outside `scope` is not found, exactly as one that does not exist.
pub async fn get_spec(
    store: &Store,
    scope: Scope,
    collection: Collection,
    id: &str,
    revision: Option<i64>,
) -> AppResult<SpecRecord> {
    let sid = spec_id(collection, id)?;
    match store.get_spec(collection, sid, revision, scope).await? {
        Some(r) => Ok(r),
        None => match revision {
            Some(n)
                if store
                    .get_spec(collection, sid, None, scope)
                    .await?
                    .is_some() =>
            {
                Err(AppError::NotFound(format!(
                    "{} `{id}` has no revision {n}",
                    collection.as_str()
                )))
            }
            _ => Err(spec_not_found(collection, id)),
        },
    }
}

/// One page of specs and the cursor of the next (None on the last page).
pub async fn list_specs(
    store: &Store,
    scope: Scope,
    collection: Collection,
    cursor: Option<&str>,
    limit: i64,
    include_archived: bool,
) -> AppResult<(Vec<SpecRecord>, Option<String>)> {
    let items = store
        .list_specs(collection, cursor, limit + 1, include_archived, scope)
        .await?;
    Ok(page(items, limit, |r| r.id.to_string()))
}

/// Adds a validated revision.
/// Only its owner's organisation (or the yard) may revise a spec; to anyone else it is not
/// found.
pub async fn revise_spec(
    store: &Store,
    who: &Principal,
    collection: Collection,
    id: &str,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    validate_spec(collection, &body)?;
    check_vessel_references(store, collection, &body).await?;
    match store
        .revise_spec(
            collection,
            spec_id(collection, id)?,
            &body,
            who.scope(),
            &who.author(),
        )
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(collection, id)),
        other => Ok(other?),
    }
}

/// Archives a spec (idempotent).
pub async fn archive_spec(
    store: &Store,
    scope: Scope,
    collection: Collection,
    id: &str,
) -> AppResult<()> {
    match store
        .archive_spec(collection, spec_id(collection, id)?, scope)
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(collection, id)),
        other => Ok(other?),
    }
}

/// Every revision of a spec, oldest first, each with who made it.
pub async fn list_revisions(
    store: &Store,
    scope: Scope,
    collection: Collection,
    id: &str,
) -> AppResult<Vec<RevisionRecord>> {
    store
        .list_revisions(collection, spec_id(collection, id)?, scope)
        .await?
        .ok_or_else(|| spec_not_found(collection, id))
}

/// Shares a vessel or spectrum with a supplier organisation (`shared`), or withdraws the share;
/// idempotent both ways. The store checks the organisation and the spec in the write's
/// transaction; an id that names neither is a 404, the yard a 422.
pub async fn set_share(
    store: &Store,
    collection: Collection,
    id: &str,
    organisation_id: &str,
    shared: bool,
) -> AppResult<()> {
    let no_org = || AppError::NotFound(format!("no organisation with id `{organisation_id}`"));
    let sid = spec_id(collection, id)?;
    let org = OrgId::parse(organisation_id).ok_or_else(no_org)?;
    match store.set_share(collection, sid, org, shared).await? {
        Ok(()) => Ok(()),
        Err(ShareRefused::NoOrganisation) => Err(no_org()),
        Err(ShareRefused::Yard) => Err(invalid(
            "/organisation_id",
            "the yard sees every spec already; share with a supplier organisation",
        )),
        Err(ShareRefused::NoSpec) => Err(spec_not_found(collection, id)),
    }
}

/// The organisations a vessel or spectrum is shared with.
pub async fn list_shares(
    store: &Store,
    collection: Collection,
    id: &str,
) -> AppResult<Vec<OrganisationRecord>> {
    store
        .list_shares(collection, spec_id(collection, id)?)
        .await?
        .ok_or_else(|| spec_not_found(collection, id))
}

/// Cuts a `limit + 1` fetch to `limit` and names the cursor of the next page.
fn page<T>(
    mut items: Vec<T>,
    limit: i64,
    cursor: impl Fn(&T) -> String,
) -> (Vec<T>, Option<String>) {
    let next = if items.len() as i64 > limit {
        items.truncate(limit as usize);
        items.last().map(cursor)
    } else {
        None
    };
    (items, next)
}

// ---- jobs -------------------------------------------------------------------------------------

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
fn prefix_input(e: analysis::InputError) -> analysis::InputError {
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
fn take_reference(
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
async fn resolve_cabin(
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
async fn resolve_vessel(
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
async fn resolve_spectra(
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
    who: &Principal,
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

fn job_not_found(id: &str) -> AppError {
    AppError::NotFound(format!("no job with id `{id}`"))
}

/// A job id as a client wrote it; one the store cannot have made names no job.
fn job_id(id: &str) -> AppResult<JobId> {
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
async fn no_report(store: &Store, scope: Scope, jid: JobId, id: &str) -> AppError {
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

// ---- spectra ----------------------------------------------------------------------------------

use analysis::spectra::{
    kind_fields, sea_state_ref, Moments, Quantity, SampleError, SampledSpectrum, Spectrum,
    SpectrumEntry,
};

/// Resolves the stored sea state a vessel response names: `(its kind fields, the revision
/// used)`. Every failure is the referring field's (422), not a missing resource (404).
async fn resolve_sea_state(
    store: &Store,
    id: &str,
    revision: Option<i64>,
) -> AppResult<(serde_json::Value, i64)> {
    let missing = || {
        invalid(
            "/sea_state_id",
            format!("no sea-state spectrum with id `{id}`"),
        )
    };
    let sid = SpecId::parse(id).ok_or_else(missing)?;
    // The sea state behind a spectrum the caller may read comes with it.
    let rec = match store
        .get_spec(Collection::Spectrum, sid, revision, Scope::Yard)
        .await?
    {
        Some(r) => r,
        None => {
            return Err(match revision {
                Some(n)
                    if store
                        .get_spec(Collection::Spectrum, sid, None, Scope::Yard)
                        .await?
                        .is_some() =>
                {
                    invalid(
                        "/sea_state_revision",
                        format!("spectrum `{id}` has no revision {n}"),
                    )
                }
                _ => missing(),
            })
        }
    };
    let kind = rec.body.get("kind").and_then(|k| k.as_str()).unwrap_or("");
    if !matches!(kind, "jonswap" | "pierson_moskowitz") {
        return Err(invalid(
            "/sea_state_id",
            format!("spectrum `{id}` is a `{kind}` spectrum, not a sea state (jonswap or pierson_moskowitz)"),
        ));
    }
    Ok((kind_fields(&rec.body), rec.revision))
}

/// Checks a spectrum body against the store and returns what is stored: `vessel_id` must
/// name a stored vessel, a `sea_state_id` a stored sea state, whose revision is pinned into
/// the body so that the spectrum means the same thing when a later revision of the sea state
/// appears. The whole body is then validated; nothing is written here.
async fn prepare_spectrum(
    store: &Store,
    mut body: serde_json::Value,
) -> AppResult<serde_json::Value> {
    let mut errs = analysis::error::Errors::default();
    if let Some(v) = body.get("vessel_id").and_then(|v| v.as_str()) {
        let found = match SpecId::parse(v) {
            Some(sid) => store
                .get_spec(Collection::Vessel, sid, None, Scope::Yard)
                .await?
                .is_some(),
            None => false,
        };
        errs.rule("/vessel_id", found, format!("no vessel with id `{v}`"));
    }
    let mut resolved = None;
    let mut reference_failed = false;
    match sea_state_ref(&body) {
        Err(e) => {
            reference_failed = true;
            errs.0.extend(e.errors)
        }
        Ok(None) => {}
        Ok(Some(r)) => match resolve_sea_state(store, &r.id, r.revision).await {
            Ok((sea, rev)) => {
                body["sea_state_revision"] = rev.into();
                resolved = Some(sea);
            }
            Err(AppError::Invalid(e)) => {
                reference_failed = true;
                errs.0.extend(e.errors)
            }
            Err(other) => return Err(other),
        },
    }
    let parsed = SpectrumEntry::from_json_resolved(&body, resolved.as_ref());
    if let Err(e) = parsed {
        // A failed reference is reported once; the entry would repeat it as unresolved.
        let named: Vec<String> = errs.0.iter().map(|f| f.pointer.clone()).collect();
        errs.0.extend(e.errors.into_iter().filter(|f| {
            !(reference_failed
                && matches!(f.pointer.as_str(), "/sea_state_id" | "/sea_state_revision")
                || named.contains(&f.pointer) && f.pointer.starts_with("/sea_state"))
        }));
    }
    errs.into_result()?;
    Ok(body)
}

/// Stores a new spectrum at revision 1 (see [`prepare_spectrum`] for what is checked).
pub async fn create_spectrum(
    store: &Store,
    who: &Principal,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    let body = prepare_spectrum(store, body).await?;
    Ok(store
        .create_spec(
            Collection::Spectrum,
            &body,
            who.organisation_id,
            &who.author(),
        )
        .await?)
}

/// Adds a validated revision to a spectrum.
pub async fn revise_spectrum(
    store: &Store,
    who: &Principal,
    cache: &SpectrumCache,
    id: &str,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    let body = prepare_spectrum(store, body).await?;
    match store
        .revise_spec(
            Collection::Spectrum,
            spec_id(Collection::Spectrum, id)?,
            &body,
            who.scope(),
            &who.author(),
        )
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(Collection::Spectrum, id)),
        Err(e) => Err(e.into()),
        Ok(rec) => {
            // Samples through this process see the new revision at once.
            cache.put_latest(&rec.id.to_string(), rec.revision);
            Ok(rec)
        }
    }
}

/// A stored spectrum at `revision` (None = latest), parsed, with its sea state resolved at
/// the pinned revision, and the revision it is. The latest revision comes from `cache`
/// without a database read while it is fresh (see [`SpectrumCache`]).
///
/// The cache serves the yard; a supplier's read goes to the store, which alone knows what is
/// shared with it (the parsed spectrum is still shared through the cache).
pub async fn load_spectrum(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
) -> AppResult<(i64, Arc<Spectrum>)> {
    // Keyed by the canonical id, so every spelling of one id shares its entries.
    let key = spec_id(Collection::Spectrum, id)?.to_string();
    let hit = match (scope, revision) {
        (Scope::Supplier(_), _) => None,
        (Scope::Yard, None) => cache.latest_parsed(&key),
        (Scope::Yard, Some(n)) => cache.parsed(&key, n).map(|s| (n, s)),
    };
    if let Some(hit) = hit {
        return Ok(hit);
    }
    let (rec, s) = load_spectrum_record(store, scope, cache, id, revision).await?;
    Ok((rec.revision, s))
}

/// [`load_spectrum`] with the stored record it was parsed from (one read for both). Stored
/// bodies were validated when written, so a failure to parse means the database was edited
/// behind the service's back: a server error, not the client's.
async fn load_spectrum_record(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
) -> AppResult<(SpecRecord, Arc<Spectrum>)> {
    let rec = get_spec(store, scope, Collection::Spectrum, id, revision).await?;
    let key = rec.id.to_string();
    cache.put_latest(&key, rec.latest_revision);
    if let Some(s) = cache.parsed(&key, rec.revision) {
        return Ok((rec, s));
    }
    let corrupt = |e: String| {
        AppError::Store(StoreError::Conflict(format!(
            "stored spectrum `{id}` revision {} no longer parses: {e}",
            rec.revision
        )))
    };
    let resolved = match sea_state_ref(&rec.body).map_err(|e| corrupt(e.to_string()))? {
        None => None,
        Some(r) => Some(
            resolve_sea_state(store, &r.id, r.revision)
                .await
                .map_err(|e| corrupt(e.to_string()))?
                .0,
        ),
    };
    let s = SpectrumEntry::from_json_resolved(&rec.body, resolved.as_ref())
        .map(|e| Arc::new(e.spectrum))
        .map_err(|e| corrupt(e.to_string()))?;
    cache.put_parsed(&key, rec.revision, s.clone());
    Ok((rec, s))
}

/// A sample or statistics request's parameter that the spectrum cannot honour, named.
fn sample_error(e: SampleError) -> AppError {
    match e {
        SampleError::DofRequired => invalid("/query/dof", e.to_string()),
        SampleError::Convert(_) | SampleError::RotationQuantity(_) => {
            invalid("/query/quantity", e.to_string())
        }
    }
}

fn check_dof(spectrum: &Spectrum, dof: Option<usize>) -> AppResult<()> {
    if dof.is_some() && !matches!(spectrum, Spectrum::VesselResponse { .. }) {
        return Err(invalid(
            "/query/dof",
            "only a vessel_response spectrum has DOFs; leave `dof` out",
        ));
    }
    Ok(())
}

/// What a samples or statistics request measures: the quantity (None = the spectrum's own)
/// and, for a vessel response, the DOF.
pub type Measure = (Option<Quantity>, Option<usize>);

/// Samples a stored spectrum on `frequency_hz` (a validated grid).
pub async fn sample_spectrum(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
    frequency_hz: &[f64],
    (quantity, dof): Measure,
) -> AppResult<(i64, SampledSpectrum)> {
    let (rev, s) = load_spectrum(store, scope, cache, id, revision).await?;
    check_dof(&s, dof)?;
    Ok((
        rev,
        s.samples(frequency_hz, quantity, dof)
            .map_err(sample_error)?,
    ))
}

/// Samples a sea state or vessel response is integrated with (linear spacing): 20,000 over
/// the default 0–2 Hz resolve a JONSWAP peak of σ = 0.07 at Tp = 20 s with 50 samples.
pub const STATISTICS_POINTS: usize = 20_000;

/// The band statistics are taken over when the request names none: 0–2 Hz for a sea state
/// (above 2 Hz the f⁻⁵ tail of a 4 s sea holds < 10⁻⁴ of m0), the RAO table's range for a
/// vessel response (outside it the response is not defined), a measured spectrum's own range.
pub fn default_band(s: &Spectrum) -> (f64, f64) {
    match s {
        Spectrum::Sea(_) => (0.0, 2.0),
        Spectrum::VesselResponse { rao, .. } => {
            let f = rao.frequencies_hz();
            (
                f.first().copied().unwrap_or(0.0),
                f.last().copied().unwrap_or(2.0),
            )
        }
        Spectrum::Measured(m) => (
            m.frequency_hz.first().copied().unwrap_or(0.0),
            m.frequency_hz.last().copied().unwrap_or(0.0),
        ),
    }
}

/// Spectral statistics of a stored spectrum: the moments over the band, the band used, the
/// unit of the PSD integrated and the number of samples.
pub struct SpectrumStats {
    pub moments: Moments,
    pub quantity: Quantity,
    pub unit: String,
    pub points: usize,
}

/// Moments of a stored spectrum over `[min_hz, max_hz]` (each defaulting to
/// [`default_band`]); a band that is empty or reversed is a 422 naming `max_hz`.
pub async fn spectrum_statistics(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
    band: (Option<f64>, Option<f64>),
    (quantity, dof): Measure,
) -> AppResult<SpectrumStats> {
    let (_, s) = load_spectrum(store, scope, cache, id, revision).await?;
    check_dof(&s, dof)?;
    let (lo, hi) = default_band(&s);
    let (min_hz, max_hz) = (band.0.unwrap_or(lo), band.1.unwrap_or(hi));
    if max_hz <= min_hz {
        return Err(invalid(
            if band.1.is_some() {
                "/query/max_hz"
            } else {
                "/query/min_hz"
            },
            format!("the band must have max_hz > min_hz (is {min_hz}–{max_hz} Hz)"),
        ));
    }
    let moments = s
        .statistics(min_hz, max_hz, quantity, dof, STATISTICS_POINTS)
        .map_err(sample_error)?;
    let probe = s
        .samples(&[min_hz.max(1e-3)], quantity, dof)
        .map_err(sample_error)?;
    let points = match s.as_ref() {
        Spectrum::Measured(m) => m
            .frequency_hz
            .iter()
            .filter(|f| (min_hz..=max_hz).contains(*f))
            .count(),
        _ => STATISTICS_POINTS,
    };
    Ok(SpectrumStats {
        moments,
        quantity: probe.quantity,
        unit: probe.unit,
        points,
    })
}

// ---- vessel excitation ------------------------------------------------------------------------

/// A vessel's `spectrum_ids` must name stored spectra (422 at `/spectrum_ids/i`): a vessel
/// that points at nothing would show an excitation without its sea.
async fn check_vessel_references(
    store: &Store,
    collection: Collection,
    body: &serde_json::Value,
) -> AppResult<()> {
    if collection != Collection::Vessel {
        return Ok(());
    }
    let ids = body["spectrum_ids"].as_array().cloned().unwrap_or_default();
    let mut errs = analysis::error::Errors::default();
    for (i, id) in ids.iter().enumerate() {
        let id = id.as_str().unwrap_or_default();
        let found = match SpecId::parse(id) {
            Some(sid) => store
                .get_spec(Collection::Spectrum, sid, None, Scope::Yard)
                .await?
                .is_some(),
            None => false,
        };
        errs.rule(
            &format!("/spectrum_ids/{i}"),
            found,
            format!("no spectrum with id `{id}`"),
        );
    }
    Ok(errs.into_result()?)
}

/// A stored spectrum at `revision` (None = latest) for the excitation view, parsed as the
/// samples endpoint parses it (sea state resolved at its pinned revision).
async fn resolve_spectrum(
    store: &Store,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
) -> AppResult<analysis::excitation::SpectrumRef> {
    let (rec, spectrum) = load_spectrum_record(store, Scope::Yard, cache, id, revision).await?;
    Ok(analysis::excitation::SpectrumRef {
        id: id.to_string(),
        name: rec.body["name"].as_str().map(str::to_string),
        kind: rec.body["kind"].as_str().unwrap_or_default().to_string(),
        spectrum: (*spectrum).clone(),
    })
}

/// The excitation view of a vessel at `revision` (None = latest): its sources' bands, its
/// spectra (each at its latest revision) and the isolation windows narrowed by `margin`.
/// The vessel is read in `scope`; its spectra come with it.
pub async fn vessel_excitation(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
    margin: f64,
) -> AppResult<analysis::excitation::Excitation> {
    let rec = get_spec(store, scope, Collection::Vessel, id, revision).await?;
    let vessel = analysis::vessel::Vessel::from_json(&rec.body, "")
        .map_err(|e| AppError::Conflict(format!("stored vessel `{id}` does not validate: {e}")))?;
    let mut spectra = Vec::new();
    for sid in vessel.spectrum_ids() {
        spectra.push(resolve_spectrum(store, cache, sid, None).await?);
    }
    Ok(analysis::excitation::excitation(&vessel, &spectra, margin))
}
