//! HTTP API of deckvib (axum + utoipa): `/api/v1/{cabins,vessels,jobs}`, `/health`,
//! `/openapi.json` (OpenAPI 3.1) and Swagger UI at `/docs`; runs an in-process worker pool so
//! that one command starts everything.
//!
//! Thin main, fat lib: [`Application::build`] binds (port 0 works) and returns the port, so
//! tests run the real server; [`run`] is what `deckvib-server` does.

use std::net::SocketAddr;
use std::sync::Arc;

use axum::extract::{DefaultBodyLimit, State};
use axum::http::StatusCode;
use axum::response::IntoResponse;
use axum::{Json, Router};
use tokio::sync::{watch, Notify};
use utoipa::OpenApi;
use utoipa_axum::{router::OpenApiRouter, routes};

pub mod api;
pub mod app;
pub mod auth;
pub mod cli;
pub mod contract;
pub mod error;
pub mod extract;
pub mod serve;
pub mod spectrum_cache;
pub mod state;
mod strict_json;
pub mod views;
pub mod web;

use error::{ApiError, Problem};

/// Settings of the server.
#[derive(Debug, Clone, clap::Args)]
pub struct Config {
    /// Database URL: `sqlite://file` (created if missing) or `postgres://…`; migrated at
    /// start-up.
    #[arg(
        long,
        env = "DECKVIB_DATABASE_URL",
        default_value = "sqlite://deckvib.db"
    )]
    pub database_url: String,
    /// Address to serve on (port 0 picks a free port).
    #[arg(long, env = "DECKVIB_BIND", default_value = "127.0.0.1:8080")]
    pub bind: SocketAddr,
    /// In-process worker slots (default: the machine's cores; 0 = none, run `deckvib-worker`).
    #[arg(long, env = "DECKVIB_WORKERS")]
    pub workers: Option<usize>,
    /// Largest accepted request body.
    #[arg(long, env = "DECKVIB_BODY_LIMIT_BYTES", default_value_t = 2 * 1024 * 1024)]
    pub body_limit_bytes: usize,
    /// Attempts per job before it fails (a worker that dies costs one).
    #[arg(long, env = "DECKVIB_MAX_ATTEMPTS", default_value_t = 3)]
    pub max_attempts: i64,
    /// Complete a job at once with the stored report of an identical input (same input hash).
    #[arg(long, env = "DECKVIB_REUSE_REPORTS", default_value_t = true, action = clap::ArgAction::Set)]
    pub reuse_reports: bool,
    /// The most urgent priority a supplier's job may ask for (lower runs first; the yard may
    /// use the whole range, -1000 … 1000). A supplier's job without a priority gets this one.
    #[arg(long, env = "DECKVIB_SUPPLIER_MIN_PRIORITY", default_value_t = 0,
          value_parser = clap::value_parser!(i64).range(app::PRIORITY_MIN..=app::PRIORITY_MAX))]
    pub supplier_min_priority: i64,
    #[command(flatten)]
    pub queue: worker::QueueArgs,
}

impl Config {
    /// Defaults (as the command line has them) for `database_url`, bound to `127.0.0.1:0`.
    pub fn for_database(database_url: impl Into<String>) -> Self {
        #[derive(clap::Parser)]
        struct Wrap {
            #[command(flatten)]
            c: Config,
        }
        let mut c = <Wrap as clap::Parser>::parse_from(["deckvib-server"]).c;
        c.database_url = database_url.into();
        c.bind = SocketAddr::from(([127, 0, 0, 1], 0));
        c
    }
}

pub use state::{ApiConfig, AppState, FinishedJobs};

#[derive(OpenApi)]
#[openapi(
    info(
        title = "deckvib",
        description = "Vibration isolation of deck-mounted cabins on working vessels: cabin and vessel specifications with immutable revisions, and analysis jobs (modal, transmissibility, NSM sizing, nonlinear transmissibility) run by a durable queue. SI units; field names carry the unit. Errors are RFC 9457 problem+json with a JSON pointer to the offending field.",
        license(name = "MIT", identifier = "MIT")
    ),
    servers((url = "/", description = "this server")),
    tags(
        (name = "cabins", description = "Cabin specifications (rigid body on mounts), with revisions"),
        (name = "vessels", description = "Vessel specifications, with revisions"),
        (name = "jobs", description = "Analysis jobs and their reports"),
        (name = "spectra", description = "Excitation spectra (sea states, vessel responses, measured deck vibration) with provenance and revisions; samples and statistics"),
        (name = "access", description = "Who am I, organisations and API keys. Keys are sent as `Authorization: Bearer <key>`; each operation's `security` names the roles it admits. A server bound to loopback with no keys in its database serves every request without a key as the single local engineer"),
        (name = "meta", description = "Health")
    ),
    components(schemas(
        Problem,
        analysis::FieldError,
        views::DofName
    ))
)]
struct ApiDoc;

