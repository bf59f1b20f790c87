//! Request extractors whose rejections are problem+json with JSON pointers.

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{FromRequest, FromRequestParts, Request};
use axum::http::{header, request::Parts};
use serde::de::DeserializeOwned;

use crate::error::ApiError;

/// The JSON body as a `serde_json::Value`: checks the content type (415), the size limit
/// (413, from `DefaultBodyLimit`) and the syntax (400). Typed parsing happens in the handler
/// (with [`analysis::error::from_value`]) so every schema error carries a pointer.
pub struct JsonBody(pub serde_json::Value);

impl<S: Send + Sync> FromRequest<S> for JsonBody {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let ct = req
            .headers()
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .unwrap_or("");
        let essence = ct.split(';').next().unwrap_or("").trim().to_ascii_lowercase();
        let is_json = essence == "application/json"
            || (essence.starts_with("application/") && essence.ends_with("+json"));
        if !is_json {
            return Err(ApiError::UnsupportedMediaType(if ct.is_empty() {
                "missing Content-Type: send application/json".into()
            } else {
                format!("Content-Type `{ct}` is not accepted: send application/json")
            }));
        }
        let limit = req
            .extensions()
            .get::<BodyLimit>()
            .map(|l| l.0)
            .unwrap_or(usize::MAX);
        let bytes = match Bytes::from_request(req, state).await {
            Ok(b) => b,
            Err(BytesRejection::FailedToBufferBody(e)) => {
                let too_large = std::error::Error::source(&e)
                    .map(|s| s.to_string().contains("length limit"))
                    .unwrap_or(false)
                    || e.to_string().contains("length limit");
                return Err(if too_large {
                    ApiError::PayloadTooLarge(limit)
                } else {
                    ApiError::bad_request("", format!("cannot read the request body: {e}"))
                });
            }
            Err(e) => return Err(ApiError::bad_request("", format!("cannot read the request body: {e}"))),
        };
        if bytes.len() > limit {
            return Err(ApiError::PayloadTooLarge(limit));
        }
        let value: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| {
            ApiError::bad_request("", format!("malformed JSON at line {} column {}: {e}", e.line(), e.column()))
        })?;
        Ok(JsonBody(value))
    }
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
    // Parse into a string map first, then type it through serde_json so the error names the field.
    let mut map = serde_json::Map::new();
    for pair in q.split('&').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once('=').unwrap_or((pair, ""));
        let k = percent_decode(k);
        let v = percent_decode(v);
        let value = match v.parse::<i64>() {
            Ok(n) if k == "limit" || k == "revision" => serde_json::Value::from(n),
            _ => match v.as_str() {
                "true" | "false" if k.starts_with("include") => serde_json::Value::Bool(v == "true"),
                _ => serde_json::Value::String(v),
            },
        };
        map.insert(k, value);
    }
    analysis::error::from_value::<T>(&serde_json::Value::Object(map), "/query").map_err(|e| {
        let f = e.errors.into_iter().next();
        let (p, d) = f.map(|f| (f.pointer, f.detail)).unwrap_or_default();
        ApiError::bad_request(p, format!("bad query parameter: {d}"))
    })
}

fn percent_decode(s: &str) -> String {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'+' => out.push(b' '),
            b'%' if i + 2 < bytes.len() + 0 && i + 2 <= bytes.len() - 1 => {
                match u8::from_str_radix(&s[i + 1..i + 3], 16) {
                    Ok(b) => {
                        out.push(b);
                        i += 2;
                    }
                    Err(_) => out.push(b'%'),
                }
            }
            b => out.push(b),
        }
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}
