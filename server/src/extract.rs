//! Request extractors whose rejections are problem+json with JSON pointers.

use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::{header, request::Parts};
use futures::StreamExt;
use serde::de::DeserializeOwned;

use crate::error::ApiError;

/// The JSON body as a `serde_json::Value`: checks the content type (415), the size limit
/// (413, from `DefaultBodyLimit`) and the syntax (400). Typed parsing happens in the handler
/// (with [`analysis::error::from_value`]) so every schema error carries a pointer.
pub struct JsonBody(pub serde_json::Value);

/// How far past the limit a body is still read (and dropped) to answer 413 cleanly.
const DRAIN_FACTOR: usize = 8;

/// The request's `Content-Type` as sent, and its media type in lower case without
/// parameters (`text/csv; charset=utf-8` → `text/csv`).
fn content_type(req: &Request) -> (String, String) {
    let ct = req
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    let essence = ct
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    (ct, essence)
}

impl<S: Send + Sync> FromRequest<S> for JsonBody {
    type Rejection = ApiError;

    async fn from_request(req: Request, _state: &S) -> Result<Self, Self::Rejection> {
        let (ct, essence) = content_type(&req);
        let is_json = essence == "application/json"
            || (essence.starts_with("application/") && essence.ends_with("+json"));
        if !is_json {
            return Err(ApiError::UnsupportedMediaType(if ct.is_empty() {
                "missing Content-Type: send application/json".into()
            } else {
                format!("Content-Type `{ct}` is not accepted: send application/json")
            }));
        }
        let bytes = read_limited(req).await?;
        let value = crate::strict_json::from_slice(&bytes).map_err(|e| match e {
            crate::strict_json::StrictError::Duplicate { pointer, key } => ApiError::bad_request(
                &pointer,
                format!("duplicate key `{key}`: each key may appear once in an object"),
            ),
            crate::strict_json::StrictError::Syntax(e) => ApiError::bad_request(
                "",
                format!(
                    "malformed JSON at line {} column {}: {e}",
                    e.line(),
                    e.column()
                ),
            ),
        })?;
        Ok(JsonBody(value))
    }
}

/// Reads a whole body within the configured limit (413 past it).
async fn read_limited(req: Request) -> Result<Bytes, ApiError> {
    let limit = req
        .extensions()
        .get::<BodyLimit>()
        .map(|l| l.0)
        .unwrap_or(usize::MAX);
    let declared = req
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<usize>().ok());
    // Past the limit the rest of a body is read and dropped (up to DRAIN_FACTOR × limit), so
    // the client has sent it all and reads the 413 instead of a reset connection.
    let drain_cap = limit.saturating_mul(DRAIN_FACTOR);
    if declared.is_some_and(|n| n > drain_cap) {
        return Err(ApiError::PayloadTooLarge(limit));
    }
    let mut stream = req.into_body().into_data_stream();
    let mut buf = Vec::with_capacity(declared.unwrap_or(0).min(limit));
    let mut seen = 0usize;
    while let Some(chunk) = stream.next().await {
        let chunk = chunk
            .map_err(|e| ApiError::bad_request("", format!("cannot read the request body: {e}")))?;
        seen += chunk.len();
        if seen <= limit {
            buf.extend_from_slice(&chunk);
        } else if seen > drain_cap {
            break;
        }
    }
    if seen > limit {
        return Err(ApiError::PayloadTooLarge(limit));
    }
    Ok(Bytes::from(buf))
}

/// The configured body limit, put into request extensions by the router (for the message).
#[derive(Debug, Clone, Copy)]
pub struct BodyLimit(pub usize);

/// Query parameters; a bad one is a 400 naming `/query/<name>` when serde says which.
pub struct Query<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequestParts<S> for Query<T> {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, Self::Rejection> {
        let q = parts.uri.query().unwrap_or("");
        let de = serde_urlencoded_de(q);
        de.map(Query)
    }
}

