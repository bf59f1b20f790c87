//! `spectra`: the spectrum catalogue. Create (JSON or CSV), read (any revision), list, revise
//! (PUT), archive (DELETE), like cabins and vessels; and the spectrum itself on any frequency
//! grid (`/samples`) and its moments over a band (`/statistics`).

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

/// A CSV upload's example: a handheld meter's export (`;` and decimal commas).
const CSV_EXAMPLE: &str = "Frequency [Hz];Value\n4,0;0,8\n8,0;1,6\n12,5;0,9\n";

/// A spectrum upload refused: a problem of the request, or the CSV's cells by line and column.
pub enum UploadError {
    Api(ApiError),
    Csv(Box<CsvProblem>),
}

impl From<ApiError> for UploadError {
    fn from(e: ApiError) -> Self {
        UploadError::Api(e)
    }
}

impl From<AppError> for UploadError {
    fn from(e: AppError) -> Self {
        UploadError::Api(e.into())
    }
}

impl IntoResponse for UploadError {
    fn into_response(self) -> Response {
        match self {
            UploadError::Api(e) => e.into_response(),
            UploadError::Csv(p) => p.into_response(),
        }
    }
}

/// The metadata of a CSV upload (`Content-Type: text/csv`), in the query string: the
/// document's description of what [`csv_body`] reads (it reads them itself, to name a bad one
/// by `/query/<name>`). A JSON body carries the same fields in the body and takes none here.
#[derive(IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)] // read through `csv_body`; this type only documents the parameters
struct CsvUploadParams {
    /// Name of the spectrum (CSV upload; required there, non-empty).
    #[param(example = "cutter 30 rpm, wheelhouse floor")]
    name: Option<String>,
    /// Measured quantity (CSV upload; required there).
    #[param(value_type = Option<analysis::spectra::Quantity>)]
    quantity: Option<String>,
    /// `amplitude`, `rms` or `psd` (CSV upload; required there).
    #[param(value_type = Option<analysis::spectra::Metric>)]
    metric: Option<String>,
    /// Unit of the values as measured, e.g. `mm/s` (CSV upload; required there).
    #[param(example = "mm/s")]
    unit: Option<String>,
    /// Deck axis of the measurement (CSV upload; required there).
    #[param(value_type = Option<analysis::spectra::Direction>)]
    direction: Option<String>,
    /// Where the meter stood, in words.
    measurement_point: Option<String>,
    /// The vessel measured on: a stored vessel's id.
    #[param(value_type = Option<String>, format = "uuid")]
    vessel_id: Option<String>,
    /// Location on board [m], deck axes: three numbers `x,y,z`.
    #[param(example = "12.5,0,6.2", pattern = r"^[^,]+,[^,]+,[^,]+$")]
    position_m: Option<String>,
    /// Cutter speed during the measurement [rpm] (condition).
    #[param(value_type = Option<f64>)]
    cutter_rpm: Option<String>,
    /// Soil being cut (condition).
    soil: Option<String>,
    /// Draught during the measurement [m] (condition).
    #[param(value_type = Option<f64>)]
    draught_m: Option<String>,
    /// Notes on the operating condition.
    condition_notes: Option<String>,
    /// Date of the measurement, `YYYY-MM-DD`.
    date: Option<String>,
    /// Where the data come from (report, meter, file).
    source: Option<String>,
    /// Who measured.
    author: Option<String>,
    /// Free notes.
    notes: Option<String>,
    /// Whether the spectrum is typical of the vessel type (`true` or `false`).
    #[param(value_type = Option<bool>)]
    typical: Option<String>,
}

/// Query parameters of a CSV upload that go into the stored body as strings.
const CSV_TEXT_PARAMS: [&str; 10] = [
    "name",
    "quantity",
    "metric",
    "unit",
    "direction",
    "measurement_point",
    "vessel_id",
    "date",
    "source",
    "author",
];

