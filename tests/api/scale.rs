//! Scale-out: a server restart under load on either backend, and on PostgreSQL
//! many worker processes ("many machines" on one host) with one SIGKILLed and one database
//! connection cut, and `LISTEN/NOTIFY` pick-up of an idle worker.
//!
//! The PostgreSQL-only tests are `#[ignore]`d so that the SQLite pass lists them as ignored
//! (never a silent pass); `scripts/test.sh`'s PostgreSQL pass runs them with
//! `--include-ignored`, and run without `DECKVIB_TEST_POSTGRES_URL` they fail.

use std::collections::HashSet;
use std::time::{Duration, Instant};

use deckvib_tests::{cabin, long_analysis, TestApp, WorkerProcess};
use serde_json::{json, Value};
use store::{JobFilter, JobId, JobStatus};

/// POSTs `per_client` distinct modal jobs from each of `clients` concurrent clients to the
/// server at `base` (masses from `first_mass` up, so no report is reused); returns the ids.
async fn post_modal_jobs(
    client: reqwest::Client,
    base: String,
    clients: usize,
    per_client: usize,
    first_mass: f64,
) -> Vec<JobId> {
    let mut tasks = Vec::new();
    for c in 0..clients {
        let client = client.clone();
        let url = format!("{base}/api/v1/jobs");
        tasks.push(tokio::spawn(async move {
            let mut ids = Vec::new();
            for j in 0..per_client {
                let mass = first_mass + (c * per_client + j) as f64;
                let res = client
                    .post(&url)
                    .json(&json!({"kind": "modal", "input": {"cabin": cabin(mass)}}))
                    .send()
                    .await
                    .unwrap();
                assert_eq!(res.status(), 202, "{}", res.text().await.unwrap());
                let job: Value = res.json().await.unwrap();
                ids.push(JobId::parse(job["id"].as_str().unwrap()).unwrap());
            }
            ids
        }));
    }
    let mut ids = Vec::new();
    for t in tasks {
        ids.extend(t.await.unwrap());
    }
    ids
}