fn serde_urlencoded_de<T: DeserializeOwned>(q: &str) -> Result<T, ApiError> {
    // Every value is a string; handlers parse numbers themselves (with a pointer).
    let mut map = serde_json::Map::new();
    for pair in q.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        map.insert(
            percent_decode(k),
            serde_json::Value::String(percent_decode(v)),
        );
    }
    analysis::error::from_value::<T>(&serde_json::Value::Object(map), "/query").map_err(|e| {
        let f = e.errors.into_iter().next();
        let (p, d) = f.map(|f| (f.pointer, f.detail)).unwrap_or_default();
        ApiError::bad_request(p, format!("bad query parameter: {d}"))
    })
}

fn hex(b: u8) -> Option<u8> {
    (b as char).to_digit(16).map(|d| d as u8)
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < bytes.len() => match (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                (Some(h), Some(l)) => {
                    out.push(h * 16 + l);
                    i += 2;
                }
                _ => out.push(b'%'),
            },
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Parses an optional integer query parameter within `[min, max]`.
pub fn int_param(
    name: &str,
    v: Option<&str>,
    default: i64,
    min: i64,
    max: i64,
) -> Result<i64, ApiError> {
    match v {
        None => Ok(default),
        Some(s) => match s.parse::<i64>() {
            Ok(n) if (min..=max).contains(&n) => Ok(n),
            _ => Err(ApiError::bad_request(
                format!("/query/{name}"),
                format!("`{name}` must be an integer from {min} to {max}"),
            )),
        },
    }
}

/// Checks an optional `cursor` query parameter: a `next_cursor` the server gave (an id);
/// anything else is a 400, not an empty page.
pub fn cursor_param(
    v: Option<String>,
    valid: impl Fn(&str) -> bool,
) -> Result<Option<String>, ApiError> {
    match v {
        Some(c) if !valid(&c) => Err(ApiError::bad_request(
            "/query/cursor",
            "`cursor` must be a `next_cursor` of a previous page",
        )),
        other => Ok(other),
    }
}

/// Parses an optional boolean query parameter (`true`/`false`, `1`/`0`; an empty value is a
/// 400 like any other non-boolean).
pub fn bool_param(name: &str, v: Option<&str>) -> Result<bool, ApiError> {
    match v {
        None | Some("false") | Some("0") => Ok(false),
        Some("true") | Some("1") => Ok(true),
        Some(_) => Err(ApiError::bad_request(
            format!("/query/{name}"),
            format!("`{name}` must be true or false"),
        )),
    }
}

// ---- spectrum bodies (JSON or CSV) ------------------------------------------------------------

/// A spectrum upload: JSON (`application/json`) or a CSV file (`text/csv`) with its metadata
/// in the query string (`raw_query`, decoded pairs in order).
pub enum SpectrumUpload {
    Json(serde_json::Value),
    Csv {
        text: String,
        query: Vec<(String, String)>,
    },
}

impl<S: Send + Sync> FromRequest<S> for SpectrumUpload {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let (ct, essence) = content_type(&req);
        let query: Vec<(String, String)> = req
            .uri()
            .query()
            .unwrap_or("")
            .split('&')
            .filter(|p| !p.is_empty())
            .map(|pair| {
                let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
                (percent_decode(k), percent_decode(v))
            })
            .collect();
        if essence != "text/csv" {
            // The query string holds a CSV upload's metadata; with JSON they would be silently
            // ignored, so a client that put them there (and not in the body) hears of it.
            if let Some((k, _)) = query.first() {
                return Err(ApiError::invalid(
                    format!("/query/{k}"),
                    "query parameters are the metadata of a CSV upload (Content-Type: text/csv); a JSON spectrum carries them in its body",
                ));
            }
            return JsonBody::from_request(req, state)
                .await
                .map(|b| SpectrumUpload::Json(b.0))
                .map_err(|e| match e {
                    ApiError::UnsupportedMediaType(_) => ApiError::UnsupportedMediaType(format!(
                        "Content-Type `{ct}` is not accepted: send application/json or text/csv"
                    )),
                    other => other,
                });
        }
        let bytes = read_limited(req).await?;
        // Meters export Latin-1 now and then (a `°` or `µ` in a header); the numbers are ASCII
        // either way, so a lossy decode loses nothing that is read.
        let text = String::from_utf8_lossy(&bytes).into_owned();
        Ok(SpectrumUpload::Csv { text, query })
    }
}
