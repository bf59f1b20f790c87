//! The pool's background tasks beside the claimer: the heartbeat (leases, progress,
//! cancellation), the rescue of expired leases, and the PostgreSQL wake-ups.

use std::sync::Arc;
use std::time::Duration;

use store::{Lease, Store};
use tokio::sync::{watch, Notify};

use super::{InFlightMap, JobControl, PoolConfig, STOP_BUDGET, STOP_CANCEL, STOP_LOST, STOP_NONE};

/// PostgreSQL: a LISTEN connection wakes the claimer when a job is enqueued or released
/// anywhere (another server, another machine); polling stays the fallback.
pub(super) async fn job_wakeups(
    store: &Store,
    notify: &Arc<Notify>,
) -> Option<tokio::task::JoinHandle<()>> {
    match store.job_wakeups().await {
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
    }
}

/// Puts expired leases back (or fails them) every `rescue_interval` until shutdown.
pub(super) async fn rescuer(
    store: Store,
    cfg: Arc<PoolConfig>,
    mut shutdown: watch::Receiver<bool>,
) {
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

/// Renews the leases and writes the progress of the jobs running longer than a tick, and
/// stops those whose lease is lost or whose cancellation is requested, until `stop`.
pub(super) async fn heartbeat(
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
            .map(|(l, f)| {
                if f.started.elapsed() > f.ctl.budget && f.ctl.stop_reason() == STOP_NONE {
                    tracing::warn!(job = %l.job_id, budget_s = f.ctl.budget.as_secs_f64(), "past its budget; stopping the analysis");
                    f.ctl.stop_with(STOP_BUDGET);
                }
                (l.clone(), f.ctl.clone())
            })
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
