//! `spectra`: the spectrum catalogue. Create (JSON or CSV), read (any revision), list, revise
//! (PUT), archive (DELETE), like cabins and vessels; and the spectrum itself on any frequency
//! grid (`/samples`) and its moments over a band (`/statistics`).
//!
//! `upload.rs`: the CSV upload (its metadata, its parsing into a `measured` body, the
//! CSV-only routes); `samples.rs`: samples and statistics.

use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Extension;
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Map, Value};
use store::Collection;
use utoipa::IntoParams;
use utoipa_axum::{router::OpenApiRouter, routes};

use analysis::dof::DOF_NAMES;
use analysis::spectra::{parse_csv, Quantity};

use super::specs::ListParams;
use crate::app::{self, AppError};
use crate::error::{ApiError, ApiResult, CsvProblem, Problem, UploadProblem};
use crate::extract::{bool_param, Query, SpectrumUpload};
use crate::views::{
    RevisionPage, SpectrumPage, SpectrumResource, SpectrumSpec, SpectrumStatistics,
};
use crate::AppState;
use store::Author;

mod samples;
mod upload;
use samples::*;
use upload::*;

/// Store a new spectrum (revision 1), as JSON or as a CSV file.
///
/// JSON: the flat body `{"name", "kind", …the kind's fields…, …provenance…}`, validated whole
/// (every broken rule named by its JSON pointer). `vessel_id` must name a stored vessel; a
/// vessel response's `sea_state_id` a stored sea state, whose revision is pinned into the
/// stored body.
///
/// CSV (`Content-Type: text/csv`): a measured spectrum. The file has a header row; the
/// frequency column is the first whose header starts with `f`, the value column the one
/// headed `value` or the only other one; `;` or tab delimiters allow decimal commas. The
/// metadata are query parameters: `name`, `quantity`, `metric`, `unit`, `direction`,
/// `measurement_point`, `vessel_id`, `position_m=x,y,z`, `cutter_rpm`, `soil`, `draught_m`,
/// `condition_notes`, `date`, `source`, `author`, `notes`, `typical` (a JSON body takes no
/// query parameters: a 422 names the first). It is stored as the
/// equivalent JSON `measured` body (values in the original unit, `csv_lines` = rows read). A
/// bad file is a 422 whose `errors[]` name each bad cell by `line`, `column` and
/// `column_name`; nothing is stored.
///
/// From a generated client (which may not send `text/csv` bodies): send the same measurement
/// as JSON — `kind: "measured"`, the metadata as fields and the file's columns as
/// `frequency_hz[]` and `value[]` — which is stored exactly as the CSV upload would be.
#[utoipa::path(post, path = "/spectra", tag = "spectra", params(CsvUploadParams, CsvOptionalParams),
    request_body(description = "A spectrum as JSON, or a measured spectrum as CSV with its metadata in the query string",
        content(
            (SpectrumSpec = "application/json"),
            (String = "text/csv", example = json!(CSV_EXAMPLE))
        )),
    responses(
        (status = 201, description = "Stored", body = SpectrumResource,
            headers(("Location" = String, description = "URL of the new spectrum"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Neither JSON nor CSV", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid spectrum (`Problem`), or a bad CSV file (`CsvProblem`, by line and column)",
            body = UploadProblem, content_type = "application/problem+json"),
    ))]
pub async fn create_spectrum(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    upload: SpectrumUpload,
) -> Result<impl IntoResponse, UploadError> {
    let r = match upload {
        SpectrumUpload::Json(body) => app::create_spectrum(&st.store, &who, body).await?,
        SpectrumUpload::Csv { text, query } => {
            let body = csv_body(&text, &query)?;
            app::create_spectrum(&st.store, &who, body)
                .await
                .map_err(csv_pointers)?
        }
    };
    let id = r.id.to_string();
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, format!("/api/v1/spectra/{id}"))],
        Json(SpectrumResource::from(r)),
    ))
}

