//! The application state every handler shares: the store, the worker wake-up, the API's
//! configuration and the caches. Its own module (not the crate root), so the handlers and the
//! crate root that builds the router do not depend on each other.

use std::sync::Arc;

use tokio::sync::Notify;

use crate::{app, auth, spectrum_cache};

/// What the API needs of the configuration.
#[derive(Debug, Clone)]
pub struct ApiConfig {
    pub max_attempts: i64,
    pub reuse_reports: bool,
    pub supplier_min_priority: i64,
    pub body_limit_bytes: usize,
    pub workers: usize,
}

impl ApiConfig {
    /// How the application layer enqueues.
    pub fn job_policy(&self) -> app::JobPolicy {
        app::JobPolicy {
            max_attempts: self.max_attempts,
            reuse_reports: self.reuse_reports,
            supplier_min_priority: self.supplier_min_priority,
        }
    }
}

/// Shared state of the handlers.
#[derive(Clone)]
pub struct AppState {
    pub store: store::Store,
    /// Wakes the in-process pool on enqueue.
    pub notify: Arc<Notify>,
    /// True once the server is stopping (see `Application::run_until`): a report request
    /// waiting for its job answers at once instead of holding the drain up.
    pub stopping: tokio::sync::watch::Receiver<bool>,
    pub cfg: Arc<ApiConfig>,
    /// Serialised views of jobs in a terminal state. A terminal job row never changes again
    /// (no statement moves a job out of succeeded/failed/cancelled), so this cache is exact
    /// across processes; polling a finished job then costs no database round trip.
    pub finished_jobs: Arc<FinishedJobs>,
    /// Parsed spectra and their latest revisions, for samples without a database read.
    pub spectra: Arc<spectrum_cache::SpectrumCache>,
    /// Keyless local engineer or keys required, and the keys' last-use bookkeeping.
    pub auth: Arc<auth::Auth>,
}

/// Bounded cache of terminal job views (cleared when full; rows are cheap to re-read), each
/// with the organisation that owns the job so that a hit is served only within its scope.
#[derive(Default)]
pub struct FinishedJobs(
    std::sync::RwLock<std::collections::HashMap<String, (store::OrgId, axum::body::Bytes)>>,
);

impl FinishedJobs {
    const CAPACITY: usize = 20_000;

    /// The cached view of job `id` if `scope` may see it (else the caller asks the store,
    /// which answers not found: the same answer as for an uncached job).
    pub fn get(&self, id: &str, scope: store::Scope) -> Option<axum::body::Bytes> {
        let m = self.0.read().ok()?;
        let (org, body) = m.get(id)?;
        match scope {
            store::Scope::Yard => Some(body.clone()),
            store::Scope::Supplier(o) if o == *org => Some(body.clone()),
            store::Scope::Supplier(_) => None,
        }
    }

    pub fn put(&self, id: String, org: store::OrgId, body: axum::body::Bytes) {
        if let Ok(mut m) = self.0.write() {
            if m.len() >= Self::CAPACITY {
                m.clear();
            }
            m.insert(id, (org, body));
        }
    }
}