/// `GET /health`: the server and its database answer.
#[utoipa::path(get, path = "/health", tag = "meta",
    responses(
        (status = 200, description = "Healthy", body = views::Health),
        (status = 503, description = "The database does not answer", body = Problem, content_type = "application/problem+json"),
    ))]
async fn health(State(st): State<AppState>) -> axum::response::Response {
    match st.store.ping().await {
        Ok(()) => Json(views::Health {
            status: "ok".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            database: "ok".into(),
            workers: st.cfg.workers,
        })
        .into_response(),
        Err(e) => {
            tracing::error!("health check: database error: {e}");
            let mut p = ApiError::Internal(anyhow::anyhow!("database")).to_problem();
            p.status = 503;
            p.title = "Service unavailable".into();
            p.detail = "the database does not answer".into();
            p.type_ = "https://deckvib.dev/problems/unavailable".into();
            let mut res = (
                StatusCode::SERVICE_UNAVAILABLE,
                serde_json::to_vec(&p).unwrap_or_default(),
            )
                .into_response();
            res.headers_mut().insert(
                axum::http::header::CONTENT_TYPE,
                axum::http::HeaderValue::from_static(error::PROBLEM_JSON),
            );
            res
        }
    }
}

fn api_router() -> (Router<AppState>, utoipa::openapi::OpenApi) {
    let v1 = OpenApiRouter::new()
        .merge(api::specs::router())
        .merge(api::jobs::router())
        .merge(api::report_html::router())
        .merge(api::excitation::router())
        .merge(api::spectra::router())
        .merge(api::access::router());
    // Each kind's request and result schemas come from the kind itself (the registry).
    let mut doc = ApiDoc::openapi();
    contract::add_kind_schemas(doc.components.get_or_insert_with(Default::default));
    OpenApiRouter::with_openapi(doc)
        .routes(routes!(health))
        .nest("/api/v1", v1)
        .split_for_parts()
}

/// The OpenAPI 3.1 document the server serves at `/openapi.json`: what utoipa derives, with
/// the contract's last pass ([`contract::finish`]: discriminated unions, the typed job
/// request and report, links).
pub fn openapi() -> serde_json::Value {
    let doc = serde_json::to_value(api_router().1).expect("the OpenAPI document serialises");
    contract::finish(doc)
}

/// The document as checked in at `openapi/openapi.json` (pretty, trailing newline).
pub fn openapi_json() -> String {
    let mut s = serde_json::to_string_pretty(&openapi()).expect("the OpenAPI document serialises");
    s.push('\n');
    s
}

/// The whole HTTP application over `state`.
pub fn router(state: AppState) -> Router {
    let limit = state.cfg.body_limit_bytes;
    let (api, _) = api_router();
    // Every routed API request passes the route table (a route layer: an unknown path stays
    // a 404, not a 401).
    let gate = auth::Gate {
        store: state.store.clone(),
        auth: state.auth.clone(),
    };
    let api = api.route_layer(axum::middleware::from_fn_with_state(gate, auth::authorize));
    // The UI validates nothing itself: with `validatorUrl` unset it would send the document
    // to swagger.io's online validator from every browser that opens it on a real host.
    let swagger: Router = utoipa_swagger_ui::SwaggerUi::new("/docs")
        .external_url_unchecked("/openapi.json", openapi())
        .config(utoipa_swagger_ui::Config::from("/openapi.json").validator_url("none"))
        .into();
    let app = api
        .fallback(|| async { ApiError::NotFound("no such route".into()) })
        .method_not_allowed_fallback(|| async {
            ApiError::MethodNotAllowed("method not allowed on this route".into())
        })
        // JsonBody enforces the limit itself (and answers 413 after draining the body).
        .layer(DefaultBodyLimit::disable())
        .layer(axum::Extension(extract::BodyLimit(limit)));
    // Per-request spans cost ~15 % of GET throughput: only when the log filter wants them
    // (e.g. DECKVIB_LOG=info,tower_http=debug).
    let app = if tracing::enabled!(target: "tower_http::trace::on_response", tracing::Level::DEBUG)
    {
        app.layer(tower_http::trace::TraceLayer::new_for_http())
    } else {
        app
    };
    // gzip or brotli when the client's Accept-Encoding asks (reports are large: a
    // 300-frequency transmissibility report is about 1 MB of JSON, the vendored Vega builds
    // 0.8 MB); tower-http leaves tiny bodies, images and event streams alone and sets
    // Vary: accept-encoding.
    app.with_state(state)
        .merge(swagger)
        .merge(web::router())
        .layer(axum::middleware::map_response(
            error::problem_for_bare_errors,
        ))
        .layer(axum::middleware::from_fn(serve::header_limits))
        .layer(tower_http::compression::CompressionLayer::new())
}