/// The metadata of `POST /spectra/csv` and `PUT /spectra/{id}/csv`: those of
/// [`CsvUploadParams`], with the ones a CSV upload needs declared required (a shared
/// JSON-or-CSV operation cannot require them: a JSON body takes none).
#[derive(IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)] // read through `csv_body`; this type only documents the parameters
struct CsvOnlyParams {
    /// Name of the spectrum, non-empty.
    #[param(example = "cutter 30 rpm, wheelhouse floor", min_length = 1)]
    name: String,
    /// Measured quantity.
    #[param(value_type = analysis::spectra::Quantity)]
    quantity: String,
    /// `amplitude`, `rms` or `psd`.
    #[param(value_type = analysis::spectra::Metric)]
    metric: String,
    /// Unit of the values as measured, e.g. `mm/s`.
    #[param(example = "mm/s", min_length = 1)]
    unit: String,
    /// Deck axis of the measurement.
    #[param(value_type = analysis::spectra::Direction)]
    direction: String,
    /// Where the meter stood, in words.
    measurement_point: Option<String>,
    /// The vessel measured on: a stored vessel's id.
    #[param(value_type = Option<String>, format = "uuid")]
    vessel_id: Option<String>,
    /// Location on board [m], deck axes: three numbers `x,y,z`.
    #[param(example = "12.5,0,6.2", pattern = r"^[^,]+,[^,]+,[^,]+$")]
    position_m: Option<String>,
    /// Cutter speed during the measurement [rpm] (condition).
    #[param(value_type = Option<f64>)]
    cutter_rpm: Option<String>,
    /// Soil being cut (condition).
    soil: Option<String>,
    /// Draught during the measurement [m] (condition).
    #[param(value_type = Option<f64>)]
    draught_m: Option<String>,
    /// Notes on the operating condition.
    condition_notes: Option<String>,
    /// Date of the measurement, `YYYY-MM-DD`.
    date: Option<String>,
    /// Where the data come from (report, meter, file).
    source: Option<String>,
    /// Who measured.
    author: Option<String>,
    /// Free notes.
    notes: Option<String>,
    /// Whether the spectrum is typical of the vessel type (`true` or `false`).
    #[param(value_type = Option<bool>)]
    typical: Option<String>,
}

/// The CSV of a CSV-only route; a JSON body there is a 415 naming the JSON route.
fn csv_only(
    upload: SpectrumUpload,
    json_route: &str,
) -> Result<(String, Vec<(String, String)>), UploadError> {
    match upload {
        SpectrumUpload::Csv { text, query } => Ok((text, query)),
        SpectrumUpload::Json(_) => Err(UploadError::Api(ApiError::UnsupportedMediaType(format!(
            "this route takes a CSV file (Content-Type: text/csv); send a JSON spectrum to {json_route}"
        )))),
    }
}

/// The stored JSON body of a CSV upload: a `measured` spectrum with the metadata of the
/// query string, the values as given in their original unit, and `csv_lines` recording that
/// it came from a file. A bad CSV is reported first, cell by cell.
fn csv_body(text: &str, query: &[(String, String)]) -> Result<Value, UploadError> {
    let samples = parse_csv(text).map_err(|e| UploadError::Csv(Box::new(CsvProblem::new(e))))?;
    let mut body = Map::new();
    let mut condition = Map::new();
    let number = |name: &str, v: &str| -> Result<f64, ApiError> {
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                ApiError::invalid(
                    format!("/query/{name}"),
                    format!("`{v}` is not a finite number"),
                )
            })
    };
    for (k, v) in query {
        match k.as_str() {
            k if CSV_TEXT_PARAMS.contains(&k) || k == "notes" => {
                body.insert(k.into(), Value::String(v.clone()));
            }
            "position_m" => {
                let xs: Vec<&str> = v.split(',').collect();
                if xs.len() != 3 {
                    return Err(ApiError::invalid(
                        "/query/position_m",
                        "must be three numbers x,y,z [m] (deck axes)",
                    )
                    .into());
                }
                let xs = xs
                    .iter()
                    .map(|x| number("position_m", x))
                    .collect::<Result<Vec<f64>, _>>()?;
                body.insert(k.into(), json!(xs));
            }
            "typical" => {
                body.insert(k.into(), Value::Bool(bool_param("typical", Some(v))?));
            }
            "cutter_rpm" | "draught_m" => {
                condition.insert(k.into(), json!(number(k, v)?));
            }
            "soil" | "condition_notes" => {
                let key = if k == "soil" { "soil" } else { "notes" };
                condition.insert(key.into(), Value::String(v.clone()));
            }
            other => {
                return Err(ApiError::invalid(
                    format!("/query/{other}"),
                    "unknown parameter; a CSV upload takes name, quantity, metric, unit, direction, measurement_point, vessel_id, position_m, cutter_rpm, soil, draught_m, condition_notes, date, source, author, notes, typical",
                )
                .into())
            }
        }
    }
    if !condition.is_empty() {
        body.insert("condition".into(), Value::Object(condition));
    }
    body.insert("kind".into(), "measured".into());
    body.insert("csv_lines".into(), json!(samples.frequency_hz.len()));
    body.insert("frequency_hz".into(), json!(samples.frequency_hz));
    body.insert("value".into(), json!(samples.value));
    Ok(Value::Object(body))
}

