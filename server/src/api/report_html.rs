//! `GET /jobs/{id}/report.html`: the printable report of a succeeded job, one
//! self-contained HTML page (inline SVG plots and drawings, no script, no external resource)
//! drawn by `deckvib-render` from the stored report and the job's input.

use axum::extract::{Path, State};
use axum::http::header;

/// The printout needs no script and no remote resource (its style is inline, its drawings are
/// inline SVG): forbid both, so a user string that slipped past escaping could not run or
/// call out.
const REPORT_CSP: &str = "default-src 'none'; style-src 'unsafe-inline'; img-src data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";
use axum::response::{IntoResponse, Response};
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::app;
use crate::error::{ApiError, ApiResult, Problem};
use crate::views::Job;
use crate::AppState;

pub(crate) fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(get_report_html))
}

/// The report of a succeeded job as a printable, self-contained HTML page.
///
/// Inputs with their ids, revisions and input hash; plan and side views of the cabin with
/// its mounts and points and each mode shape; the kind's tables, verdict and warnings; plots
/// as inline SVG. Opens with no network and prints on A4 (one section per page). Answers
/// 404 or 409 `report-not-ready` (as problem+json) exactly when `GET /jobs/{id}/report` does.
#[utoipa::path(get, path = "/jobs/{id}/report.html", tag = "jobs",
    params(("id" = String, Path, description = "Job id", format = "uuid")),
    responses(
        (status = 200, description = "The printable report", body = String, content_type = "text/html"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has no report: it has not succeeded (yet); `job_status` says its status", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_report_html(
    State(st): State<AppState>,
    axum::Extension(who): axum::Extension<store::Author>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let (job, input, body) = app::get_report_with_input(&st.store, who.scope(), &id).await?;
    let view = Job::from(job);
    let meta = render::JobMeta {
        job_id: view.id,
        cabin_id: view.cabin_id,
        cabin_revision: view.cabin_revision,
        reused_report_of: view.reused_report_of,
        created_at: Some(view.created_at),
        finished_at: view.finished_at,
    };
    // Parsing a large report and drawing its plots takes milliseconds of CPU: off the
    // runtime's threads.
    let html = tokio::task::spawn_blocking(move || -> Result<String, String> {
        let input: serde_json::Value =
            serde_json::from_str(&input).map_err(|e| format!("stored input: {e}"))?;
        let report = render::report_from_str(&body)?;
        Ok(render::report_html(&meta, &input, &report))
    })
    .await
    .map_err(|e| ApiError::Internal(e.into()))?
    .map_err(|e| ApiError::Internal(anyhow::anyhow!(e)))?;
    Ok((
        [
            (header::CONTENT_TYPE, "text/html; charset=utf-8"),
            (header::CONTENT_SECURITY_POLICY, REPORT_CSP),
        ],
        html,
    )
        .into_response())
}
