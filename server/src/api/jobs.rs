//! `jobs`: enqueue an analysis, follow it, cancel it, fetch its report.

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Extension;
use axum::Json;
use serde::Deserialize;
use utoipa::IntoParams;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::app;
use crate::error::{ApiError, ApiResult, Problem};
use crate::extract::{cursor_param, int_param, JsonBody, Query};
use crate::views::{Job, JobPage, JobRequest};
use crate::AppState;
use store::Author;

pub(crate) fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(create_job, list_jobs))
        .routes(routes!(get_job))
        .routes(routes!(cancel_job))
        .routes(routes!(get_report))
}

/// Filters and cursor of `GET /jobs`.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct JobListParams {
    /// Only jobs in this status.
    #[param(value_type = Option<crate::views::JobStatus>)]
    pub status: Option<String>,
    /// Only jobs of this kind.
    #[param(value_type = Option<analysis::Kind>)]
    pub kind: Option<String>,
    /// Page size, 1–500 (default 50).
    #[param(value_type = Option<i64>, example = 50, minimum = 1, maximum = 500)]
    pub limit: Option<String>,
    /// `next_cursor` of the previous page (a job id).
    #[param(pattern = r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")]
    pub cursor: Option<String>,
}

const IDEMPOTENCY_KEY: &str = "idempotency-key";

fn idempotency_key(headers: &HeaderMap) -> ApiResult<Option<String>> {
    let Some(v) = headers.get(IDEMPOTENCY_KEY) else {
        return Ok(None);
    };
    // Visible ASCII (0x21–0x7E), as the parameter's pattern says.
    let bytes = v.as_bytes();
    match v.to_str() {
        Ok(s)
            if (1..=255).contains(&bytes.len())
                && bytes.iter().all(|b| (0x21..=0x7e).contains(b)) =>
        {
            Ok(Some(s.to_string()))
        }
        _ => Err(ApiError::bad_request(
            "/header/idempotency-key",
            "Idempotency-Key must be 1–255 visible ASCII characters",
        )),
    }
}

