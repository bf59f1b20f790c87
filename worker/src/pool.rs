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

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use store::{Claimed, Lease, Outcome, RescueSettings, Store};
use tokio::sync::{mpsc, watch, Notify, Semaphore};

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
        }
    }
}

const STOP_NONE: u8 = 0;
const STOP_CANCEL: u8 = 1;
const STOP_LOST: u8 = 2;
const STOP_SHUTDOWN: u8 = 3;

/// [`analysis::Control`] over atomics: the analysis thread writes progress and reads the stop
/// flag; the heartbeat task reads progress and sets the flag.
#[derive(Debug, Default)]
pub struct JobControl {
    progress_bits: AtomicU64,
    stop: AtomicU8,
    cancelled: AtomicBool,
}

impl JobControl {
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
            _ => Outcome::Cancelled { lease },
        },
    }
}

/// Runs the pool until `shutdown` turns true; then drains as described in the module docs.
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

    // PostgreSQL: a LISTEN connection wakes the claimer when a job is enqueued or released
    // anywhere (another server, another machine); polling stays the fallback.
    let wakeups = match store.job_wakeups().await {
        Ok(Some(mut w)) => {
            let notify = notify.clone();
            Some(tokio::spawn(async move {
                loop {
                    w.wait().await;
                    notify.notify_one();
                }
            }))
        }
        Ok(None) => None,
        Err(e) => {
            tracing::warn!("job notifications unavailable, polling only: {e}");
            None
        }
    };

    // Rescue of expired leases runs beside the claimer, so that a claim woken by a
    // notification never waits behind a rescue transaction.
    let rescuer = tokio::spawn(rescuer(store.clone(), cfg.clone(), shutdown.clone()));

    let mut claim_latency = ClaimLatency::default();
    // Claims failing in a row (the database is unreachable): back off, never spin or exit.
    let mut claim_failures: u32 = 0;
    loop {
        if *shutdown.borrow() {
            break;
        }
        // Wait for room, then take every free place at once.
        let first = tokio::select! {
            p = inflight_permits.clone().acquire_owned() => p?,
            _ = shutdown.changed() => continue,
        };
        let mut permits = vec![first];
        while let Ok(p) = inflight_permits.clone().try_acquire_owned() {
            permits.push(p);
        }
        let want = permits.len() as i64;
        // The slots free right now: that many of the claimed jobs start at once (`running`);
        // the others are prefetched and stay `queued` until a slot takes them.
        let mut slots_now = Vec::new();
        while slots_now.len() < permits.len() {
            match exec_permits.clone().try_acquire_owned() {
                Ok(p) => slots_now.push(p),
                Err(_) => break,
            }
        }
        let claim_started = Instant::now();
        let claimed = store
            .claim(
                &cfg.worker_id,
                want,
                slots_now.len() as i64,
                cfg.lease.as_millis() as i64,
            )
            .await;
        claim_latency.record(claim_started.elapsed());
        let claimed = match claimed {
            Ok(c) => {
                if claim_failures > 0 {
                    tracing::info!(
                        after = claim_failures,
                        "claiming again: the database answers"
                    );
                }
                claim_failures = 0;
                c
            }
            Err(e) => {
                claim_failures += 1;
                // The claim statement was retried already (store::is_busy); while the
                // database stays away, wait longer each time, up to 5 s (shutdown still wins).
                let delay = (cfg.poll_interval * 2u32.saturating_pow(claim_failures.min(8)))
                    .min(Duration::from_secs(5));
                tracing::error!(
                    failures = claim_failures,
                    "claim failed, not claiming for {delay:?}: {e}"
                );
                drop(permits);
                drop(slots_now);
                tokio::select! {
                    _ = tokio::time::sleep(delay) => {}
                    _ = shutdown.changed() => {}
                }
                continue;
            }
        };
        let got = claimed.len();
        for job in claimed {
            let permit = permits.pop().expect("one permit per claimed job");
            let ctl = Arc::new(JobControl::default());
            inflight.lock().unwrap().insert(
                job.lease.clone(),
                InFlight {
                    ctl: ctl.clone(),
                    started: Instant::now(),
                },
            );
            tracing::debug!(job = %job.lease.job_id, attempt = job.lease.attempt, kind = %job.kind, "claimed");
            // A job the claim started has its slot already; a prefetched one waits for one.
            let slot = if job.started {
                Some(slots_now.pop().expect("one free slot per started job"))
            } else {
                None
            };
            let exec = exec_permits.clone();
            let done = done_tx.clone();
            let analysis_pool = analysis_pool.clone();
            let inflight = inflight.clone();
            tokio::spawn(async move {
                let started = job.started;
                let _slot = match slot {
                    Some(s) => s,
                    None => match exec.acquire_owned().await {
                        Ok(s) => s,
                        Err(_) => return,
                    },
                };
                let lease = job.lease.clone();
                // A prefetched job stopped while it waited (cancelled or lost: its lease is
                // gone, nothing to write; shutdown: give it back) never starts.
                if !started {
                    match ctl.stop_reason() {
                        STOP_NONE => {}
                        STOP_SHUTDOWN => {
                            let _ =
                                done.send(ToCommit::Outcome(Outcome::Released { lease }, permit));
                            return;
                        }
                        _ => {
                            inflight.lock().unwrap().remove(&lease);
                            return;
                        }
                    }
                }
                // Starting a prefetched job (`running`, `started_at`) is one fenced write that
                // goes with the committer's next batch while the analysis already runs, so that
                // it costs neither a round trip of its own nor a wait: if the analysis ends
                // first, its completion takes the start into the same write (see
                // `Store::commit`). A start that is refused (cancelled or rescued meanwhile)
                // stops the analysis; its outcome is then fenced out like any stale one.
                if !started {
                    let (tx, rx) = tokio::sync::oneshot::channel();
                    let start = store::queue::Start {
                        lease: lease.clone(),
                        at_ms: store::now_ms(),
                    };
                    let _ = done.send(ToCommit::Start(start, tx));
                    let (ctl, lease) = (ctl.clone(), lease.clone());
                    tokio::spawn(async move {
                        match rx.await {
                            Ok(Ok(true)) => {}
                            Ok(Ok(false)) => {
                                tracing::info!(job = %lease.job_id, "not started: lease lost or cancelled while prefetched");
                                ctl.stop_with(STOP_LOST);
                            }
                            Ok(Err(e)) => {
                                // The database is unreachable: the job stays leased to us and
                                // is rescued when that lapses; our outcome will be fenced out.
                                tracing::error!(job = %lease.job_id, "start failed: {e}");
                                ctl.stop_with(STOP_LOST);
                            }
                            Err(_) => {}
                        }
                    });
                }
                // The analysis runs on the dedicated rayon pool (its own parallel curves and
                // points stay on that pool too); the async side only awaits the oneshot.
                let (tx, rx) = tokio::sync::oneshot::channel();
                let run_ctl = ctl.clone();
                analysis_pool.spawn(move || {
                    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        execute(&job, &run_ctl)
                    }));
                    let _ = tx.send(r);
                });
                let outcome = match rx.await {
                    Ok(Ok(o)) => o,
                    Ok(Err(_)) | Err(_) => {
                        tracing::error!(job = %lease.job_id, "analysis panicked");
                        Outcome::Failed {
                            lease: lease.clone(),
                            error: "internal error while running the analysis".into(),
                            retryable: true,
                        }
                    }
                };
                drop(_slot);
                let _ = done.send(ToCommit::Outcome(outcome, permit));
            });
        }
        drop(permits);
        drop(slots_now);
        if (got as i64) < want {
            // The queue is empty (for now): sleep until woken, polled, or told to stop.
            tokio::select! {
                _ = notify.notified() => {}
                _ = tokio::time::sleep(cfg.poll_interval) => {}
                _ = shutdown.changed() => {}
            }
        }
    }

    // ---- shutdown -----------------------------------------------------------------------
    claim_latency.log(&cfg.worker_id);
    if let Some(w) = wakeups {
        w.abort();
    }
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
    drop(done_tx);
    let _ = hb_stop_tx.send(true);
    let _ = heartbeat.await;
    let _ = rescuer.await;
    // Jobs still queued on the blocking pool hold senders; don't wait for them past the grace.
    let _ = tokio::time::timeout(Duration::from_secs(2), committer).await;
    tracing::info!(worker = %cfg.worker_id, "worker pool stopped");
    Ok(())
}