/// Points the body's pointers of a CSV upload at the query parameter they came from.
fn csv_pointers(e: AppError) -> AppError {
    let AppError::Invalid(mut e) = e else {
        return e;
    };
    for f in &mut e.errors {
        let mut segs = f.pointer.trim_start_matches('/').split('/');
        let first = segs.next().unwrap_or("");
        let name = match first {
            "condition" => match segs.next() {
                Some("notes") => "condition_notes",
                Some(s) => s,
                None => first,
            },
            "frequency_hz" | "value" => "csv",
            _ => first,
        };
        f.pointer = if name == "csv" {
            "/csv".into()
        } else {
            format!("/query/{name}")
        };
    }
    AppError::Invalid(e)
}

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
#[utoipa::path(post, path = "/spectra", tag = "spectra", params(CsvUploadParams),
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

/// Store a new measured spectrum from a CSV file (revision 1): the CSV upload of
/// `POST /spectra`, with its required metadata declared required.
///
/// The file and its metadata as for `POST /spectra` with `Content-Type: text/csv`; stored as
/// the equivalent JSON `measured` body. A bad file is a 422 naming each bad cell by `line`,
/// `column` and `column_name`; nothing is stored.
#[utoipa::path(post, path = "/spectra/csv", tag = "spectra", params(CsvOnlyParams),
    request_body(description = "A measured spectrum as CSV (header row; frequency and value columns)",
        content((String = "text/csv", example = json!(CSV_EXAMPLE)))),
    responses(
        (status = 201, description = "Stored", body = SpectrumResource,
            headers(("Location" = String, description = "URL of the new spectrum"))),
        (status = 400, description = "A malformed query parameter (e.g. `typical` neither true nor false)", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not CSV", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid metadata (`Problem`), or a bad CSV file (`CsvProblem`, by line and column)",
            body = UploadProblem, content_type = "application/problem+json"),
    ))]
pub async fn create_spectrum_csv(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    upload: SpectrumUpload,
) -> Result<impl IntoResponse, UploadError> {
    let (text, query) = csv_only(upload, "/api/v1/spectra")?;
    let body = csv_body(&text, &query)?;
    let r = app::create_spectrum(&st.store, &who, body)
        .await
        .map_err(csv_pointers)?;
    let id = r.id.to_string();
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, format!("/api/v1/spectra/{id}"))],
        Json(SpectrumResource::from(r)),
    ))
}

/// Replace a spectrum by a measured spectrum from a CSV file: a new immutable revision, as
/// `PUT /spectra/{id}` with `Content-Type: text/csv`, its required metadata declared required.
#[utoipa::path(put, path = "/spectra/{id}/csv", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), CsvOnlyParams),
    request_body(description = "A measured spectrum as CSV (header row; frequency and value columns)",
        content((String = "text/csv", example = json!(CSV_EXAMPLE)))),
    responses(
        (status = 200, description = "The new revision", body = SpectrumResource),
        (status = 400, description = "A malformed query parameter (e.g. `typical` neither true nor false)", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such spectrum", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The spectrum is archived", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not CSV", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid metadata (`Problem`), or a bad CSV file (`CsvProblem`, by line and column)",
            body = UploadProblem, content_type = "application/problem+json"),
    ))]
