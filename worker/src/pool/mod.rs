//! The queue loop: claims jobs from the database, runs [`analysis::run`] off the async runtime,
//! renews leases, writes progress, honours cancellation and commits outcomes.
//!
//! Shape of one process:
//! - a *claimer* loop takes up to `free` jobs in one statement (`free` = in-flight capacity),
//!   rescues expired leases every `rescue_interval`, and sleeps on a [`Notify`] (in-process
//!   enqueues, and on PostgreSQL every enqueue anywhere through `LISTEN/NOTIFY`, wake it at
//!   once) or `poll_interval`; a claim that fails (database unreachable) backs off up to 5 s;
//! - each job runs on a dedicated rayon pool of `slots` threads (fed through a oneshot
//!   channel; never `block_on` inside rayon), at most `slots` at a time, with a
//!   [`JobControl`] of atomics as its [`analysis::Control`];
//! - a *heartbeat* task renews the lease and writes progress of jobs running longer than
//!   `heartbeat_interval`, and reads their cancellation flag;
//! - a *committer* task applies finished outcomes and the starts of prefetched jobs in
//!   batches, one transaction per batch (on PostgreSQL one statement: a start rides on the
//!   completions' round trip instead of costing one of its own).
//!
//! Shutdown (the `shutdown` watch turns true): stop claiming; let in-flight jobs finish for up
//! to `shutdown_grace`; then stop the rest and release them to the queue (attempt not spent).

//!
//! The parts: `claimer` (the claim loop), `dispatcher` (a claimed job onto the analysis
//! pool), `committer` (batched fenced completions and starts), `background` (heartbeat,
//! rescue, wake-ups); this module wires them and owns the shutdown order.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use store::{Claimed, Lease, Outcome, RescueSettings, Store};
use tokio::sync::{mpsc, watch, Notify, Semaphore};

mod background;
mod claimer;
mod committer;
mod dispatcher;

use background::{heartbeat, job_wakeups, rescuer};
use claimer::claim_loop;
use committer::{committer, ToCommit};
use dispatcher::Dispatcher;

/// Settings of a worker pool (shared by `deckvib-worker` and the server's in-process pool).
#[derive(Debug, Clone)]
pub struct PoolConfig {
    /// Identifies this process in `locked_by` (fencing) and in logs.
    pub worker_id: String,
    /// Analyses running at once.
    pub slots: usize,
    /// Jobs claimed but not yet running, per slot (claims are batched; short jobs need it).
    pub prefetch: usize,
    pub lease: Duration,
    pub heartbeat_interval: Duration,
    pub poll_interval: Duration,
    pub rescue_interval: Duration,
    pub retry: RescueSettings,
    pub shutdown_grace: Duration,
    /// Wall-clock budget of one analysis, per kind.
    pub budgets: crate::budgets::Budgets,
}

impl PoolConfig {
    pub fn new(slots: usize) -> Self {
        Self {
            worker_id: format!("w-{}", uuid::Uuid::new_v4().simple()),
            slots,
            prefetch: 4,
            lease: Duration::from_secs(30),
            heartbeat_interval: Duration::from_millis(500),
            poll_interval: Duration::from_millis(250),
            rescue_interval: Duration::from_secs(1),
            retry: RescueSettings::default(),
            shutdown_grace: Duration::from_secs(20),
            budgets: crate::budgets::Budgets::default(),
        }
    }
}

const STOP_NONE: u8 = 0;
const STOP_CANCEL: u8 = 1;
const STOP_LOST: u8 = 2;
const STOP_SHUTDOWN: u8 = 3;
const STOP_BUDGET: u8 = 4;

/// [`analysis::Control`] over atomics: the analysis thread writes progress and reads the stop
/// flag; the heartbeat task reads progress and sets the flag.
#[derive(Debug)]
pub struct JobControl {
    progress_bits: AtomicU64,
    stop: AtomicU8,
    cancelled: AtomicBool,
    /// Past this wall-clock time from its start the heartbeat stops the analysis
    /// ([`STOP_BUDGET`]); the failure's message names it.
    budget: Duration,
}

