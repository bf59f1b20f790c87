//! deckvib worker: runs analyses. `analyze` runs one offline; [`pool`] is the queue loop that
//! claims jobs from the database and calls the same [`analysis::run`]. The `deckvib-worker`
//! binary runs [`run`]; the server runs the same pool in-process.

pub mod analyze;
pub mod check;
pub mod config;
pub mod pool;

pub use config::{QueueArgs, WorkerArgs};
pub use pool::{run_pool, JobControl, PoolConfig};

use std::sync::Arc;

/// Installs the `tracing` subscriber: `DECKVIB_LOG` (EnvFilter syntax, default `info`), to stderr.
pub fn init_tracing() {
    let filter = tracing_subscriber::EnvFilter::try_from_env("DECKVIB_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .try_init();
}

/// Resolves after SIGTERM or SIGINT (Ctrl-C).
pub async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
    tracing::info!("shutdown signal received");
}

/// The `deckvib-worker` process: opens the database and runs the pool until SIGTERM/SIGINT.
pub async fn run(args: WorkerArgs) -> anyhow::Result<()> {
    let store = store::Store::open(&args.database_url).await?;
    let cfg = args
        .queue
        .pool_config(args.workers.unwrap_or_else(config::default_workers));
    tracing::info!(worker = %cfg.worker_id, database = %args.database_url, "deckvib-worker starting");
    let (tx, rx) = tokio::sync::watch::channel(false);
    let pool = tokio::spawn(run_pool(
        store.clone(),
        cfg,
        Arc::new(tokio::sync::Notify::new()),
        rx,
    ));
    shutdown_signal().await;
    let _ = tx.send(true);
    pool.await??;
    store.close().await;
    Ok(())
}