pub async fn put_spectrum_csv(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
    upload: SpectrumUpload,
) -> Result<Json<SpectrumResource>, UploadError> {
    let (text, query) = csv_only(upload, &format!("/api/v1/spectra/{id}"))?;
    let body = csv_body(&text, &query)?;
    let r = app::revise_spectrum(&st.store, &who, &st.spectra, &id, body)
        .await
        .map_err(csv_pointers)?;
    Ok(Json(r.into()))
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
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), CsvUploadParams),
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

/// The frequency grid and the measure of a samples request.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct SamplesParams {
    /// Frequencies [Hz], comma-separated, each ≥ 0 (at most 20,000). Or give `start`, `stop`
    /// and `points`.
    #[param(example = "0.05,0.1,0.2")]
    pub frequency_hz: Option<String>,
    /// First frequency of a range [Hz].
    #[param(value_type = Option<f64>)]
    pub start: Option<String>,
    /// Last frequency of a range [Hz].
    #[param(value_type = Option<f64>)]
    pub stop: Option<String>,
    /// Number of frequencies of a range (≥ 2, or 1 when start = stop; at most 20,000).
    #[param(value_type = Option<i64>)]
    pub points: Option<String>,
    /// `log` (default; needs start > 0) or `lin`.
    #[param(value_type = Option<analysis::grid::Spacing>)]
    pub spacing: Option<String>,
    /// `displacement`, `velocity` or `acceleration` (default: the spectrum's own; wave
    /// elevation for a sea state).
    #[param(value_type = Option<analysis::spectra::Quantity>)]
    pub quantity: Option<String>,
    /// DOF of a vessel response: surge, sway, heave, roll, pitch or yaw (required there).
    #[param(value_type = Option<crate::views::DofName>)]
    pub dof: Option<String>,
    /// Revision (default the latest).
    #[param(value_type = Option<i64>, minimum = 1)]
    pub revision: Option<String>,
}

/// The band and the measure of a statistics request.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct StatisticsParams {
    /// Lower edge of the band [Hz] (default: 0 for a sea state, the first RAO frequency for a
    /// vessel response, the first sample of a measured spectrum).
    #[param(value_type = Option<f64>)]
    pub min_hz: Option<String>,
    /// Upper edge [Hz] (default: 2 for a sea state, the last RAO frequency, the last sample).
    #[param(value_type = Option<f64>)]
    pub max_hz: Option<String>,
    /// `displacement`, `velocity` or `acceleration` (default: the spectrum's own).
    #[param(value_type = Option<analysis::spectra::Quantity>)]
    pub quantity: Option<String>,
    /// DOF of a vessel response (required there).
    #[param(value_type = Option<crate::views::DofName>)]
    pub dof: Option<String>,
    /// Revision (default the latest).
    #[param(value_type = Option<i64>, minimum = 1)]
    pub revision: Option<String>,
}

fn revision_param(v: Option<&str>) -> ApiResult<Option<i64>> {
    v.map(|s| match s.parse::<i64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(ApiError::invalid(
            "/query/revision",
            "must be an integer ≥ 1",
        )),
    })
    .transpose()
}

fn quantity_param(v: Option<&str>) -> ApiResult<Option<Quantity>> {
    v.map(|s| match s {
        "displacement" => Ok(Quantity::Displacement),
        "velocity" => Ok(Quantity::Velocity),
        "acceleration" => Ok(Quantity::Acceleration),
        _ => Err(ApiError::invalid(
            "/query/quantity",
            "must be displacement, velocity or acceleration",
        )),
    })
    .transpose()
}

fn dof_param(v: Option<&str>) -> ApiResult<Option<usize>> {
    v.map(|s| {
        DOF_NAMES.iter().position(|d| *d == s).ok_or_else(|| {
            ApiError::invalid(
                "/query/dof",
                "must be one of surge, sway, heave, roll, pitch, yaw",
            )
        })
    })
    .transpose()
}

/// Highest frequency sampled or integrated [Hz]: above any structural vibration of a ship
/// (vibration meters stop at 10 kHz), and low enough that ω⁴ S stays finite.
const MAX_HZ: f64 = 1e5;

