//! The engineering department's web forms: `GET /` and `GET /assets/{file}`, files embedded in
//! the binary (no CDN). `app.js` is compiled from the TypeScript in `web/src/` (a client typed
//! by the OpenAPI document) and committed, so building the server never needs node; the Vega
//! builds and openapi-fetch are vendored copies pinned by `web/package-lock.json`. The pages
//! speak only the public API, as a supplier's integration does; they are not part of the API,
//! so not in the OpenAPI document.

use axum::extract::Path;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;

use crate::error::ApiError;

/// `(name, content type, bytes)` of every asset.
const ASSETS: &[(&str, &str, &[u8])] = &[
    (
        "app.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../assets/app.js"),
    ),
    (
        "app.css",
        "text/css; charset=utf-8",
        include_bytes!("../assets/app.css"),
    ),
    (
        "favicon.svg",
        "image/svg+xml",
        include_bytes!("../assets/favicon.svg"),
    ),
    (
        "vendor/openapi-fetch.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../assets/vendor/openapi-fetch.js"),
    ),
    (
        "vendor/vega.min.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../assets/vendor/vega.min.js"),
    ),
    (
        "vendor/vega-lite.min.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../assets/vendor/vega-lite.min.js"),
    ),
    (
        "vendor/vega-embed.min.js",
        "text/javascript; charset=utf-8",
        include_bytes!("../assets/vendor/vega-embed.min.js"),
    ),
];

const INDEX: &str = include_str!("../assets/index.html");

/// An asset's ETag: FNV-1a of its bytes, computed once (assets change only with the binary).
fn etag(i: usize) -> &'static str {
    static TAGS: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    &TAGS.get_or_init(|| {
        ASSETS
            .iter()
            .map(|(_, _, b)| {
                let h = b.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, x| {
                    (h ^ u64::from(*x)).wrapping_mul(0x0100_0000_01b3)
                });
                format!("\"{h:016x}\"")
            })
            .collect()
    })[i]
}

pub(crate) fn router<S: Clone + Send + Sync + 'static>() -> Router<S> {
    Router::new()
        .route("/", get(index))
        .route("/assets/{*file}", get(asset))
}

/// `GET /`: the forms' single page (it routes by the URL fragment).
async fn index() -> Response {
    (
        [
            (header::CACHE_CONTROL, HeaderValue::from_static("no-cache")),
            (
                header::CONTENT_SECURITY_POLICY,
                // Everything from this server; Vega compiles expressions with `new Function`
                // unless its interpreter is used, which the page does (no 'unsafe-eval').
                HeaderValue::from_static(
                    "default-src 'self'; img-src 'self' data: blob:; style-src 'self' 'unsafe-inline'",
                ),
            ),
        ],
        axum::response::Html(INDEX),
    )
        .into_response()
}

/// `GET /assets/{file}`: an embedded asset, with an ETag (304 on `If-None-Match`).
async fn asset(Path(file): Path<String>, headers: HeaderMap) -> Result<Response, ApiError> {
    let Some(i) = ASSETS.iter().position(|(n, _, _)| *n == file) else {
        return Err(ApiError::NotFound(format!("no asset `{file}`")));
    };
    let (_, ctype, bytes) = ASSETS[i];
    let tag = etag(i);
    if headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|t| t.trim() == tag))
    {
        return Ok((StatusCode::NOT_MODIFIED, [(header::ETAG, tag)]).into_response());
    }
    Ok((
        [
            (header::CONTENT_TYPE, ctype),
            (header::ETAG, tag),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        bytes,
    )
        .into_response())
}
