//! The one error type of the HTTP edge: every failure leaves as RFC 9457 problem+json.
//! 5xx are logged with their cause; the client sees only a generic detail.

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Serialize;
use utoipa::ToSchema;

pub const PROBLEM_JSON: &str = "application/problem+json";
const TYPE_BASE: &str = "https://deckvib.dev/problems/";

/// One offending value of a request.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ProblemField {
    /// JSON pointer (RFC 6901) into the request body (or `/query/<name>`, `/header/<name>`).
    #[schema(example = "/mass_kg")]
    pub pointer: String,
    #[schema(example = "must be positive")]
    pub detail: String,
}

/// RFC 9457 problem details.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(example = json!({
    "type": "https://deckvib.dev/problems/invalid-input",
    "title": "Invalid input",
    "status": 422,
    "detail": "invalid input: /mass_kg: must be positive",
    "pointer": "/mass_kg",
    "errors": [{"pointer": "/mass_kg", "detail": "must be positive"}]
}))]
pub struct Problem {
    /// URI of the problem type.
    #[serde(rename = "type")]
    pub type_: String,
    pub title: String,
    pub status: u16,
    pub detail: String,
    /// JSON pointer to the (first) offending field, when there is one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pointer: Option<String>,
    /// Every offending field.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<ProblemField>,
    /// `report-not-ready`: the status of the job that has no report (yet).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub job_status: Option<store::JobStatus>,
}

/// Failures of a request.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The body or a parameter broke a rule of the domain or of the schema (422).
    #[error(transparent)]
    Invalid(#[from] analysis::InputError),
    /// Not parseable at all: malformed JSON, a bad query string (400).
    #[error("{detail}")]
    BadRequest { pointer: String, detail: String },
    /// No key, or a key that is not valid (401, with `WWW-Authenticate: Bearer`).
    #[error("{0}")]
    Unauthorized(String),
    /// A valid key whose role the route does not admit (403).
    #[error("{0}")]
    Forbidden(String),
    #[error("{0}")]
    NotFound(String),
    #[error("{0}")]
    Conflict(String),
    /// The job exists but has no report: it has not succeeded (yet) (409, with its status).
    #[error("{detail}")]
    ReportNotReady {
        detail: String,
        status: store::JobStatus,
    },
    #[error("request body larger than {0} bytes")]
    PayloadTooLarge(usize),
    #[error("{0}")]
    UnsupportedMediaType(String),
    #[error("{0}")]
    MethodNotAllowed(String),
    /// Too many or too large request headers (431).
    #[error("{0}")]
    HeadersTooLarge(String),
    /// Anything we did not expect: logged with its cause, shown as a generic 500.
    #[error("internal error: {0:#}")]
    Internal(anyhow::Error),
}

impl From<store::StoreError> for ApiError {
    fn from(e: store::StoreError) -> Self {
        match e {
            store::StoreError::NotFound => ApiError::NotFound("not found".into()),
            // Unique-key and state conflicts of the store are one kind of answer: 409.
            store::StoreError::Conflict(m) => ApiError::Conflict(m),
            // A rule of the store's (a key's role and organisation): the request's fault.
            store::StoreError::Invalid(m) => ApiError::invalid("", m),
            other => ApiError::Internal(other.into()),
        }
    }
}

impl From<crate::app::AppError> for ApiError {
    fn from(e: crate::app::AppError) -> Self {
        use crate::app::AppError;
        match e {
            AppError::Invalid(e) => ApiError::Invalid(e),
            AppError::NotFound(m) => ApiError::NotFound(m),
            AppError::Conflict(m) => ApiError::Conflict(m),
            AppError::ReportNotReady { detail, status } => {
                ApiError::ReportNotReady { detail, status }
            }
            AppError::Store(e) => ApiError::Internal(e.into()),
        }
    }
}

impl ApiError {
    pub fn bad_request(pointer: impl Into<String>, detail: impl Into<String>) -> Self {
        ApiError::BadRequest {
            pointer: pointer.into(),
            detail: detail.into(),
        }
    }

    pub fn invalid(pointer: impl Into<String>, detail: impl Into<String>) -> Self {
        ApiError::Invalid(analysis::InputError::new(pointer, detail))
    }