fn hz_param(name: &str, v: Option<&str>) -> ApiResult<Option<f64>> {
    v.map(|s| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| (0.0..=MAX_HZ).contains(x))
            .ok_or_else(|| {
                ApiError::invalid(
                    format!("/query/{name}"),
                    format!("must be a frequency from 0 to {MAX_HZ} Hz"),
                )
            })
    })
    .transpose()
}

/// The grid of a samples request within [`MAX_HZ`].
fn bounded_grid(p: &SamplesParams) -> ApiResult<Vec<f64>> {
    let f = grid_param(p)?;
    if let Some(i) = f.iter().position(|x| *x > MAX_HZ) {
        let pointer = if p.frequency_hz.is_some() {
            format!("/query/frequency_hz/{i}")
        } else {
            "/query/stop".into()
        };
        return Err(ApiError::invalid(
            pointer,
            format!("frequencies must be ≤ {MAX_HZ} Hz"),
        ));
    }
    Ok(f)
}

/// The grid of a samples request, by the rules of a job's grid (`analysis::grid`), its
/// errors pointing at the query parameters.
fn grid_param(p: &SamplesParams) -> ApiResult<Vec<f64>> {
    let range = p.start.is_some() || p.stop.is_some() || p.points.is_some() || p.spacing.is_some();
    let spec = match (&p.frequency_hz, range) {
        (Some(_), true) => {
            return Err(ApiError::invalid(
                "/query/frequency_hz",
                "give either frequency_hz or start, stop and points, not both",
            ))
        }
        (Some(list), false) => {
            let mut f = Vec::with_capacity(list.len() / 4);
            for (i, x) in list.split(',').enumerate() {
                match x.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => f.push(v),
                    _ => {
                        return Err(ApiError::invalid(
                            format!("/query/frequency_hz/{i}"),
                            format!("`{x}` is not a finite number"),
                        ))
                    }
                }
            }
            // The list rules of `analysis::grid` (1 to MAX_POINTS frequencies, each finite and
            // ≥ 0), checked here without building a pointer per element: a 1,000-frequency
            // list is the hot path, and the pointer is only needed for the one that fails.
            if f.len() > analysis::grid::MAX_POINTS {
                return Err(ApiError::invalid(
                    "/query/frequency_hz",
                    format!(
                        "at most {} frequencies ({} given)",
                        analysis::grid::MAX_POINTS,
                        f.len()
                    ),
                ));
            }
            if let Some(i) = f.iter().position(|x| *x < 0.0) {
                return Err(ApiError::invalid(
                    format!("/query/frequency_hz/{i}"),
                    "frequency must be ≥ 0 Hz",
                ));
            }
            return Ok(f);
        }
        (None, false) => {
            return Err(ApiError::invalid(
                "/query/frequency_hz",
                "give frequency_hz=f1,f2,… or start, stop and points",
            ))
        }
        (None, true) => {
            let mut o = Map::new();
            for (name, v) in [("start", &p.start), ("stop", &p.stop)] {
                let Some(v) = v else {
                    return Err(ApiError::invalid(
                        format!("/query/{name}"),
                        "a range needs start, stop and points",
                    ));
                };
                match v.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => o.insert(name.into(), json!(x)),
                    _ => {
                        return Err(ApiError::invalid(
                            format!("/query/{name}"),
                            format!("`{v}` is not a finite number"),
                        ))
                    }
                };
            }
            let Some(n) = &p.points else {
                return Err(ApiError::invalid(
                    "/query/points",
                    "a range needs start, stop and points",
                ));
            };
            let n = n.trim().parse::<u64>().map_err(|_| {
                ApiError::invalid("/query/points", "must be a whole number of frequencies")
            })?;
            o.insert("points".into(), json!(n));
            if let Some(s) = &p.spacing {
                o.insert("spacing".into(), json!(s));
            }
            Value::Object(o)
        }
    };
    Ok(analysis::grid::parse(&spec, "/query")?)
}