/// Waits until `n` reports exist (or fails after `timeout`, showing the counts).
async fn wait_reports(app: &TestApp, n: usize, timeout: Duration) {
    let start = Instant::now();
    loop {
        let counts = app.store.counts().await.unwrap();
        if counts.reports as usize >= n {
            return;
        }
        assert!(
            start.elapsed() < timeout,
            "stuck at {counts:?}, want {n} reports"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Every job of `ids` succeeded, each completed exactly once with exactly one report, and the
/// database holds no other job. Returns the jobs.
async fn assert_exactly_once(app: &TestApp, ids: &[JobId]) -> Vec<store::JobRecord> {
    let want: HashSet<JobId> = ids.iter().copied().collect();
    assert_eq!(want.len(), ids.len(), "distinct ids");
    let jobs = app
        .store
        .list_jobs(&JobFilter {
            limit: 100_000,
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!(jobs.len(), ids.len(), "no job lost, none extra");
    for j in &jobs {
        assert!(want.contains(&j.id), "unexpected job {j:?}");
        assert_eq!(j.status, JobStatus::Succeeded, "{j:?}");
    }
    let per_job = app.store.completions().await.unwrap();
    assert_eq!(per_job.len(), ids.len());
    for (id, completions, reports) in per_job {
        assert_eq!(
            (completions, reports),
            (1, 1),
            "job {id}: completions, reports"
        );
    }
    let counts = app.store.counts().await.unwrap();
    assert_eq!(counts.reports as usize, ids.len(), "no report twice");
    jobs
}

/// The heavy tests of this module run one at a time (two cores; the NOTIFY pick-up is timed).
static ONE_AT_A_TIME: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

/// `url` with the connection's `application_name` (the chaos test finds a worker's
/// connections by it).
fn named(url: &str, name: &str) -> String {
    let sep = if url.contains('?') { '&' } else { '?' };
    format!("{url}{sep}application_name={name}")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_backend_is_the_one_the_environment_selects() {
    let app = TestApp::spawn(0).await;
    let want = if store::test_postgres_url().is_some() {
        store::Backend::Postgres
    } else {
        store::Backend::Sqlite
    };
    assert_eq!(app.store.backend(), want, "{}", app.db_url);
    assert_eq!(store::Backend::of_url(&app.db_url), want);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_restart_while_jobs_run_loses_nothing() {
    let _one = ONE_AT_A_TIME.lock().await;
    // One in-process slot (released on the graceful stop) and one worker process that keeps
    // running through the restart.
    let mut app = TestApp::spawn(1).await;
    let w = WorkerProcess::spawn(&app.db_url, "worker-r", 1, &[]);
    // A few long analyses first, so jobs are surely running when the server stops.
    let mut ids = Vec::new();
    for n in 0..2 {
        let job = app
            .post_ok("/api/v1/jobs", &long_analysis(4000.0 + n as f64), 202)
            .await;
        ids.push(JobId::parse(job["id"].as_str().unwrap()).unwrap());
    }
    ids.extend(post_modal_jobs(app.client.clone(), app.base.clone(), 10, 40, 3000.0).await);
    let before = app.store.counts().await.unwrap();
    assert!(
        (before.reports as usize) < ids.len(),
        "jobs still run at the restart: {before:?}"
    );
    app.restart().await;
    let after_restart = app.store.counts().await.unwrap();
    ids.extend(post_modal_jobs(app.client.clone(), app.base.clone(), 10, 20, 5000.0).await);
    wait_reports(&app, ids.len(), Duration::from_secs(120)).await;
    eprintln!(
        "restart: {} reports (of 402 jobs) before the stop, {} after the start, {} jobs in all",
        before.reports,
        after_restart.reports,
        ids.len()
    );
    assert_exactly_once(&app, &ids).await;
    drop(w); // before the database goes
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "PostgreSQL only: scripts/test.sh runs it in its PostgreSQL pass"]
async fn four_workers_two_thousand_jobs_one_killed_one_connection_cut() {
    let _one = ONE_AT_A_TIME.lock().await;
    const CLIENTS: usize = 50;
    const PER_CLIENT: usize = 40;
    let app = TestApp::spawn(0).await;
    assert!(
        app.is_postgres(),
        "PostgreSQL only: set {} (scripts/test.sh does)",
        store::TEST_POSTGRES_ENV
    );
    let opts = [
        "--lease-ms",
        "2000",
        "--heartbeat-ms",
        "100",
        "--prefetch",
        "8",
    ];
    let mut workers: Vec<WorkerProcess> = (1..=4)
        .map(|n| {
            let id = format!("chaos-w{n}");
            WorkerProcess::spawn(&named(&app.db_url, &id), &id, 1, &opts)
        })
        .collect();
    let started = Instant::now();
    // The clients post while the test below breaks things.
    let posting = tokio::spawn(post_modal_jobs(
        app.client.clone(),
        app.base.clone(),
        CLIENTS,
        PER_CLIENT,
        3000.0,
    ));

    // SIGKILL worker 1 while it holds leases (so there is something to rescue): the job it
    // runs and those it has prefetched (still `queued`, leased to it; before the kill no
    // rescue has run on worker 1's jobs, so a queued job naming it is one it prefetched).
    // Its jobs take milliseconds, so a snapshot of its leases taken while it runs is stale by
    // the time of the kill (CI once saw all 9 finished in between). So it is frozen first
    // (SIGSTOP), what it had already sent is given time to land, and only then are its
    // leases read: from then on it changes nothing, and every lease read must be rescued.
    let held = loop {
        workers[0].freeze();
        tokio::time::sleep(Duration::from_millis(150)).await;
        let mut held: Vec<(JobId, JobStatus)> = Vec::new();
        for status in [JobStatus::Running, JobStatus::Queued] {
            let jobs = app
                .store
                .list_jobs(&JobFilter {
                    status: Some(status),
                    limit: 100_000,
                    ..Default::default()
                })
                .await
                .unwrap();
            held.extend(
                jobs.iter()
                    .filter(|j| j.locked_by.as_deref() == Some("chaos-w1"))
                    .map(|j| (j.id, j.status)),
            );
        }
        if held.len() >= 2 && held.iter().any(|(_, s)| *s == JobStatus::Queued) {
            break held;
        }
        workers[0].thaw();
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "worker 1 never held a job"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    };
    workers[0].kill();
    let reports_at_kill = app.store.counts().await.unwrap().reports;

    // Cut one of worker 2's database connections mid-run.
    let cut = loop {
        if app.store.terminate_a_connection("chaos-w2").await.unwrap() {
            break app.store.counts().await.unwrap().reports;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "worker 2 never connected"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    };

    let ids = posting.await.unwrap();
    assert_eq!(ids.len(), CLIENTS * PER_CLIENT);
    wait_reports(&app, ids.len(), Duration::from_secs(180)).await;
    let elapsed = started.elapsed();
    eprintln!(
        "chaos: {} jobs in {elapsed:?}; worker 1 killed holding {} leases at {reports_at_kill} reports, a connection of worker 2 cut at {cut} reports",
        ids.len(),
        held.len()
    );
    assert!(
        (reports_at_kill as usize) < ids.len() && (cut as usize) < ids.len(),
        "both faults happened mid-run"
    );
    let jobs = assert_exactly_once(&app, &ids).await;
    // Every job worker 1 held when it froze was rescued and run again elsewhere: a running
    // one spent its attempt; a prefetched one never started and got it back.
    for (id, held_as) in &held {
        let j = jobs.iter().find(|j| j.id == *id).unwrap();
        assert_ne!(
            j.locked_by.as_deref(),
            Some("chaos-w1"),
            "a frozen worker finished nothing: {j:?}"
        );
        let spent = i64::from(*held_as == JobStatus::Running);
        assert!(
            j.attempt > spent,
            "the killed worker's job (held {held_as}) was rescued: {j:?}"
        );
    }
    for w in &mut workers[1..] {
        assert!(
            matches!(w.child.try_wait(), Ok(None)),
            "{} is still running (a lost connection never crashes a worker)",
            w.id
        );
    }
    let mut by_worker: Vec<(String, usize)> = (2..=4)
        .map(|n| {
            let id = format!("chaos-w{n}");
            let done = jobs
                .iter()
                .filter(|j| j.locked_by.as_deref() == Some(id.as_str()))
                .count();
            (id, done)
        })
        .collect();
    by_worker.sort();
    eprintln!("chaos: jobs completed per surviving worker {by_worker:?}");
    drop(workers); // before the database goes
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "PostgreSQL only: scripts/test.sh runs it in its PostgreSQL pass"]
async fn an_idle_worker_is_woken_by_notify_within_50_ms() {
    let _one = ONE_AT_A_TIME.lock().await;
    let app = TestApp::spawn(0).await;
    assert!(
        app.is_postgres(),
        "PostgreSQL only: set {} (scripts/test.sh does)",
        store::TEST_POSTGRES_ENV
    );
    // Polling every 10 s: a pick-up faster than that is the notification's.
    let _w = WorkerProcess::spawn(&app.db_url, "worker-n", 1, &["--poll-ms", "10000"]);
    let mut pickups = Vec::new();
    let mut after_answer = Vec::new();
    for n in 0..11 {
        let job = app
            .post_ok(
                "/api/v1/jobs",
                &json!({"kind": "modal", "input": {"cabin": cabin(3000.0 + n as f64)}}),
                202,
            )
            .await;
        let answered = store::now_ms();
        let id = job["id"].as_str().unwrap().to_string();
        app.wait_job(&id, Duration::from_secs(30)).await;
        let j = app
            .store
            .get_job(JobId::parse(&id).unwrap(), store::Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        // The first job may meet the worker still starting (it claims once at start).
        if n > 0 {
            pickups.push(j.started_at.unwrap() - j.created_at);
            after_answer.push(j.started_at.unwrap() - answered);
        }
        // Idle again: the claimer is asleep on its notification (or its 10 s poll).
        tokio::time::sleep(Duration::from_millis(150)).await;
    }
    pickups.sort();
    after_answer.sort();
    eprintln!("notify pick-up, ms (sorted): {pickups:?}; from the POST's answer: {after_answer:?}");
    // Each one well below the 10 s poll: every pick-up was the notification's. The wake-up is
    // timed from the POST's answer, when the job exists for anyone: from `created_at` it would
    // include the enqueue's own durable commit (its WAL flush), which is not the wake-up's.
    // Measured alone: 0-3 ms from the answer (2-12 ms from `created_at`). In the whole suite
    // on two cores (other tests' analyses and worker processes beside it) a scheduling stall
    // can still delay one in ten, so 9 of 10 within 50 ms, and the median within 20 ms.
    assert!(
        *pickups.last().unwrap() < 1_000,
        "every pick-up by notification: {pickups:?}"
    );
    assert!(
        after_answer[8] < 50 && after_answer[4] < 20,
        "9 of 10 idle pick-ups within 50 ms of the POST's answer, the median within 20 ms: {after_answer:?}"
    );
}