    pub fn status(&self) -> StatusCode {
        match self {
            ApiError::Invalid(_) => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::BadRequest { .. } => StatusCode::BAD_REQUEST,
            ApiError::Unauthorized(_) => StatusCode::UNAUTHORIZED,
            ApiError::Forbidden(_) => StatusCode::FORBIDDEN,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::Conflict(_) | ApiError::ReportNotReady { .. } => StatusCode::CONFLICT,
            ApiError::PayloadTooLarge(_) => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::UnsupportedMediaType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ApiError::MethodNotAllowed(_) => StatusCode::METHOD_NOT_ALLOWED,
            ApiError::HeadersTooLarge(_) => StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            ApiError::Internal(_) => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    pub fn to_problem(&self) -> Problem {
        let status = self.status().as_u16();
        let (slug, title) = match self {
            ApiError::Invalid(_) => ("invalid-input", "Invalid input"),
            ApiError::BadRequest { .. } => ("bad-request", "Bad request"),
            ApiError::Unauthorized(_) => ("unauthorized", "Unauthorized"),
            ApiError::Forbidden(_) => ("forbidden", "Forbidden"),
            ApiError::NotFound(_) => ("not-found", "Not found"),
            ApiError::Conflict(_) => ("conflict", "Conflict"),
            ApiError::ReportNotReady { .. } => ("report-not-ready", "Report not ready"),
            ApiError::PayloadTooLarge(_) => ("payload-too-large", "Payload too large"),
            ApiError::UnsupportedMediaType(_) => {
                ("unsupported-media-type", "Unsupported media type")
            }
            ApiError::MethodNotAllowed(_) => ("method-not-allowed", "Method not allowed"),
            ApiError::HeadersTooLarge(_) => (
                "request-header-fields-too-large",
                "Request header fields too large",
            ),
            ApiError::Internal(_) => ("internal", "Internal server error"),
        };
        let (detail, pointer, errors) = match self {
            ApiError::Invalid(e) => (
                e.to_string(),
                e.errors.first().map(|f| f.pointer.clone()),
                e.errors
                    .iter()
                    .map(|f| ProblemField {
                        pointer: f.pointer.clone(),
                        detail: f.detail.clone(),
                    })
                    .collect(),
            ),
            ApiError::BadRequest { pointer, detail } => (
                detail.clone(),
                Some(pointer.clone()),
                vec![ProblemField {
                    pointer: pointer.clone(),
                    detail: detail.clone(),
                }],
            ),
            ApiError::Internal(_) => (
                "the server failed to handle the request; the cause is in its log".to_string(),
                None,
                vec![],
            ),
            ApiError::PayloadTooLarge(_) => (self.to_string(), Some(String::new()), vec![]),
            other => (other.to_string(), None, vec![]),
        };
        Problem {
            type_: format!("{TYPE_BASE}{slug}"),
            title: title.to_string(),
            status,
            detail,
            pointer,
            errors,
            job_status: match self {
                ApiError::ReportNotReady { status, .. } => Some(*status),
                _ => None,
            },
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        if let ApiError::Internal(cause) = &self {
            tracing::error!("internal error: {cause:#}");
        }
        let status = self.status();
        let body = serde_json::to_vec(&self.to_problem()).unwrap_or_default();
        let mut res = (status, body).into_response();
        res.headers_mut()
            .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if let ApiError::Unauthorized(_) = self {
            res.headers_mut().insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"deckvib\""),
            );
        }
        res
    }
}

pub type ApiResult<T> = Result<T, ApiError>;

/// Outermost layer: an error answered outside the API's handlers (the Swagger UI's unknown
/// file, a method a static route does not take) leaves as problem+json like every other.
/// Only bodies that are not already problem+json are replaced.
pub async fn problem_for_bare_errors(res: Response) -> Response {
    let status = res.status();
    if !(status.is_client_error() || status.is_server_error()) {
        return res;
    }
    let is_problem = res
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(PROBLEM_JSON.as_bytes()));
    if is_problem {
        return res;
    }
    let err = match status {
        StatusCode::NOT_FOUND => ApiError::NotFound("no such route".into()),
        StatusCode::METHOD_NOT_ALLOWED => {
            ApiError::MethodNotAllowed("method not allowed on this route".into())
        }
        _ => {
            let mut p = ApiError::bad_request("", "the request was refused").to_problem();
            p.status = status.as_u16();
            p.title = status.canonical_reason().unwrap_or("Error").into();
            p.detail = p.title.clone();
            p.pointer = None;
            p.errors.clear();
            let (mut parts, _) = res.into_parts();
            parts
                .headers
                .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
            parts.headers.remove(header::CONTENT_LENGTH);
            return Response::from_parts(
                parts,
                axum::body::Body::from(serde_json::to_vec(&p).unwrap_or_default()),
            );
        }
    };
    let (parts, _) = res.into_parts();
    let mut out = err.into_response();
    // Keep what the original answer said beyond its body (e.g. `Allow` on a 405).
    for (k, v) in parts.headers.iter() {
        if k != header::CONTENT_TYPE && k != header::CONTENT_LENGTH {
            out.headers_mut().insert(k.clone(), v.clone());
        }
    }
    out
}

// ---- CSV uploads (spectra) --------------------------------------------------------------------

/// One bad cell or row of an uploaded CSV file.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct CsvProblemField {
    /// Always `/csv`: the request body.
    #[schema(example = "/csv")]
    pub pointer: String,
    /// 1-based line of the file (the header is line 1).
    #[schema(example = 7)]
    pub line: u64,
    /// 1-based column.
    #[schema(example = 2)]
    pub column: usize,
    /// The column's header (`""` where there is none).
    #[schema(example = "Value")]
    pub column_name: String,
    #[schema(example = "`1,2x` is not a finite number")]
    pub detail: String,
}

/// RFC 9457 problem details of a rejected CSV upload (422): every bad cell by line and column.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct CsvProblem {
    #[serde(rename = "type")]
    pub type_: String,
    pub title: String,
    pub status: u16,
    pub detail: String,
    /// `/csv`.
    pub pointer: String,
    pub errors: Vec<CsvProblemField>,
}

impl CsvProblem {
    pub fn new(errors: Vec<analysis::spectra::CsvError>) -> Self {
        let detail = format!(
            "invalid CSV: {}",
            errors
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join("; ")
        );
        CsvProblem {
            type_: format!("{TYPE_BASE}invalid-csv"),
            title: "Invalid CSV".into(),
            status: 422,
            detail,
            pointer: "/csv".into(),
            errors: errors
                .into_iter()
                .map(|e| CsvProblemField {
                    pointer: "/csv".into(),
                    line: e.line,
                    column: e.column,
                    column_name: e.column_name,
                    detail: e.detail,
                })
                .collect(),
        }
    }
}

impl IntoResponse for CsvProblem {
    fn into_response(self) -> Response {
        let body = serde_json::to_vec(&self).unwrap_or_default();
        let mut res = (StatusCode::UNPROCESSABLE_ENTITY, body).into_response();
        res.headers_mut()
            .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        res
    }
}

/// The 422 of a spectrum upload: an invalid spectrum (by JSON pointer) or a bad CSV file (by
/// line and column).
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum UploadProblem {
    Invalid(Problem),
    Csv(CsvProblem),
}
