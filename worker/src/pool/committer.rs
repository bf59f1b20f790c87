//! The committer: applies finished outcomes and the starts of prefetched jobs in batches,
//! one fenced transaction per batch, retried; answers each start, logs each outcome, and
//! frees the in-flight places once written.

use std::sync::Arc;
use std::time::Duration;

use store::{Outcome, Store};
use tokio::sync::{mpsc, OwnedSemaphorePermit};

use super::{InFlightMap, PoolConfig};

/// What the committer writes: an outcome (its in-flight permit freed once written) or the
/// start of a prefetched job (answered whether it applied). A job's start is always sent
/// before its outcome.
pub(super) enum ToCommit {
    Outcome(Outcome, OwnedSemaphorePermit),
    Start(
        store::queue::Start,
        tokio::sync::oneshot::Sender<Result<bool, String>>,
    ),
}

/// Commits batches until every sender is gone (the dispatcher and all job tasks).
pub(super) async fn committer(
    store: Store,
    cfg: Arc<PoolConfig>,
    mut rx: mpsc::UnboundedReceiver<ToCommit>,
    inflight: InFlightMap,
) {
    let lease_ms = cfg.lease.as_millis() as i64;
    while let Some(first) = rx.recv().await {
        let batch = Batch::collect(first, &mut rx);
        let result = batch.write(&store, &cfg, lease_ms).await;
        batch.answer(result, &inflight);
    }
}

/// Up to 256 messages taken off the channel at once.
struct Batch {
    outcomes: Vec<Outcome>,
    permits: Vec<OwnedSemaphorePermit>,
    starts: Vec<store::queue::Start>,
    answers: Vec<tokio::sync::oneshot::Sender<Result<bool, String>>>,
}

impl Batch {
    /// `first` and whatever else is waiting, up to 256 in all.
    fn collect(first: ToCommit, rx: &mut mpsc::UnboundedReceiver<ToCommit>) -> Batch {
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
        Batch {
            outcomes,
            permits,
            starts,
            answers,
        }
    }

    /// One fenced write of the batch ([`Store::commit`]), tried 5 times with a doubling delay.
    async fn write(
        &self,
        store: &Store,
        cfg: &PoolConfig,
        lease_ms: i64,
    ) -> Result<store::queue::Committed, String> {
        let (starts, outcomes) = (&self.starts, &self.outcomes);
        let mut delay = Duration::from_millis(50);
        let mut result = Err(String::new());
        for attempt in 0..5 {
            match store.commit(starts, lease_ms, outcomes, cfg.retry).await {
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
        result
    }

    /// Answers the starts, logs the outcomes, takes them out of the in-flight map and frees
    /// their places.
    fn answer(self, result: Result<store::queue::Committed, String>, inflight: &InFlightMap) {
        let Batch {
            outcomes,
            permits,
            answers,
            ..
        } = self;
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