/// Enqueue an analysis.
///
/// The input is validated before anything is stored (a bad input is a 4xx and leaves no
/// row). With an `Idempotency-Key` header, the same request again returns the existing job
/// (header `Idempotent-Replayed: true`); the same key with a different request is a 409.
/// A stored report of an identical input (same kind and input hash) may be reused: the job is
/// then `succeeded` at once and names the job whose report it shares.
#[utoipa::path(post, path = "/jobs", tag = "jobs",
    request_body(content = JobRequest, content_type = "application/json", examples(
        ("modal, inline" = (value = json!({"kind": "modal", "input": {
            "cabin": {"mass_kg": 4000.0, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
              "mounts": [
                {"name": "fl", "position_m": [1.2, 1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05},
                {"name": "fr", "position_m": [1.2, -1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05},
                {"name": "al", "position_m": [-1.2, 1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05},
                {"name": "ar", "position_m": [-1.2, -1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05}]}}}))),
        ("transmissibility, inline" = (value = json!({"kind": "transmissibility", "input": {
            "cabin": {"mass_kg": 4000.0, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
              "mounts": [
                {"name": "fl", "position_m": [1.2, 1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05},
                {"name": "fr", "position_m": [1.2, -1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05},
                {"name": "al", "position_m": [-1.2, 1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05},
                {"name": "ar", "position_m": [-1.2, -1.0, 0.0], "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05}],
              "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]},
            "frequencies_hz": {"start": 0.5, "stop": 50.0, "points": 200, "spacing": "log"}}})))
    )),
    params(("Idempotency-Key" = Option<String>, Header, description = "Makes a retried POST return the job of the first one: 1–255 visible ASCII characters",
        min_length = 1, max_length = 255, pattern = r"^[\x21-\x7E]{1,255}$")),
    responses(
        (status = 202, description = "Accepted (or replayed) job", body = Job,
            headers(("Location" = String, description = "URL of the job"))),
        (status = 400, description = "Malformed JSON or header", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "Idempotency-Key reused with a different request", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid request or input (the pointer names the field)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn create_job(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    headers: HeaderMap,
    JsonBody(body): JsonBody,
) -> ApiResult<Response> {
    let key = idempotency_key(&headers)?;
    let req: JobRequest = analysis::error::from_value(&body, "")?;
    let submitted = app::submit_job(&st.store, &who, st.cfg.job_policy(), req, key).await?;
    if submitted.wants_worker() {
        st.notify.notify_one();
    }
    let (rec, replayed) = (submitted.job, submitted.replayed);
    let location = format!("/api/v1/jobs/{}", rec.id);
    let mut res = (StatusCode::ACCEPTED, Json(Job::from(rec))).into_response();
    let h = res.headers_mut();
    if let Ok(v) = HeaderValue::from_str(&location) {
        h.insert(header::LOCATION, v);
    }
    if replayed {
        h.insert("idempotent-replayed", HeaderValue::from_static("true"));
    }
    Ok(res)
}

/// List jobs, oldest first, optionally by status and kind.
#[utoipa::path(get, path = "/jobs", tag = "jobs", params(JobListParams),
    responses(
        (status = 200, description = "A page of jobs", body = JobPage),
        (status = 400, description = "Bad query parameter", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn list_jobs(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Query(p): Query<JobListParams>,
) -> ApiResult<Json<JobPage>> {
    let limit = int_param("limit", p.limit.as_deref(), 50, 1, 500)?;
    let status = match p.status.as_deref() {
        None => None,
        Some(s) => Some(store::JobStatus::parse(s).ok_or_else(|| {
            ApiError::bad_request(
                "/query/status",
                format!("unknown status `{s}`; expected one of: queued, running, succeeded, failed, cancelled"),
            )
        })?),
    };
    let kind = match p.kind.as_deref() {
        None => None,
        Some(k) => Some(
            analysis::Kind::parse(k)
                .map_err(|e| ApiError::bad_request("/query/kind", e.errors[0].detail.clone()))?,
        ),
    };
    let cursor = cursor_param(p.cursor, |c| store::JobId::parse(c).is_some())?;
    let (items, next_cursor) =
        app::list_jobs(&st.store, who.scope(), status, kind, cursor, limit).await?;
    Ok(Json(JobPage {
        items: items.into_iter().map(Job::from).collect(),
        next_cursor,
    }))
}

/// Get a job: status, attempt, progress, error and times.
#[utoipa::path(get, path = "/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "Job id", format = "uuid")),
    responses(
        (status = 200, description = "The job", body = Job),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_job(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    // A cached view is served only within the scope its job belongs to.
    let body = match st.finished_jobs.get(&id, who.scope()) {
        Some(b) => b,
        None => {
            let j = app::get_job(&st.store, who.scope(), &id).await?;
            let terminal = j.status.is_terminal();
            let org = j.organisation_id;
            let body = axum::body::Bytes::from(
                serde_json::to_vec(&Job::from(j)).map_err(|e| ApiError::Internal(e.into()))?,
            );
            if terminal {
                st.finished_jobs.put(id, org, body.clone());
            }
            body
        }
    };
    Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response())
}

/// Cancel a job: a queued job at once, a running one at its next progress check.
///
/// Cancelling a cancelled job answers it again; a job that already succeeded or failed is a 409.
#[utoipa::path(post, path = "/jobs/{id}/cancel", tag = "jobs",
    params(("id" = String, Path, description = "Job id", format = "uuid")),
    responses(
        (status = 202, description = "Cancelled, or cancellation requested (status still `running`)", body = Job),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job already finished", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn cancel_job(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
) -> ApiResult<(StatusCode, Json<Job>)> {
    let j = app::cancel_job(&st.store, who.scope(), &id).await?;
    Ok((StatusCode::ACCEPTED, Json(j.into())))
}

/// Query of `GET /jobs/{id}/report`.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ReportParams {
    /// While the job is queued or running, wait up to this many milliseconds (0–30,000;
    /// default 0, answer at once) for it to finish before answering: a client follows a job
    /// with one request instead of polling. With the server's in-process workers the answer
    /// goes out as the job is committed; jobs run by worker processes are seen within 0.1 s.
    #[param(value_type = Option<i64>, example = 10000, minimum = 0, maximum = 30000)]
    pub wait_ms: Option<String>,
}

/// The report of a succeeded job: `{kind, input_hash, summary, result, plots, warnings}`.
///
/// The report is discriminated on `kind`, and `result` is that kind's result (`ModalReport`
/// has a `ModalResult`, …). A job that exists but has not succeeded (yet) is a 409
/// `report-not-ready` whose `job_status` says where it is (after `wait_ms`, if given); an
/// unknown id is a 404.
#[utoipa::path(get, path = "/jobs/{id}/report", tag = "jobs",
    params(("id" = String, Path, description = "Job id", format = "uuid"), ReportParams),
    responses(
        (status = 200, description = "The report", body = analysis::Report),
        (status = 400, description = "Bad query parameter", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has no report: it has not succeeded (yet); `job_status` says its status", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_report(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
    Query(p): Query<ReportParams>,
) -> ApiResult<Response> {
    let wait_ms = int_param("wait_ms", p.wait_ms.as_deref(), 0, 0, 30_000)?;
    let wait = std::time::Duration::from_millis(wait_ms as u64);
    let body =
        app::get_report_waiting(&st.store, who.scope(), &id, wait, st.stopping.clone()).await?;
    Ok(([(header::CONTENT_TYPE, "application/json")], body).into_response())
}