/// List spectra (latest revisions), oldest first, with cursor pagination.
#[utoipa::path(get, path = "/spectra", tag = "spectra", params(ListParams),
    responses(
        (status = 200, description = "A page of spectra", body = SpectrumPage),
        (status = 400, description = "Bad query parameter", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn list_spectra(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Query(p): Query<ListParams>,
) -> ApiResult<Json<SpectrumPage>> {
    let (limit, archived, cursor) = p.checked()?;
    let (items, next_cursor) = app::list_specs(
        &st.store,
        who.scope(),
        Collection::Spectrum,
        cursor.as_deref(),
        limit,
        archived,
    )
    .await?;
    Ok(Json(SpectrumPage {
        items: items.into_iter().map(Into::into).collect(),
        next_cursor,
    }))
}

/// Get a spectrum at its latest revision (archived spectra stay readable).
#[utoipa::path(get, path = "/spectra/{id}", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid")),
    responses(
        (status = 200, description = "The spectrum", body = SpectrumResource),
        (status = 404, description = "No such spectrum", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_spectrum(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
) -> ApiResult<Json<SpectrumResource>> {
    let r = app::get_spec(&st.store, who.scope(), Collection::Spectrum, &id, None).await?;
    Ok(Json(r.into()))
}

/// List a spectrum's revisions: number, time and author (key name, role, organisation).
#[utoipa::path(get, path = "/spectra/{id}/revisions", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid")),
    responses(
        (status = 200, description = "Every revision, oldest first, with its author", body = RevisionPage),
        (status = 404, description = "No such spectrum", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn list_spectrum_revisions(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
) -> ApiResult<Json<RevisionPage>> {
    let items = app::list_revisions(&st.store, who.scope(), Collection::Spectrum, &id).await?;
    Ok(Json(RevisionPage::from(items)))
}

/// Get one revision of a spectrum.
#[utoipa::path(get, path = "/spectra/{id}/revisions/{revision}", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), ("revision" = i64, Path, description = "Revision, from 1", minimum = 1)),
    responses(
        (status = 200, description = "The spectrum at that revision", body = SpectrumResource),
        (status = 404, description = "No such spectrum or revision", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_spectrum_revision(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path((id, rev)): Path<(String, String)>,
) -> ApiResult<Json<SpectrumResource>> {
    let rev = match rev.parse::<i64>() {
        Ok(n) if n >= 1 => n,
        _ => {
            return Err(ApiError::NotFound(format!(
                "revision `{rev}` does not exist (revisions are 1, 2, …)"
            )))
        }
    };
    let r = app::get_spec(&st.store, who.scope(), Collection::Spectrum, &id, Some(rev)).await?;
    Ok(Json(r.into()))
}

/// Replace a spectrum: stores a new immutable revision (JSON or CSV, as for `POST`).
#[utoipa::path(put, path = "/spectra/{id}", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), CsvUploadParams, CsvOptionalParams),
    request_body(description = "A spectrum as JSON, or a measured spectrum as CSV with its metadata in the query string",
        content(
            (SpectrumSpec = "application/json"),
            (String = "text/csv", example = json!(CSV_EXAMPLE))
        )),
    responses(
        (status = 200, description = "The new revision", body = SpectrumResource),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such spectrum", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The spectrum is archived", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Neither JSON nor CSV", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid spectrum (`Problem`), or a bad CSV file (`CsvProblem`, by line and column)",
            body = UploadProblem, content_type = "application/problem+json"),
    ))]
pub async fn put_spectrum(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
    upload: SpectrumUpload,
) -> Result<Json<SpectrumResource>, UploadError> {
    let r = match upload {
        SpectrumUpload::Json(body) => {
            app::revise_spectrum(&st.store, &who, &st.spectra, &id, body).await?
        }
        SpectrumUpload::Csv { text, query } => {
            let body = csv_body(&text, &query)?;
            app::revise_spectrum(&st.store, &who, &st.spectra, &id, body)
                .await
                .map_err(csv_pointers)?
        }
    };
    Ok(Json(r.into()))
}

/// Archive a spectrum (kept, with every revision, for traceability).
#[utoipa::path(delete, path = "/spectra/{id}", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid")),
    responses(
        (status = 204, description = "Archived"),
        (status = 404, description = "No such spectrum", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn delete_spectrum(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
) -> ApiResult<StatusCode> {
    app::archive_spec(&st.store, who.scope(), Collection::Spectrum, &id).await?;
    Ok(StatusCode::NO_CONTENT)
}

pub(crate) fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(create_spectrum, list_spectra))
        .routes(routes!(create_spectrum_csv))
        .routes(routes!(put_spectrum_csv))
        .routes(routes!(get_spectrum, put_spectrum, delete_spectrum))
        .routes(routes!(list_spectrum_revisions))
        .routes(routes!(get_spectrum_revision))
        .routes(routes!(list_spectrum_shares))
        .routes(routes!(share_spectrum, unshare_spectrum))
        .routes(routes!(spectrum_samples))
        .routes(routes!(spectrum_statistics))
}

crate::api::shares::share_endpoints! {
    collection: Collection::Spectrum, what: "spectrum", tag: "spectra",
    paths: ("/spectra/{id}/shares", "/spectra/{id}/shares/{organisation_id}"),
    list: list_spectrum_shares, share: share_spectrum, unshare: unshare_spectrum,
}
