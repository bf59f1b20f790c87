//! Command-line and environment settings of the queue (shared by worker and server).

use std::time::Duration;

use crate::budgets::Budgets;
use crate::PoolConfig;

/// Default number of analysis slots: the machine's cores.
pub fn default_workers() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Queue settings; every flag can also come from the environment.
#[derive(Debug, Clone, clap::Args)]
pub struct QueueArgs {
    /// Lease of a claimed job; the worker renews it while the job runs. A dead worker's jobs
    /// are rescued once it expires.
    #[arg(long, env = "DECKVIB_LEASE_MS", default_value_t = 30_000)]
    pub lease_ms: u64,
    /// How often running jobs write progress, renew their lease and read cancellation.
    #[arg(long, env = "DECKVIB_HEARTBEAT_MS", default_value_t = 500)]
    pub heartbeat_ms: u64,
    /// Idle poll interval of the claimer (in-process enqueues wake it at once).
    #[arg(long, env = "DECKVIB_POLL_MS", default_value_t = 250)]
    pub poll_ms: u64,
    /// How often expired leases are looked for.
    #[arg(long, env = "DECKVIB_RESCUE_MS", default_value_t = 1_000)]
    pub rescue_ms: u64,
    /// Retry backoff base: base · 2^(attempt−1) plus up to base of jitter.
    #[arg(long, env = "DECKVIB_RETRY_BACKOFF_MS", default_value_t = 1_000)]
    pub retry_backoff_ms: u64,
    /// Cap of the retry backoff.
    #[arg(long, env = "DECKVIB_RETRY_BACKOFF_CAP_MS", default_value_t = 60_000)]
    pub retry_backoff_cap_ms: u64,
    /// Claimed-but-waiting jobs per slot (claims are batched).
    #[arg(long, env = "DECKVIB_PREFETCH", default_value_t = 4)]
    pub prefetch: usize,
    /// On SIGTERM: how long in-flight jobs may finish before they are released to the queue.
    #[arg(long, env = "DECKVIB_SHUTDOWN_GRACE_MS", default_value_t = 20_000)]
    pub shutdown_grace_ms: u64,
    /// Worker id in `locked_by` (default: random).
    #[arg(long, env = "DECKVIB_WORKER_ID")]
    pub worker_id: Option<String>,
    /// Database connections of this process: PostgreSQL's pool, SQLite's read pool (its
    /// writer is always one connection).
    #[arg(long, env = "DECKVIB_DB_CONNECTIONS", default_value_t = 8)]
    pub db_connections: u32,
    /// Wall-clock budgets of one analysis, per kind, over each kind's default
    /// (`modal=60,nonlinear_transmissibility=3600`; seconds). Past its budget an analysis
    /// stops at its next checkpoint and the job fails as `budget-exceeded`, without a retry.
    #[arg(long, env = "DECKVIB_JOB_BUDGETS", default_value = "", value_parser = Budgets::parse)]
    pub job_budgets: Budgets,
}

impl QueueArgs {
    /// How the store opens its pools.
    pub fn store_options(&self) -> store::StoreOptions {
        store::StoreOptions {
            connections: self.db_connections.max(1),
            ..Default::default()
        }
    }

    pub fn pool_config(&self, slots: usize) -> PoolConfig {
        let mut c = PoolConfig::new(slots);
        if let Some(id) = &self.worker_id {
            c.worker_id = id.clone();
        }
        c.prefetch = self.prefetch;
        c.lease = Duration::from_millis(self.lease_ms.max(100));
        c.heartbeat_interval = Duration::from_millis(self.heartbeat_ms.max(10));
        c.poll_interval = Duration::from_millis(self.poll_ms.max(1));
        c.rescue_interval = Duration::from_millis(self.rescue_ms.max(10));
        c.retry = store::RescueSettings {
            backoff_base_ms: self.retry_backoff_ms as i64,
            backoff_cap_ms: self.retry_backoff_cap_ms as i64,
        };
        c.shutdown_grace = Duration::from_millis(self.shutdown_grace_ms);
        c.budgets = self.job_budgets.clone();
        c
    }
}

/// `deckvib-worker` (without a subcommand): a queue worker process.
#[derive(Debug, Clone, clap::Args)]
pub struct WorkerArgs {
    /// Database URL: `sqlite://deckvib.db` (the server's file, same machine) or
    /// `postgres://user@host/db` (workers on any machine).
    #[arg(
        long,
        env = "DECKVIB_DATABASE_URL",
        default_value = "sqlite://deckvib.db"
    )]
    pub database_url: String,
    /// Analyses at once (default: the machine's cores).
    #[arg(long, env = "DECKVIB_WORKERS")]
    pub workers: Option<usize>,
    #[command(flatten)]
    pub queue: QueueArgs,
}
