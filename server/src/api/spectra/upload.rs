//! The CSV upload of a measured spectrum: its metadata (query parameters), the file read into
//! the equivalent JSON `measured` body, its errors by line and column, and the CSV-only
//! routes (`POST /spectra/csv`, `PUT /spectra/{id}/csv`).

use super::*;

/// A CSV upload's example: a handheld meter's export (`;` and decimal commas).
pub(super) const CSV_EXAMPLE: &str = "Frequency [Hz];Value\n4,0;0,8\n8,0;1,6\n12,5;0,9\n";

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
/// These five are required for a CSV; the rest is [`CsvOptionalParams`], shared with the
/// CSV-only routes' [`CsvRequiredParams`].
#[derive(IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)] // read through `csv_body`; this type only documents the parameters
pub(super) struct CsvUploadParams {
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
}

/// The optional metadata of a CSV upload (where, under which condition, who), on every route
/// that takes a CSV.
#[derive(IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)] // read through `csv_body`; this type only documents the parameters
pub(super) struct CsvOptionalParams {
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

/// The metadata `POST /spectra/csv` and `PUT /spectra/{id}/csv` require: those
/// [`CsvUploadParams`] can only describe as required "there" (a shared JSON-or-CSV operation
/// cannot require them: a JSON body takes none).
#[derive(IntoParams)]
#[into_params(parameter_in = Query)]
#[allow(dead_code)] // read through `csv_body`; this type only documents the parameters
struct CsvRequiredParams {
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
pub(super) fn csv_body(text: &str, query: &[(String, String)]) -> Result<Value, UploadError> {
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
pub(super) fn csv_pointers(e: AppError) -> AppError {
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

/// Store a new measured spectrum from a CSV file (revision 1): the CSV upload of
/// `POST /spectra`, with its required metadata declared required.
///
/// The file and its metadata as for `POST /spectra` with `Content-Type: text/csv`; stored as
/// the equivalent JSON `measured` body. A bad file is a 422 naming each bad cell by `line`,
/// `column` and `column_name`; nothing is stored.
#[utoipa::path(post, path = "/spectra/csv", tag = "spectra", params(CsvRequiredParams, CsvOptionalParams),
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
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), CsvRequiredParams, CsvOptionalParams),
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