/// The spectrum on a frequency grid.
///
/// Sea states are the PSD of wave elevation in m²/Hz (`S(f) = 2π S(ω)`); a vessel response
/// the PSD of one DOF's motion at its position (`dof` required; rotations in rad²/Hz);
/// measured spectra as measured, in SI. `quantity` converts (`S_v = ω² S_x`, `S_a = ω⁴ S_x`;
/// a line spectrum by ω and ω²). `value` is `null` where the spectrum is not defined (outside
/// an RAO table, between the lines of a measured line spectrum, outside a measured range).
///
/// The `ETag` names the revision sampled (`"r2"`); `If-None-Match` with it answers 304. The
/// latest revision is looked up at most once a second per server process (a revision written
/// through the same process is seen at once, one written through another process within a
/// second); give `revision` for an answer that can never change.
#[utoipa::path(get, path = "/spectra/{id}/samples", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), SamplesParams),
    responses(
        (status = 200, description = "The samples", body = analysis::spectra::SampledSpectrum,
            headers(("ETag" = String, description = "The revision sampled, e.g. `\"r2\"`"))),
        (status = 304, description = "Not modified: `If-None-Match` names the revision that would be sampled"),
        (status = 400, description = "Unknown query parameter", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such spectrum or revision", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A bad parameter (named by `/query/<name>`)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn spectrum_samples(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
    Query(p): Query<SamplesParams>,
    headers: HeaderMap,
) -> ApiResult<Response> {
    let f = bounded_grid(&p)?;
    let quantity = quantity_param(p.quantity.as_deref())?;
    let dof = dof_param(p.dof.as_deref())?;
    let revision = revision_param(p.revision.as_deref())?;
    let (rev, s) = app::sample_spectrum(
        &st.store,
        who.scope(),
        &st.spectra,
        &id,
        revision,
        &f,
        (quantity, dof),
    )
    .await?;
    // Same URL and same revision give the same bytes: the revision is the entity tag.
    let etag = header::HeaderValue::from_str(&format!("\"r{rev}\""))
        .map_err(|e| ApiError::Internal(e.into()))?;
    if headers
        .get(header::IF_NONE_MATCH)
        .is_some_and(|v| v.as_bytes() == etag.as_bytes() || v.as_bytes() == b"*")
    {
        return Ok((StatusCode::NOT_MODIFIED, [(header::ETAG, etag)]).into_response());
    }
    // Sized for the answer (~40 bytes a frequency) instead of growing from axum's default.
    let mut buf = Vec::with_capacity(64 + 48 * s.frequency_hz.len());
    serde_json::to_writer(&mut buf, &s).map_err(|e| ApiError::Internal(e.into()))?;
    Ok((
        [
            (
                header::CONTENT_TYPE,
                header::HeaderValue::from_static("application/json"),
            ),
            (header::ETAG, etag),
        ],
        buf,
    )
        .into_response())
}

/// Spectral moments over a band: m0, m1, m2, m4, rms (√m0), Hs (4√m0), Tz, Tm01, Tp.
///
/// The PSD is integrated by the trapezoid rule, in `quantity` (default the spectrum's own):
/// a sea state or vessel response on 20,000 linearly spaced samples over the band, a measured
/// PSD on its own samples (a measured line spectrum has no moments: 422). The default band is
/// 0–2 Hz for a sea state, the RAO table's frequency range for a vessel response, and the
/// measured range for a measured spectrum; the answer states the band and the sample count.
#[utoipa::path(get, path = "/spectra/{id}/statistics", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), StatisticsParams),
    responses(
        (status = 200, description = "The statistics", body = SpectrumStatistics),
        (status = 400, description = "Unknown query parameter", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such spectrum or revision", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A bad parameter (named by `/query/<name>`)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn spectrum_statistics(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
    Query(p): Query<StatisticsParams>,
) -> ApiResult<Json<SpectrumStatistics>> {
    let min_hz = hz_param("min_hz", p.min_hz.as_deref())?;
    let max_hz = hz_param("max_hz", p.max_hz.as_deref())?;
    let quantity = quantity_param(p.quantity.as_deref())?;
    let dof = dof_param(p.dof.as_deref())?;
    let revision = revision_param(p.revision.as_deref())?;
    let s = app::spectrum_statistics(
        &st.store,
        who.scope(),
        &st.spectra,
        &id,
        revision,
        (min_hz, max_hz),
        (quantity, dof),
    )
    .await?;
    Ok(Json(SpectrumStatistics {
        moments: s.moments,
        quantity: s.quantity,
        unit: s.unit,
        points: s.points,
    }))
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