/// Durations of this process's claim statements (the first million), logged at shutdown:
/// the figure `deckvib-bench` reports as claim latency.
#[derive(Default)]
struct ClaimLatency {
    micros: Vec<u32>,
}

impl ClaimLatency {
    const KEEP: usize = 1_000_000;

    fn record(&mut self, d: Duration) {
        if self.micros.len() < Self::KEEP {
            self.micros.push(d.as_micros().min(u32::MAX as u128) as u32);
        }
    }

    fn log(&mut self, worker: &str) {
        if self.micros.is_empty() {
            return;
        }
        self.micros.sort_unstable();
        let at = |p: f64| self.micros[((self.micros.len() - 1) as f64 * p).round() as usize];
        tracing::info!(
            worker,
            claims = self.micros.len(),
            p50_us = at(0.5),
            p99_us = at(0.99),
            max_us = at(1.0),
            "claim latency"
        );
    }
}

/// What the committer writes: an outcome (its in-flight permit freed once written) or the
/// start of a prefetched job (answered whether it applied). A job's start is always sent
/// before its outcome.
enum ToCommit {
    Outcome(Outcome, tokio::sync::OwnedSemaphorePermit),
    Start(
        store::queue::Start,
        tokio::sync::oneshot::Sender<Result<bool, String>>,
    ),
}

