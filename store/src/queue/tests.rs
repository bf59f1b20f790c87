use super::*;
use crate::db::now_ms;
use crate::{Counts, JobStatus, NewJob, Store};

async fn store() -> (Store, crate::diag::TestDatabase) {
    crate::diag::TestDatabase::open().await
}

fn job(n: i64) -> NewJob {
    NewJob {
        kind: "modal".into(),
        input: serde_json::json!({"n": n}),
        input_hash: format!("h{n}"),
        cabin_id: None,
        cabin_revision: None,
        priority: 0,
        max_attempts: 2,
        idempotency: None,
        reuse_report: false,
        organisation_id: crate::YARD,
    }
}

fn success(lease: &Lease) -> Outcome {
    Outcome::Succeeded {
        lease: lease.clone(),
        input_hash: "h".into(),
        report_json: "{}".into(),
    }
}

const FAST: RescueSettings = RescueSettings {
    backoff_base_ms: 0,
    backoff_cap_ms: 0,
};

#[tokio::test]
async fn a_stale_lease_cannot_complete_and_the_report_exists_once() {
    let (s, _d) = store().await;
    s.enqueue(&job(1)).await.unwrap();
    let a = s.claim("a", 10, 10, 0).await.unwrap();
    assert_eq!(a.len(), 1);
    assert_eq!(a[0].lease.attempt, 1);
    tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    // The lease (0 ms) has expired: rescue puts it back, b claims attempt 2.
    let rescued = s.rescue_expired(FAST).await.unwrap();
    assert_eq!(rescued[0].1, JobStatus::Queued);
    let b = s.claim("b", 10, 10, 60_000).await.unwrap();
    assert_eq!(b[0].lease.attempt, 2);
    assert!(!s.heartbeat(&a[0].lease, 0.5, 60_000).await.unwrap().alive);
    assert!(s.heartbeat(&b[0].lease, 0.5, 60_000).await.unwrap().alive);
    // a's late completion is fenced out; b's lands with its report and its one `succeeded`
    // event (one statement on SQLite, whose trigger writes the event); a second b completion
    // (a retry after a lost answer) is a no-op. Each is a batch of one write, sent without a
    // transaction on SQLite, and a batch of two is checked as well.
    let before: Counts = s.counts().await.unwrap();
    assert_eq!(
        s.finish(&[success(&a[0].lease)], FAST).await.unwrap(),
        vec![false]
    );
    assert_eq!(
        s.counts().await.unwrap(),
        before,
        "fenced out: nothing written"
    );
    assert_eq!(
        s.finish(&[success(&b[0].lease)], FAST).await.unwrap(),
        vec![true]
    );
    let done: Counts = s.counts().await.unwrap();
    assert_eq!(
        (done.reports, done.job_events),
        (before.reports + 1, before.job_events + 1)
    );
    assert_eq!(
        s.finish(&[success(&b[0].lease), success(&a[0].lease)], FAST)
            .await
            .unwrap(),
        vec![false, false]
    );
    assert_eq!(s.counts().await.unwrap(), done);
    let j = s
        .get_job(b[0].lease.job_id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((j.status, j.attempt), (JobStatus::Succeeded, 2));
    assert_eq!(j.progress, 1.0);
    assert!(j.finished_at.is_some() && j.error.is_none());
    let c: Counts = s.counts().await.unwrap();
    assert_eq!(c.reports, 1);
}

#[tokio::test]
async fn attempts_run_out_and_input_errors_fail_at_once() {
    let (s, _d) = store().await;
    s.enqueue(&job(1)).await.unwrap();
    s.enqueue(&job(2)).await.unwrap();
    let c = s.claim("a", 1, 1, 0).await.unwrap();
    assert_eq!(c.len(), 1, "claims at most n");
    let bad = Outcome::Failed {
        lease: c[0].lease.clone(),
        error: "invalid input: /cabin/mass_kg: mass must be > 0".into(),
        retryable: false,
    };
    assert_eq!(s.finish(&[bad], FAST).await.unwrap(), vec![true]);
    let j = s
        .get_job(c[0].lease.job_id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((j.status, j.attempt), (JobStatus::Failed, 1));
    assert!(j.error.unwrap().contains("mass_kg"));

    // Job 2: two expired leases with max_attempts = 2 → failed with the reason.
    for attempt in 1..=2 {
        let c = s.claim("w", 1, 1, 0).await.unwrap();
        assert_eq!(c[0].lease.attempt, attempt);
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
        s.rescue_expired(FAST).await.unwrap();
    }
    assert!(s.claim("w", 1, 1, 0).await.unwrap().is_empty());
    let jobs = s
        .list_jobs(&crate::JobFilter {
            limit: 10,
            ..Default::default()
        })
        .await
        .unwrap();
    let j2 = &jobs[1];
    assert_eq!((j2.status, j2.attempt), (JobStatus::Failed, 2));
    assert!(
        j2.error.as_deref().unwrap().contains("no attempts left"),
        "{j2:?}"
    );
}

#[tokio::test]
async fn release_gives_the_attempt_back_and_cancel_flags_running_jobs() {
    let (s, _d) = store().await;
    let (queued, _) = s.enqueue(&job(1)).await.unwrap();
    let c = s.claim("a", 1, 1, 60_000).await.unwrap();
    let cancel = s.cancel_job(queued.id, crate::Scope::Yard).await.unwrap();
    match cancel {
        crate::CancelOutcome::Accepted(j) => {
            assert_eq!(j.status, JobStatus::Running);
            assert!(j.cancel_requested);
        }
        other => panic!("{other:?}"),
    }
    let hb = s.heartbeat(&c[0].lease, 0.3, 60_000).await.unwrap();
    assert!(hb.alive && hb.cancel_requested);
    // A release of a job whose cancellation was requested cancels it.
    s.finish(
        &[Outcome::Released {
            lease: c[0].lease.clone(),
        }],
        FAST,
    )
    .await
    .unwrap();
    let j = s
        .get_job(queued.id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(j.status, JobStatus::Cancelled);

    let (other, _) = s.enqueue(&job(2)).await.unwrap();
    let c = s.claim("a", 1, 1, 60_000).await.unwrap();
    s.finish(
        &[Outcome::Released {
            lease: c[0].lease.clone(),
        }],
        FAST,
    )
    .await
    .unwrap();
    let j = s
        .get_job(other.id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(
        (j.status, j.attempt, j.locked_by),
        (JobStatus::Queued, 0, None)
    );
}

#[tokio::test]
async fn a_prefetched_job_stays_queued_until_it_starts() {
    let (s, _d) = store().await;
    let (first, _) = s.enqueue(&job(1)).await.unwrap();
    let (second, _) = s.enqueue(&job(2)).await.unwrap();
    // One slot free, room for two: the first starts, the second is prefetched.
    let c = s.claim("a", 2, 1, 60_000).await.unwrap();
    assert_eq!(c.len(), 2);
    assert_eq!((c[0].lease.job_id, c[0].started), (first.id, true));
    assert_eq!((c[1].lease.job_id, c[1].started), (second.id, false));
    let j1 = s
        .get_job(first.id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(j1.status, JobStatus::Running);
    assert!(j1.started_at.is_some());
    let j2 = s
        .get_job(second.id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!((j2.status, j2.started_at), (JobStatus::Queued, None));
    assert_eq!(j2.attempt, 1, "the attempt is the lease's fence");
    // Taken: another worker does not claim it.
    assert!(s.claim("b", 10, 10, 60_000).await.unwrap().is_empty());
    // Its lease is renewed while it waits; a success before it starts is fenced out.
    assert!(s.heartbeat(&c[1].lease, 0.0, 60_000).await.unwrap().alive);
    assert_eq!(
        s.finish(&[success(&c[1].lease)], FAST).await.unwrap(),
        vec![false]
    );
    // Started: running with its started_at, and then it completes.
    assert!(s.start(&c[1].lease, 60_000).await.unwrap());
    let j2 = s
        .get_job(second.id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(j2.status, JobStatus::Running);
    assert!(j2.started_at.unwrap() >= j2.created_at);
    // A retried start (its answer lost) applies again and changes nothing.
    tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    assert!(s.start(&c[1].lease, 60_000).await.unwrap(), "idempotent");
    let again = s
        .get_job(second.id, crate::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert_eq!(again.started_at, j2.started_at);
    assert_eq!(
        s.finish(&[success(&c[1].lease), success(&c[0].lease)], FAST)
            .await
            .unwrap(),
        vec![true, true]
    );
    assert_eq!(s.counts().await.unwrap().reports, 2);
}

#[tokio::test]
async fn a_cancelled_or_expired_prefetched_job_is_never_started_by_its_worker() {
    let (s, _d) = store().await;
    let (a, _) = s.enqueue(&job(1)).await.unwrap();
    let (b, _) = s.enqueue(&job(2)).await.unwrap();
    let (c, _) = s.enqueue(&job(3)).await.unwrap();
    let claimed = s.claim("w", 3, 0, 60_000).await.unwrap();
    assert!(claimed.iter().all(|c| !c.started));
    let lease = |id: JobId| {
        claimed
            .iter()
            .find(|c| c.lease.job_id == id)
            .unwrap()
            .lease
            .clone()
    };
    // Cancel while prefetched: cancelled at once, as any queued job; the start is fenced
    // out and so is the heartbeat.
    match s.cancel_job(a.id, crate::Scope::Yard).await.unwrap() {
        crate::CancelOutcome::Accepted(j) => assert_eq!(j.status, JobStatus::Cancelled),
        other => panic!("{other:?}"),
    }
    assert!(!s.start(&lease(a.id), 60_000).await.unwrap());
    assert!(!s.heartbeat(&lease(a.id), 0.0, 60_000).await.unwrap().alive);
    // Released at shutdown before it started: claimable again, the attempt given back.
    assert_eq!(
        s.finish(&[Outcome::Released { lease: lease(b.id) }], FAST)
            .await
            .unwrap(),
        vec![true]
    );
    let jb = s.get_job(b.id, crate::Scope::Yard).await.unwrap().unwrap();
    assert_eq!((jb.status, jb.attempt), (JobStatus::Queued, 0));
    // The worker died with c prefetched: once the lease expires, rescue gives it back
    // (attempt not spent) and the dead worker's start is fenced out.
    let again = s.claim("x", 1, 1, 60_000).await.unwrap();
    assert_eq!(again[0].lease.job_id, b.id);
    assert!(
        s.rescue_expired(FAST).await.unwrap().is_empty(),
        "not yet expired"
    );
    let short = s.claim("x", 1, 0, 0).await.unwrap();
    assert!(short.is_empty(), "c is still leased to w");
    // Expire w's lease on c through a heartbeat with a lease of 0 ms.
    assert!(s.heartbeat(&lease(c.id), 0.0, -1).await.unwrap().alive);
    let rescued = s.rescue_expired(FAST).await.unwrap();
    assert_eq!(rescued, vec![(c.id, JobStatus::Queued)]);
    let jc = s.get_job(c.id, crate::Scope::Yard).await.unwrap().unwrap();
    assert_eq!(
        (jc.status, jc.attempt, jc.started_at),
        (JobStatus::Queued, 0, None)
    );
    assert!(!s.start(&lease(c.id), 60_000).await.unwrap());
    let y = s.claim("y", 1, 1, 60_000).await.unwrap();
    assert_eq!((y[0].lease.job_id, y[0].lease.attempt), (c.id, 1));
    assert!(!s.finish(&[success(&lease(c.id))], FAST).await.unwrap()[0]);
    assert!(s.finish(&[success(&y[0].lease)], FAST).await.unwrap()[0]);
}

fn start(lease: &Lease, at_ms: i64) -> Start {
    Start {
        lease: lease.clone(),
        at_ms,
    }
}

#[tokio::test]
async fn starts_ride_in_the_completions_batch_and_stay_fenced() {
    let (s, _d) = store().await;
    let (a, _) = s.enqueue(&job(1)).await.unwrap();
    let (b, _) = s.enqueue(&job(2)).await.unwrap();
    let (c, _) = s.enqueue(&job(3)).await.unwrap();
    // One slot: a starts with the claim, b and c are prefetched.
    let claimed = s.claim("w", 3, 1, 60_000).await.unwrap();
    let lease = |id: JobId| {
        claimed
            .iter()
            .find(|c| c.lease.job_id == id)
            .unwrap()
            .lease
            .clone()
    };
    assert!(claimed[0].started && !claimed[1].started && !claimed[2].started);
    // c is cancelled while it waits; a start of b by another worker and one of an older
    // attempt are fenced out, in the same batch as b's own start and a's completion.
    assert!(matches!(
        s.cancel_job(c.id, crate::Scope::Yard).await.unwrap(),
        crate::CancelOutcome::Accepted(_)
    ));
    let other_worker = Lease {
        worker_id: "x".into(),
        ..lease(b.id)
    };
    let older = Lease {
        attempt: 0,
        ..lease(b.id)
    };
    let at = now_ms() - 7;
    let batch = s
        .commit(
            &[
                start(&other_worker, at),
                start(&lease(b.id), at),
                start(&lease(c.id), at),
                start(&older, at),
                start(&lease(b.id), at),
            ],
            60_000,
            &[success(&lease(a.id))],
            FAST,
        )
        .await
        .unwrap();
    assert_eq!(batch.started, vec![false, true, false, false, true]);
    assert_eq!(batch.finished, vec![true]);
    let jb = s.get_job(b.id, crate::Scope::Yard).await.unwrap().unwrap();
    assert_eq!(
        (jb.status, jb.attempt, jb.started_at),
        (JobStatus::Running, 1, Some(at))
    );
    let jc = s.get_job(c.id, crate::Scope::Yard).await.unwrap().unwrap();
    assert_eq!((jc.status, jc.started_at), (JobStatus::Cancelled, None));
    // A started job completes; the completion of a job that never started is fenced out.
    let batch = s
        .commit(
            &[],
            0,
            &[success(&lease(b.id)), success(&lease(c.id))],
            FAST,
        )
        .await
        .unwrap();
    assert_eq!(batch.finished, vec![true, false]);
    assert!(batch.started.is_empty());
    assert_eq!(s.counts().await.unwrap().reports, 2);
    // A batch of starts alone applies too (nothing to complete).
    let (d, _) = s.enqueue(&job(4)).await.unwrap();
    let pre = s.claim("w", 1, 0, 60_000).await.unwrap();
    assert_eq!((pre[0].lease.job_id, pre[0].started), (d.id, false));
    let batch = s
        .commit(&[start(&pre[0].lease, at)], 60_000, &[], FAST)
        .await
        .unwrap();
    assert_eq!(batch.started, vec![true]);
    let jd = s.get_job(d.id, crate::Scope::Yard).await.unwrap().unwrap();
    assert_eq!(jd.status, JobStatus::Running);
}

#[tokio::test]
async fn a_short_job_is_started_and_completed_in_one_batch() {
    let (s, _d) = store().await;
    let (a, _) = s.enqueue(&job(1)).await.unwrap();
    let (b, _) = s.enqueue(&job(2)).await.unwrap();
    let pre = s.claim("w", 2, 0, 60_000).await.unwrap();
    assert!(pre.iter().all(|c| !c.started));
    let (la, lb) = (pre[0].lease.clone(), pre[1].lease.clone());
    assert_eq!((la.job_id, lb.job_id), (a.id, b.id));
    // b is cancelled while prefetched: its start and completion in one batch are fenced
    // out together; a's apply together (it never reads running, its start time is kept).
    assert!(matches!(
        s.cancel_job(b.id, crate::Scope::Yard).await.unwrap(),
        crate::CancelOutcome::Accepted(_)
    ));
    let at = now_ms() - 5;
    let batch = s
        .commit(
            &[start(&la, at), start(&lb, at)],
            60_000,
            &[success(&la), success(&lb)],
            FAST,
        )
        .await
        .unwrap();
    assert_eq!(batch.started, vec![true, false]);
    assert_eq!(batch.finished, vec![true, false]);
    let ja = s.get_job(a.id, crate::Scope::Yard).await.unwrap().unwrap();
    assert_eq!((ja.status, ja.started_at), (JobStatus::Succeeded, Some(at)));
    assert!(ja.finished_at.unwrap() >= at);
    assert_eq!(
        s.get_job(b.id, crate::Scope::Yard)
            .await
            .unwrap()
            .unwrap()
            .status,
        JobStatus::Cancelled
    );
    assert_eq!(s.counts().await.unwrap().reports, 1);
    // Without its start, a prefetched job's completion stays fenced out (`running` needed).
    let (c, _) = s.enqueue(&job(3)).await.unwrap();
    let pre = s.claim("w", 1, 0, 60_000).await.unwrap();
    assert_eq!(pre[0].lease.job_id, c.id);
    assert_eq!(
        s.commit(&[], 0, &[success(&pre[0].lease)], FAST)
            .await
            .unwrap()
            .finished,
        vec![false]
    );
    // A retried batch (its answer lost after the commit) applies nothing twice.
    let (d, _) = s.enqueue(&job(4)).await.unwrap();
    let pre = s.claim("v", 1, 0, 60_000).await.unwrap();
    assert_eq!(pre[0].lease.job_id, d.id);
    let once = s
        .commit(
            &[start(&pre[0].lease, at)],
            60_000,
            &[success(&pre[0].lease)],
            FAST,
        )
        .await
        .unwrap();
    assert_eq!((once.started, once.finished), (vec![true], vec![true]));
    let again = s
        .commit(
            &[start(&pre[0].lease, at)],
            60_000,
            &[success(&pre[0].lease)],
            FAST,
        )
        .await
        .unwrap();
    assert_eq!(again.finished, vec![false]);
    assert_eq!(s.counts().await.unwrap().reports, 2);
}

#[tokio::test]
async fn an_enqueue_that_reuses_a_report_is_one_write_with_its_event() {
    let (s, _d) = store().await;
    let reusing = NewJob {
        reuse_report: true,
        ..job(1)
    };
    let (first, _) = s.enqueue(&reusing).await.unwrap();
    assert_eq!(first.status, JobStatus::Queued, "nothing to reuse yet");
    let c = s.claim("a", 1, 1, 60_000).await.unwrap();
    assert_eq!(
        s.finish(&[success(&c[0].lease)], FAST).await.unwrap(),
        vec![true]
    );
    let before: Counts = s.counts().await.unwrap();
    let (again, _) = s.enqueue(&reusing).await.unwrap();
    assert_eq!(again.status, JobStatus::Succeeded);
    assert_eq!(again.report_job_id, Some(first.id));
    assert_eq!((again.progress, again.attempt), (1.0, 0));
    assert!(again.started_at.is_some() && again.finished_at.is_some());
    let after: Counts = s.counts().await.unwrap();
    assert_eq!(after.jobs, before.jobs + 1);
    assert_eq!(
        after.job_events,
        before.job_events + 1,
        "the `reused` event"
    );
    // Without reuse, or from another organisation (whose own jobs it may not reuse), it is
    // queued and no event is written.
    let supplier = s.create_organisation("supplier").await.unwrap();
    for other in [
        job(1),
        NewJob {
            organisation_id: supplier.id,
            ..reusing.clone()
        },
    ] {
        let (j, _) = s.enqueue(&other).await.unwrap();
        assert_eq!((j.status, j.report_job_id), (JobStatus::Queued, None));
    }
    assert_eq!(s.counts().await.unwrap().job_events, after.job_events);
}
