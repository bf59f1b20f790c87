//! deckvib worker: runs analyses. `analyze` runs one offline; [`pool`] is the queue loop that
//! claims jobs from the database and calls the same [`analysis::run`]. The `deckvib-worker`
//! binary runs [`run`]; the server runs the same pool in-process.

pub mod analyze;
pub mod budgets;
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
    // The database may not be up yet (or be away for a while): retry with backoff until it
    // answers or the process is told to stop.
    let shutdown = shutdown_signal();
    tokio::pin!(shutdown);
    let mut delay = std::time::Duration::from_millis(200);
    let store = loop {
        let opened = tokio::select! {
            s = store::Store::open_with(&args.database_url, args.queue.store_options()) => s,
            _ = &mut shutdown => return Ok(()),
        };
        match opened {
            Ok(s) => break s,
            Err(e) => {
                tracing::error!("cannot open the database, retrying in {delay:?}: {e}");
                tokio::select! {
                    _ = tokio::time::sleep(delay) => {}
                    _ = &mut shutdown => return Ok(()),
                }
                delay = (delay * 2).min(std::time::Duration::from_secs(10));
            }
        }
    };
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
    shutdown.await;
    let _ = tx.send(true);
    pool.await??;
    store.close().await;
    Ok(())
}
