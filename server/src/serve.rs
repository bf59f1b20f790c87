//! The HTTP/1 connection loop (what `axum::serve` does with axum's `http1` feature, the only
//! protocol it serves here), with hyper's header
//! limits raised above the service's own, so that a request with too many or too large
//! headers is answered by the service — a problem+json 431 ([`header_limits`]) — and not by
//! hyper with a bare 431 and no body. `axum::serve` offers no way to set hyper's limits.
//!
//! Graceful shutdown as `axum::serve`'s: on the stop signal no connection is accepted any
//! more, each open one finishes its request in flight and closes, and `serve` returns when
//! all have.

use std::future::Future;
use std::time::Duration;

use axum::body::Body;
use axum::extract::Request;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use axum::Router;
use hyper::body::Incoming;
use hyper::server::conn::http1;
use hyper_util::rt::TokioIo;
use hyper_util::service::TowerToHyperService;
use tokio::net::TcpListener;
use tokio::sync::watch;
use tower::ServiceExt;

use crate::error::ApiError;

/// Headers a request may carry (as hyper's default).
pub const MAX_HEADERS: usize = 100;
/// Bytes of all header names and values together.
pub const MAX_HEADER_BYTES: usize = 32 * 1024;
/// hyper's own limits, far above the service's: past these hyper still answers by itself.
const HYPER_MAX_HEADERS: usize = 1_000;
const HYPER_MAX_BUF_BYTES: usize = 1 << 20;

/// Refuses a request whose headers break [`MAX_HEADERS`] or [`MAX_HEADER_BYTES`] (431,
/// problem+json naming the limit). A middleware on the whole router.
pub async fn header_limits(req: Request, next: Next) -> Response {
    let count = req.headers().len();
    let bytes: usize = req
        .headers()
        .iter()
        .map(|(k, v)| k.as_str().len() + v.len())
        .sum();
    if count > MAX_HEADERS {
        return ApiError::HeadersTooLarge(format!(
            "{count} request headers; at most {MAX_HEADERS} are accepted"
        ))
        .into_response();
    }
    if bytes > MAX_HEADER_BYTES {
        return ApiError::HeadersTooLarge(format!(
            "{bytes} bytes of request headers; at most {MAX_HEADER_BYTES} are accepted"
        ))
        .into_response();
    }
    next.run(req).await
}

/// Serves `router` on `listener` until `stop` resolves, then drains the open connections.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    stop: impl Future<Output = ()> + Send + 'static,
) -> std::io::Result<()> {
    let (stop_tx, stop_rx) = watch::channel(false);
    tokio::spawn(async move {
        stop.await;
        let _ = stop_tx.send(true);
    });
    // Each connection task holds a clone; `closed()` resolves when the last is dropped.
    let (open_tx, open_rx) = watch::channel(());
    let mut stopping = stop_rx.clone();
    loop {
        let accepted = tokio::select! {
            a = listener.accept() => a,
            _ = stopping.wait_for(|s| *s) => break,
        };
        let stream = match accepted {
            Ok((stream, _)) => stream,
            // Per-connection failures (reset before accept, too many open files): keep serving,
            // after a pause when the process is out of descriptors.
            Err(e) => {
                tracing::warn!("accept failed: {e}");
                if !matches!(
                    e.kind(),
                    std::io::ErrorKind::ConnectionAborted | std::io::ErrorKind::ConnectionReset
                ) {
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        let service = router
            .clone()
            .map_request(|req: Request<Incoming>| req.map(Body::new));
        let service = TowerToHyperService::new(service);
        let mut stop_conn = stop_rx.clone();
        let open = open_rx.clone();
        tokio::spawn(async move {
            let conn = http1::Builder::new()
                .timer(hyper_util::rt::TokioTimer::new())
                // A client that never finishes its headers (slowloris) is cut off.
                .header_read_timeout(Duration::from_secs(30))
                .max_headers(HYPER_MAX_HEADERS)
                .max_buf_size(HYPER_MAX_BUF_BYTES)
                .serve_connection(TokioIo::new(stream), service)
                .with_upgrades();
            let mut conn = std::pin::pin!(conn);
            let mut shutting = false;
            loop {
                tokio::select! {
                    r = conn.as_mut() => {
                        if let Err(e) = r {
                            tracing::trace!("connection ended: {e}");
                        }
                        break;
                    }
                    _ = stop_conn.wait_for(|s| *s), if !shutting => {
                        shutting = true;
                        conn.as_mut().graceful_shutdown();
                    }
                }
            }
            drop(open);
        });
    }
    drop(listener);
    drop(open_rx);
    open_tx.closed().await;
    Ok(())
}
