//! The dispatcher: registers a claimed job as in flight and runs it on the dedicated rayon
//! pool, at most `slots` at a time; a prefetched job first waits for a slot, then has its
//! start written with the committer's next batch.

use std::sync::Arc;
use std::time::Instant;

use store::{Claimed, Lease, Outcome};
use tokio::sync::{mpsc, OwnedSemaphorePermit, Semaphore};

use super::{
    execute, InFlight, InFlightMap, JobControl, ToCommit, STOP_LOST, STOP_NONE, STOP_SHUTDOWN,
};

/// What every job task needs of the pool. Holds the sending side of the committer's channel:
/// dropping the dispatcher (and the tasks finishing) closes it.
pub(super) struct Dispatcher {
    pub(super) exec_permits: Arc<Semaphore>,
    pub(super) analysis_pool: Arc<rayon::ThreadPool>,
    pub(super) inflight: InFlightMap,
    pub(super) done: mpsc::UnboundedSender<ToCommit>,
    pub(super) budgets: crate::budgets::Budgets,
}

impl Dispatcher {
    /// Up to `n` of the slots free right now.
    pub(super) fn free_slots(&self, n: usize) -> Vec<OwnedSemaphorePermit> {
        let mut slots_now = Vec::new();
        while slots_now.len() < n {
            match self.exec_permits.clone().try_acquire_owned() {
                Ok(p) => slots_now.push(p),
                Err(_) => break,
            }
        }
        slots_now
    }

    /// Registers `job` as in flight and spawns its task, holding the in-flight place `permit`
    /// until its outcome is committed; a job the claim started takes one of `slots_now`.
    pub(super) fn dispatch(
        &self,
        job: Claimed,
        permit: OwnedSemaphorePermit,
        slots_now: &mut Vec<OwnedSemaphorePermit>,
    ) {
        // A kind this build does not know fails in `execute`; its budget does not matter.
        let budget = analysis::Kind::parse(job.kind.as_str())
            .map(|k| self.budgets.of(k))
            .unwrap_or(std::time::Duration::from_secs(600));
        let ctl = Arc::new(JobControl::new(budget));
        self.inflight.lock().unwrap().insert(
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
        let task = JobTask {
            job,
            ctl,
            permit,
            slot,
            exec: self.exec_permits.clone(),
            done: self.done.clone(),
            analysis_pool: self.analysis_pool.clone(),
            inflight: self.inflight.clone(),
        };
        tokio::spawn(task.run());
    }
}

/// One job from its claim to its outcome sent to the committer.
struct JobTask {
    job: Claimed,
    ctl: Arc<JobControl>,
    permit: OwnedSemaphorePermit,
    slot: Option<OwnedSemaphorePermit>,
    exec: Arc<Semaphore>,
    done: mpsc::UnboundedSender<ToCommit>,
    analysis_pool: Arc<rayon::ThreadPool>,
    inflight: InFlightMap,
}

impl JobTask {
    async fn run(self) {
        let JobTask {
            job,
            ctl,
            permit,
            slot,
            exec,
            done,
            analysis_pool,
            inflight,
        } = self;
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
                    let _ = done.send(ToCommit::Outcome(Outcome::Released { lease }, permit));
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
            send_start(&done, &ctl, &lease);
        }
        let outcome = run_on_pool(&analysis_pool, job, ctl.clone(), &lease).await;
        drop(_slot);
        let _ = done.send(ToCommit::Outcome(outcome, permit));
    }
}

/// Sends the start of a prefetched job to the committer and watches its answer: a start
/// refused (lease lost, cancelled) or not written stops the analysis.
fn send_start(done: &mpsc::UnboundedSender<ToCommit>, ctl: &Arc<JobControl>, lease: &Lease) {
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

/// Runs the analysis on the dedicated rayon pool (its own parallel curves and points stay on
/// that pool too); the async side only awaits the oneshot. A panic is a retryable failure.
async fn run_on_pool(
    analysis_pool: &rayon::ThreadPool,
    job: Claimed,
    run_ctl: Arc<JobControl>,
    lease: &Lease,
) -> Outcome {
    let (tx, rx) = tokio::sync::oneshot::channel();
    analysis_pool.spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| execute(&job, &run_ctl)));
        let _ = tx.send(r);
    });
    match rx.await {
        Ok(Ok(o)) => o,
        Ok(Err(_)) | Err(_) => {
            tracing::error!(job = %lease.job_id, "analysis panicked");
            Outcome::Failed {
                lease: lease.clone(),
                error: "internal error while running the analysis".into(),
                retryable: true,
            }
        }
    }
}