impl JobControl {
    /// The control of one analysis held to `budget`.
    pub fn new(budget: Duration) -> Self {
        JobControl {
            progress_bits: AtomicU64::new(0),
            stop: AtomicU8::new(STOP_NONE),
            cancelled: AtomicBool::new(false),
            budget,
        }
    }

    pub fn progress_value(&self) -> f64 {
        f64::from_bits(self.progress_bits.load(Ordering::Relaxed))
    }

    fn stop_with(&self, reason: u8) {
        // The first reason wins (a cancel request is not turned into a release).
        let _ = self
            .stop
            .compare_exchange(STOP_NONE, reason, Ordering::SeqCst, Ordering::SeqCst);
        self.cancelled.store(true, Ordering::SeqCst);
    }

    fn stop_reason(&self) -> u8 {
        self.stop.load(Ordering::SeqCst)
    }
}

impl analysis::Control for JobControl {
    fn progress(&self, fraction: f64) {
        if fraction.is_finite() {
            self.progress_bits
                .store(fraction.clamp(0.0, 1.0).to_bits(), Ordering::Relaxed);
        }
    }

    fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }
}

struct InFlight {
    ctl: Arc<JobControl>,
    started: Instant,
}

type InFlightMap = Arc<Mutex<HashMap<Lease, InFlight>>>;

/// Runs one analysis to its outcome (blocking; call on the blocking pool).
pub fn execute(job: &Claimed, ctl: &JobControl) -> Outcome {
    let lease = job.lease.clone();
    // The store keeps the kind as text; one this build does not know (a row written by a newer
    // build) fails this job, not the claim.
    let kind = match analysis::Kind::parse(job.kind.as_str()) {
        Ok(k) => k,
        Err(e) => {
            return Outcome::Failed {
                lease,
                error: e.to_string(),
                retryable: false,
            }
        }
    };
    // Stopped before it started (cancel requested or shutdown while it waited for a slot).
    let result = if analysis::Control::is_cancelled(ctl) {
        Err(analysis::AnalysisError::Cancelled)
    } else {
        // The report's JSON is written as the report is presented (`result` on a second rayon
        // thread of the analysis pool when one is free): the same text as `to_string(&run(..))`.
        analysis::run_json(kind, &job.input, ctl)
    };
    match result {
        Ok(report) => Outcome::Succeeded {
            lease,
            input_hash: report.input_hash,
            report_json: report.json,
        },
        Err(analysis::AnalysisError::Invalid(e)) => Outcome::Failed {
            lease,
            error: e.to_string(),
            retryable: false,
        },
        Err(analysis::AnalysisError::Cancelled) => match ctl.stop_reason() {
            STOP_SHUTDOWN | STOP_LOST => Outcome::Released { lease },
            // A runaway input would exceed its budget on every attempt: no retry.
            STOP_BUDGET => Outcome::Failed {
                lease,
                error: format!(
                    "budget-exceeded: the {} analysis ran past its budget of {} s and was stopped (the worker's --job-budgets sets it)",
                    kind.as_str(),
                    ctl.budget.as_secs_f64()
                ),
                retryable: false,
            },
            _ => Outcome::Cancelled { lease },
        },
    }
}