async fn committer(
    store: Store,
    cfg: Arc<PoolConfig>,
    mut rx: mpsc::UnboundedReceiver<ToCommit>,
    inflight: InFlightMap,
) {
    let lease_ms = cfg.lease.as_millis() as i64;
    while let Some(first) = rx.recv().await {
        let mut outcomes = Vec::new();
        let mut permits = Vec::new();
        let mut starts = Vec::new();
        let mut answers = Vec::new();
        let mut take = |x: ToCommit| match x {
            ToCommit::Outcome(o, p) => {
                outcomes.push(o);
                permits.push(p);
            }
            ToCommit::Start(l, tx) => {
                starts.push(l);
                answers.push(tx);
            }
        };
        take(first);
        for _ in 1..256 {
            match rx.try_recv() {
                Ok(x) => take(x),
                Err(_) => break,
            }
        }
        let mut delay = Duration::from_millis(50);
        let mut result = Err(String::new());
        for attempt in 0..5 {
            match store.commit(&starts, lease_ms, &outcomes, cfg.retry).await {
                Ok(committed) => {
                    result = Ok(committed);
                    break;
                }
                Err(e) => {
                    result = Err(e.to_string());
                    // The leases stay: if this never succeeds, rescue re-runs the jobs.
                    tracing::error!(
                        attempt,
                        "committing {} outcomes and {} starts failed: {e}",
                        outcomes.len(),
                        starts.len()
                    );
                    tokio::time::sleep(delay).await;
                    delay *= 2;
                }
            }
        }
        match result {
            Ok(committed) => {
                for (tx, ok) in answers.into_iter().zip(committed.started) {
                    let _ = tx.send(Ok(ok));
                }
                for (o, ok) in outcomes.iter().zip(committed.finished) {
                    let l = o.lease();
                    if ok {
                        tracing::debug!(job = %l.job_id, attempt = l.attempt, outcome = outcome_name(o), "finished");
                    } else {
                        tracing::warn!(job = %l.job_id, attempt = l.attempt, "lease lost before completion; result dropped");
                    }
                }
            }
            Err(e) => {
                for tx in answers {
                    let _ = tx.send(Err(format!("the start could not be written: {e}")));
                }
            }
        }
        {
            let mut map = inflight.lock().unwrap();
            for o in &outcomes {
                map.remove(o.lease());
            }
        }
        drop(permits); // frees the in-flight places
    }
}

/// Puts expired leases back (or fails them) every `rescue_interval` until shutdown.
async fn rescuer(store: Store, cfg: Arc<PoolConfig>, mut shutdown: watch::Receiver<bool>) {
    loop {
        if *shutdown.borrow() {
            return;
        }
        match store.rescue_expired(cfg.retry).await {
            Ok(rescued) => {
                for (id, status) in rescued {
                    tracing::warn!(job = %id, %status, "rescued job with an expired lease");
                }
            }
            Err(e) => tracing::error!("rescue failed: {e}"),
        }
        tokio::select! {
            _ = tokio::time::sleep(cfg.rescue_interval) => {}
            _ = shutdown.changed() => {}
        }
    }
}

fn outcome_name(o: &Outcome) -> &'static str {
    match o {
        Outcome::Succeeded { .. } => "succeeded",
        Outcome::Failed {
            retryable: true, ..
        } => "failed (retryable)",
        Outcome::Failed { .. } => "failed",
        Outcome::Cancelled { .. } => "cancelled",
        Outcome::Released { .. } => "released",
    }
}

async fn heartbeat(
    store: Store,
    cfg: Arc<PoolConfig>,
    inflight: InFlightMap,
    mut stop: watch::Receiver<bool>,
) {
    let tick = cfg
        .heartbeat_interval
        .min(cfg.lease / 3)
        .max(Duration::from_millis(20));
    let lease_ms = cfg.lease.as_millis() as i64;
    loop {
        tokio::select! {
            _ = tokio::time::sleep(tick) => {}
            _ = stop.changed() => return,
        }
        let due: Vec<(Lease, Arc<JobControl>)> = inflight
            .lock()
            .unwrap()
            .iter()
            .filter(|(_, f)| f.started.elapsed() >= tick)
            .map(|(l, f)| (l.clone(), f.ctl.clone()))
            .collect();
        for (lease, ctl) in due {
            match store
                .heartbeat(&lease, ctl.progress_value(), lease_ms)
                .await
            {
                Ok(hb) if !hb.alive => {
                    tracing::warn!(job = %lease.job_id, "lease lost; stopping the analysis");
                    ctl.stop_with(STOP_LOST);
                }
                Ok(hb) if hb.cancel_requested => {
                    if ctl.stop_reason() == STOP_NONE {
                        tracing::info!(job = %lease.job_id, "cancellation requested; stopping");
                    }
                    ctl.stop_with(STOP_CANCEL);
                }
                Ok(_) => {}
                Err(e) => tracing::error!(job = %lease.job_id, "heartbeat failed: {e}"),
            }
        }
    }
}
