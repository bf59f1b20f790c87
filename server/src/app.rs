//! The application layer: what a request means, apart from HTTP. Resolving spec references,
//! validating with the analysis crate before anything is written, idempotency and report
//! reuse, and the domain answers (not found, conflict) as [`AppError`]. Handlers in
//! [`crate::api`] only extract, call one function here and map the result to a response.

use analysis::Kind;
use store::{
    CancelOutcome, Collection, Enqueued, JobFilter, JobId, JobRecord, NewJob, SpecId, SpecRecord,
    Store, StoreError,
};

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
    /// The database failed: not the client's business.
    #[error(transparent)]
    Store(StoreError),
}

impl From<StoreError> for AppError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::NotFound => AppError::NotFound("not found".into()),
            StoreError::Conflict(m) => AppError::Conflict(m),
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
        Collection::Spectrum => analysis::spectra::Spectrum::from_json(body, "").map(|_| ())?,
    }
    Ok(())
}

/// Stores a new, validated spec at revision 1.
pub async fn create_spec(
    store: &Store,
    collection: Collection,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    validate_spec(collection, &body)?;
    check_vessel_references(store, collection, &body).await?;
    Ok(store.create_spec(collection, &body).await?)
}

/// A spec at `revision` (None = latest); the error tells a missing spec from a missing revision.
pub async fn get_spec(
    store: &Store,
    collection: Collection,
    id: &str,
    revision: Option<i64>,
) -> AppResult<SpecRecord> {
    let sid = spec_id(collection, id)?;
    match store.get_spec(collection, sid, revision).await? {
        Some(r) => Ok(r),
        None => match revision {
            Some(n) if store.get_spec(collection, sid, None).await?.is_some() => {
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
    collection: Collection,
    cursor: Option<&str>,
    limit: i64,
    include_archived: bool,
) -> AppResult<(Vec<SpecRecord>, Option<String>)> {
    let items = store
        .list_specs(collection, cursor, limit + 1, include_archived)
        .await?;
    Ok(page(items, limit, |r| r.id.to_string()))
}

/// Adds a validated revision.
pub async fn revise_spec(
    store: &Store,
    collection: Collection,
    id: &str,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    validate_spec(collection, &body)?;
    check_vessel_references(store, collection, &body).await?;
    match store
        .revise_spec(collection, spec_id(collection, id)?, &body)
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(collection, id)),
        other => Ok(other?),
    }
}

/// Archives a spec (idempotent).
pub async fn archive_spec(store: &Store, collection: Collection, id: &str) -> AppResult<()> {
    match store
        .archive_spec(collection, spec_id(collection, id)?)
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(collection, id)),
        other => Ok(other?),
    }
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

