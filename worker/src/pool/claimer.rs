//! The claimer: waits for room, takes every free place in one claim statement (as many of
//! them started at once as there are free slots), hands the jobs to the dispatcher, and
//! sleeps when the queue is empty; a failing claim backs off.

use std::sync::Arc;
use std::time::{Duration, Instant};

use store::Store;
use tokio::sync::{watch, Notify, OwnedSemaphorePermit, Semaphore};

use super::{Dispatcher, PoolConfig};

/// Claims until `shutdown` turns true; returns the claim latencies for the shutdown log.
pub(super) async fn claim_loop(
    store: &Store,
    cfg: &PoolConfig,
    notify: &Notify,
    shutdown: &mut watch::Receiver<bool>,
    inflight_permits: &Arc<Semaphore>,
    dispatcher: &Dispatcher,
) -> anyhow::Result<ClaimLatency> {
    let mut claim_latency = ClaimLatency::default();
    let mut backoff = ClaimBackoff::default();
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
        let mut slots_now = dispatcher.free_slots(permits.len());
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
                backoff.succeeded();
                c
            }
            Err(e) => {
                backoff.failed(cfg, shutdown, e, permits, slots_now).await;
                continue;
            }
        };
        let got = claimed.len();
        for job in claimed {
            let permit = permits.pop().expect("one permit per claimed job");
            dispatcher.dispatch(job, permit, &mut slots_now);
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
    Ok(claim_latency)
}

/// Claims failing in a row (the database is unreachable): back off, never spin or exit.
#[derive(Default)]
struct ClaimBackoff {
    failures: u32,
}

impl ClaimBackoff {
    fn succeeded(&mut self) {
        if self.failures > 0 {
            tracing::info!(
                after = self.failures,
                "claiming again: the database answers"
            );
        }
        self.failures = 0;
    }

    /// Gives back the places and slots of a failed claim and waits before the next one.
    async fn failed(
        &mut self,
        cfg: &PoolConfig,
        shutdown: &mut watch::Receiver<bool>,
        e: store::StoreError,
        permits: Vec<OwnedSemaphorePermit>,
        slots_now: Vec<OwnedSemaphorePermit>,
    ) {
        self.failures += 1;
        let claim_failures = self.failures;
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
    }
}

/// Durations of this process's claim statements (the first million), logged at shutdown:
/// the figure `deckvib-bench` reports as claim latency.
#[derive(Default)]
pub(super) struct ClaimLatency {
    micros: Vec<u32>,
}

impl ClaimLatency {
    const KEEP: usize = 1_000_000;

    fn record(&mut self, d: Duration) {
        if self.micros.len() < Self::KEEP {
            self.micros.push(d.as_micros().min(u32::MAX as u128) as u32);
        }
    }

    pub(super) fn log(&mut self, worker: &str) {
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