/// A bound, ready server (and its worker pool), not yet serving.
pub struct Application {
    listener: tokio::net::TcpListener,
    router: Router,
    store: store::Store,
    pool: Option<(worker::PoolConfig, Arc<Notify>)>,
    port: u16,
    /// Turns true when the server starts to stop: requests waiting for a job answer at once.
    stopping: watch::Sender<bool>,
}

impl Application {
    /// Opens and migrates the database, builds the router and binds `config.bind`.
    pub async fn build(config: Config) -> anyhow::Result<Self> {
        let store =
            store::Store::open_with(&config.database_url, config.queue.store_options()).await?;
        let mode = auth::mode_at_start(&store, config.bind).await?;
        let workers = config
            .workers
            .unwrap_or_else(worker::config::default_workers);
        let notify = Arc::new(Notify::new());
        let (stopping, stopping_rx) = watch::channel(false);
        let state = AppState {
            store: store.clone(),
            notify: notify.clone(),
            stopping: stopping_rx,
            cfg: Arc::new(ApiConfig {
                max_attempts: config.max_attempts.max(1),
                reuse_reports: config.reuse_reports,
                supplier_min_priority: config.supplier_min_priority,
                body_limit_bytes: config.body_limit_bytes,
                workers,
            }),
            finished_jobs: Arc::default(),
            spectra: Arc::default(),
            auth: Arc::new(auth::Auth::new(mode)),
        };
        let listener = tokio::net::TcpListener::bind(config.bind).await?;
        let port = listener.local_addr()?.port();
        let pool = (workers > 0).then(|| (config.queue.pool_config(workers), notify));
        Ok(Application {
            listener,
            router: router(state),
            store,
            pool,
            port,
            stopping,
        })
    }

    pub fn port(&self) -> u16 {
        self.port
    }

    pub fn store(&self) -> &store::Store {
        &self.store
    }

    /// Serves until `shutdown` resolves; then stops accepting, lets open requests finish,
    /// stops the pool (finishing or releasing its jobs) and closes the database.
    pub async fn run_until(
        self,
        shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    ) -> anyhow::Result<()> {
        let (stop_tx, stop_rx) = watch::channel(false);
        let pool = self.pool.map(|(cfg, notify)| {
            tracing::info!(slots = cfg.slots, worker = %cfg.worker_id, "in-process worker pool");
            tokio::spawn(worker::run_pool(self.store.clone(), cfg, notify, stop_rx))
        });
        tracing::info!(addr = %self.listener.local_addr()?, "deckvib-server listening");
        let mut http_stop = stop_tx.subscribe();
        let serve = serve::serve(self.listener, self.router, async move {
            let _ = http_stop.wait_for(|s| *s).await;
        });
        let stopping = self.stopping;
        let trigger = tokio::spawn(async move {
            shutdown.await;
            let _ = stopping.send(true);
            let _ = stop_tx.send(true);
        });
        serve.await?;
        trigger.abort();
        if let Some(p) = pool {
            p.await??;
        }
        self.store.close().await;
        tracing::info!("deckvib-server stopped");
        Ok(())
    }
}

/// `deckvib-server`: serve until SIGTERM/SIGINT.
pub async fn run(config: Config) -> anyhow::Result<()> {
    let app = Application::build(config).await?;
    app.run_until(worker::shutdown_signal()).await
}