/// Runs the pool until `shutdown` turns true; then drains as described in the module docs.
///
/// The order is the contract: the committer and the heartbeat start before the first claim;
/// at shutdown the claims stop first, then the in-flight jobs get their grace
/// ([`drain_in_flight`]), and only then do the outcome channel close, the heartbeat stop
/// and the committer finish what it was sent.
pub async fn run_pool(
    store: Store,
    cfg: PoolConfig,
    notify: Arc<Notify>,
    mut shutdown: watch::Receiver<bool>,
) -> anyhow::Result<()> {
    let cfg = Arc::new(cfg);
    if cfg.slots == 0 {
        return Ok(());
    }
    tracing::info!(worker = %cfg.worker_id, slots = cfg.slots, "worker pool started");
    let capacity = cfg.slots * (1 + cfg.prefetch);
    let inflight_permits = Arc::new(Semaphore::new(capacity));
    let exec_permits = Arc::new(Semaphore::new(cfg.slots));
    // A dedicated rayon pool for the analyses, so CPU-bound work never occupies tokio's worker
    // threads: `slots` bounds it, and rayon's nested parallelism inside an analysis stays here.
    let analysis_pool = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(cfg.slots)
            .thread_name(|i| format!("deckvib-analysis-{i}"))
            .build()
            .expect("the analysis thread pool starts"),
    );
    let inflight: InFlightMap = Arc::new(Mutex::new(HashMap::new()));
    let (done_tx, done_rx) = mpsc::unbounded_channel::<ToCommit>();

    let committer = tokio::spawn(committer(
        store.clone(),
        cfg.clone(),
        done_rx,
        inflight.clone(),
    ));
    let (hb_stop_tx, hb_stop_rx) = watch::channel(false);
    let heartbeat = tokio::spawn(heartbeat(
        store.clone(),
        cfg.clone(),
        inflight.clone(),
        hb_stop_rx,
    ));
    let wakeups = job_wakeups(&store, &notify).await;
    // Rescue of expired leases runs beside the claimer, so that a claim woken by a
    // notification never waits behind a rescue transaction.
    let rescuer = tokio::spawn(rescuer(store.clone(), cfg.clone(), shutdown.clone()));

    // The dispatcher holds the sending side of the outcome channel (the pool's own handles
    // on the semaphores and the analysis pool live on until the end, as before the split).
    let dispatcher = Dispatcher {
        exec_permits: exec_permits.clone(),
        analysis_pool: analysis_pool.clone(),
        inflight: inflight.clone(),
        done: done_tx,
        budgets: cfg.budgets.clone(),
    };
    let mut claim_latency = claim_loop(
        &store,
        &cfg,
        &notify,
        &mut shutdown,
        &inflight_permits,
        &dispatcher,
    )
    .await?;

    // ---- shutdown -----------------------------------------------------------------------
    claim_latency.log(&cfg.worker_id);
    if let Some(w) = wakeups {
        w.abort();
    }
    drain_in_flight(&store, &cfg, &inflight).await;
    drop(dispatcher); // the last sender of outcomes
    let _ = hb_stop_tx.send(true);
    let _ = heartbeat.await;
    let _ = rescuer.await;
    // Jobs still queued on the blocking pool hold senders; don't wait for them past the grace.
    let _ = tokio::time::timeout(Duration::from_secs(2), committer).await;
    tracing::info!(worker = %cfg.worker_id, "worker pool stopped");
    Ok(())
}

/// Shutdown, once no more jobs are claimed: lets the in-flight jobs finish for up to
/// `shutdown_grace`, then stops the rest and releases them to the queue (attempt not spent).
async fn drain_in_flight(store: &Store, cfg: &PoolConfig, inflight: &InFlightMap) {
    tracing::info!(worker = %cfg.worker_id, "stopping: no more claims; finishing in-flight jobs");
    let deadline = Instant::now() + cfg.shutdown_grace;
    while !inflight.lock().unwrap().is_empty() && Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let left: Vec<Lease> = {
        let map = inflight.lock().unwrap();
        for f in map.values() {
            f.ctl.stop_with(STOP_SHUTDOWN);
        }
        map.keys().cloned().collect()
    };
    if !left.is_empty() {
        tracing::warn!(count = left.len(), "releasing unfinished jobs to the queue");
        // Stopped analyses come back through the committer as releases within one point;
        // whatever is still running after a short wait is released directly (its late result
        // is fenced out).
        let until = Instant::now() + Duration::from_secs(2);
        while !inflight.lock().unwrap().is_empty() && Instant::now() < until {
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
        let stuck: Vec<Outcome> = inflight
            .lock()
            .unwrap()
            .keys()
            .map(|l| Outcome::Released { lease: l.clone() })
            .collect();
        if !stuck.is_empty() {
            if let Err(e) = store.finish(&stuck, cfg.retry).await {
                tracing::error!("release failed: {e}");
            }
        }
    }
}