/// Replaces `cabin_id` (+ `cabin_revision`) by the stored spec; returns the reference used,
/// so the job records which revision it ran on while the worker sees only the inline input.
async fn resolve_cabin(
    store: &Store,
    input: &mut serde_json::Map<String, serde_json::Value>,
) -> AppResult<Option<(SpecId, i64)>> {
    let Some(id) = input.remove("cabin_id") else {
        if input.contains_key("cabin_revision") {
            return Err(invalid(
                "/input/cabin_revision",
                "cabin_revision needs cabin_id",
            ));
        }
        return Ok(None);
    };
    let Some(id) = id.as_str().map(str::to_string) else {
        return Err(invalid(
            "/input/cabin_id",
            "must be a string (the id of a stored cabin)",
        ));
    };
    if input.contains_key("cabin") {
        return Err(invalid(
            "/input/cabin",
            "give either `cabin` or `cabin_id`, not both",
        ));
    }
    let rev = match input.remove("cabin_revision") {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => match v.as_i64() {
            Some(n) if n >= 1 => Some(n),
            _ => return Err(invalid("/input/cabin_revision", "must be an integer ≥ 1")),
        },
    };
    // A missing reference is a broken input field (422), not a missing resource (404).
    let no_cabin = || invalid("/input/cabin_id", format!("no cabin with id `{id}`"));
    let sid = SpecId::parse(&id).ok_or_else(no_cabin)?;
    let rec = match store.get_spec(Collection::Cabin, sid, rev).await? {
        Some(r) => r,
        None => {
            return Err(match rev {
                Some(n)
                    if store
                        .get_spec(Collection::Cabin, sid, None)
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

/// Validates and enqueues a job. A bad request or input is an [`AppError::Invalid`] and
/// leaves no row. With an idempotency key the same request again returns the first job; the
/// same key with a different request is a conflict.
pub async fn submit_job(
    store: &Store,
    policy: JobPolicy,
    req: JobRequest,
    idempotency_key: Option<String>,
) -> AppResult<Submitted> {
    let kind = Kind::parse(&req.kind)?;
    if !analysis::is_available(kind) {
        return Err(invalid(
            "/kind",
            format!(
                "analysis kind `{}` is not available in this version",
                kind.as_str()
            ),
        ));
    }
    let serde_json::Value::Object(mut input) = req.input else {
        return Err(invalid("/input", "must be an object"));
    };
    let priority = req.priority.unwrap_or(0);
    // The request as sent (a cabin reference, not its resolution) is what a key replays.
    let request_hash = analysis::report::input_hash(
        kind.as_str(),
        &serde_json::json!({"input": input, "priority": priority}),
    );
    let cabin = resolve_cabin(store, &mut input).await?;
    let input = serde_json::Value::Object(input);
    analysis::validate(kind, &input).map_err(prefix_input)?;
    let input_hash = analysis::report::input_hash(kind.as_str(), &input);
    let job = NewJob {
        kind,
        input,
        input_hash,
        cabin_id: cabin.map(|c| c.0),
        cabin_revision: cabin.map(|c| c.1),
        priority,
        max_attempts: policy.max_attempts,
        idempotency: idempotency_key.map(|k| (k, request_hash)),
        reuse_report: policy.reuse_reports,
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

pub async fn get_job(store: &Store, id: &str) -> AppResult<JobRecord> {
    store
        .get_job(job_id(id)?)
        .await?
        .ok_or_else(|| job_not_found(id))
}

/// One page of jobs and the cursor of the next (None on the last page).
pub async fn list_jobs(
    store: &Store,
    status: Option<store::JobStatus>,
    kind: Option<Kind>,
    cursor: Option<String>,
    limit: i64,
) -> AppResult<(Vec<JobRecord>, Option<String>)> {
    let items = store
        .list_jobs(&JobFilter {
            status,
            kind,
            after: cursor,
            limit: limit + 1,
        })
        .await?;
    Ok(page(items, limit, |j| j.id.to_string()))
}

/// Cancels a job. Cancelling a cancelled job answers it again; a succeeded or failed job is a
/// conflict.
pub async fn cancel_job(store: &Store, id: &str) -> AppResult<JobRecord> {
    match store.cancel_job(job_id(id)?).await {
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

/// The report JSON text of a succeeded job; not found (saying the status) until then.
pub async fn get_report(store: &Store, id: &str) -> AppResult<String> {
    let jid = job_id(id)?;
    if let Some(body) = store.get_report(jid).await? {
        return Ok(body);
    }
    match store.get_job(jid).await? {
        None => Err(job_not_found(id)),
        Some(j) => Err(AppError::NotFound(format!(
            "job `{id}` has no report: it is {}",
            j.status.as_str()
        ))),
    }
}

// ---- vessel excitation ------------------------------------------------------------------------

/// Catalogue keys of the agreed spectrum body that the numerics parser does not read.
const SPECTRUM_PROVENANCE: [&str; 8] = [
    "name",
    "vessel_id",
    "condition",
    "date",
    "source",
    "author",
    "notes",
    "typical",
];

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
                .get_spec(Collection::Spectrum, sid, None)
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

/// The numerics form of a stored spectrum body. The body is tried as stored first (a parser
/// that reads the catalogue provenance takes it whole), then without the provenance keys.
fn parse_stored_spectrum(
    body: &serde_json::Value,
) -> Result<analysis::spectra::Spectrum, analysis::InputError> {
    analysis::spectra::Spectrum::from_json(body, "").or_else(|_| {
        let mut b = body.clone();
        if let Some(o) = b.as_object_mut() {
            for k in SPECTRUM_PROVENANCE {
                o.remove(k);
            }
        }
        analysis::spectra::Spectrum::from_json(&b, "")
    })
}

/// A stored spectrum at `revision` (None = latest), with a vessel response's `sea_state_id`
/// replaced by the sea state at the revision pinned into its body.
async fn resolve_spectrum(
    store: &Store,
    id: &str,
    revision: Option<i64>,
) -> AppResult<analysis::excitation::SpectrumRef> {
    let rec = get_spec(store, Collection::Spectrum, id, revision).await?;
    let mut body = rec.body.clone();
    if let Some(sea_id) = body.get("sea_state_id").and_then(|v| v.as_str()) {
        let sea_rev = body.get("sea_state_revision").and_then(|v| v.as_i64());
        let sea = get_spec(store, Collection::Spectrum, sea_id, sea_rev).await?;
        let mut sea_body = sea.body;
        if let Some(o) = sea_body.as_object_mut() {
            for k in SPECTRUM_PROVENANCE {
                o.remove(k);
            }
        }
        if let Some(o) = body.as_object_mut() {
            o.remove("sea_state_id");
            o.remove("sea_state_revision");
            o.insert("sea_state".into(), sea_body);
        }
    }
    // Stored bodies were validated on the way in; one that no longer parses is a state
    // problem of the catalogue, not of this request.
    let spectrum = parse_stored_spectrum(&body).map_err(|e| {
        AppError::Conflict(format!("stored spectrum `{id}` does not validate: {e}"))
    })?;
    Ok(analysis::excitation::SpectrumRef {
        id: id.to_string(),
        name: rec.body["name"].as_str().map(str::to_string),
        kind: rec.body["kind"].as_str().unwrap_or_default().to_string(),
        spectrum,
    })
}

/// The excitation view of a vessel at `revision` (None = latest): its sources' bands, its
/// spectra (each at its latest revision) and the isolation windows narrowed by `margin`.
pub async fn vessel_excitation(
    store: &Store,
    id: &str,
    revision: Option<i64>,
    margin: f64,
) -> AppResult<analysis::excitation::Excitation> {
    let rec = get_spec(store, Collection::Vessel, id, revision).await?;
    let vessel = analysis::vessel::Vessel::from_json(&rec.body, "")
        .map_err(|e| AppError::Conflict(format!("stored vessel `{id}` does not validate: {e}")))?;
    let mut spectra = Vec::new();
    for sid in vessel.spectrum_ids() {
        spectra.push(resolve_spectrum(store, sid, None).await?);
    }
    Ok(analysis::excitation::excitation(&vessel, &spectra, margin))
}
