//! The queue across real worker processes: crash rescue, many clients, graceful shutdown.

use std::collections::HashSet;
use std::time::{Duration, Instant};

use deckvib_tests::{cabin, long_analysis, TestApp, WorkerProcess};
use serde_json::{json, Value};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn worker_killed_mid_analysis_is_rescued_by_another() {
    let app = TestApp::spawn(0).await;
    // A short lease so the rescue comes quickly; renewals every 100 ms keep a live worker's.
    let lease = ["--lease-ms", "1000", "--heartbeat-ms", "100"];
    let mut a = WorkerProcess::spawn(&app.db_url, "worker-a", 1, &lease);

    let job = app
        .post_ok("/api/v1/jobs", &long_analysis(4000.0), 202)
        .await;
    let id = job["id"].as_str().unwrap().to_string();
    // Mid-analysis: worker A holds it and has written progress.
    let running = app
        .wait_job_until(&id, Duration::from_secs(60), |j| {
            j["status"] == "running"
                && j["worker"] == "worker-a"
                && j["progress"].as_f64().unwrap_or(0.0) > 0.0
        })
        .await;
    assert!(running["progress"].as_f64().unwrap() < 1.0, "{running}");
    a.kill();
    assert_eq!(
        app.get_json(&format!("/api/v1/jobs/{id}")).await["status"],
        "running"
    );

    let _b = WorkerProcess::spawn(&app.db_url, "worker-b", 1, &lease);
    // The whole analysis again on B: generous, since a loaded 2-core machine runs it several
    // times slower than a quiet one (seen: 80 % done at 90 s under a load of 9).
    let done = app.wait_job(&id, Duration::from_secs(240)).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    assert_eq!(done["attempt"], 2);
    assert_eq!(done["worker"], "worker-b");

    let per_job = app.store.completions().await.unwrap();
    assert_eq!(
        per_job,
        vec![(store::JobId::parse(&id).expect("a job id"), 1, 1)],
        "completed once, one report"
    );
    let report = app.get_json(&format!("/api/v1/jobs/{id}/report")).await;
    assert_eq!(report["kind"], "nonlinear_transmissibility");
    assert_eq!(report["input_hash"], done["input_hash"]);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn thousand_jobs_from_fifty_clients_on_two_worker_processes() {
    const CLIENTS: usize = 50;
    const PER_CLIENT: usize = 20;
    let app = TestApp::spawn(0).await;
    let _w1 = WorkerProcess::spawn(&app.db_url, "worker-1", 2, &["--prefetch", "8"]);
    let _w2 = WorkerProcess::spawn(&app.db_url, "worker-2", 2, &["--prefetch", "8"]);
    let started = Instant::now();

    let mut clients = Vec::new();
    for c in 0..CLIENTS {
        let client = app.client.clone();
        let url = app.url("/api/v1/jobs");
        clients.push(tokio::spawn(async move {
            let mut ids = Vec::new();
            for j in 0..PER_CLIENT {
                // Distinct inputs: every job really runs (no report reuse).
                let mass = 3000.0 + (c * PER_CLIENT + j) as f64;
                let res = client
                    .post(&url)
                    .json(&json!({"kind": "modal", "input": {"cabin": cabin(mass)}}))
                    .send()
                    .await
                    .unwrap();
                assert_eq!(res.status(), 202, "{}", res.text().await.unwrap());
                let job: Value = res.json().await.unwrap();
                ids.push(job["id"].as_str().unwrap().to_string());
            }
            ids
        }));
    }
    let mut ids = HashSet::new();
    for c in clients {
        ids.extend(c.await.unwrap());
    }
    assert_eq!(ids.len(), CLIENTS * PER_CLIENT);
    let posted = started.elapsed();

    loop {
        let counts = app.store.counts().await.unwrap();
        if counts.reports as usize >= ids.len() {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "stuck at {counts:?}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    eprintln!(
        "1000 jobs: posted in {posted:?}, all done in {:?}",
        started.elapsed()
    );

    let jobs = app.all_jobs().await;
    assert_eq!(jobs.len(), ids.len());
    let mut workers = HashSet::new();
    for j in &jobs {
        assert_eq!(j.status, store::JobStatus::Succeeded, "{j:?}");
        assert_eq!(j.attempt, 1, "{j:?}");
        workers.insert(j.locked_by.clone().unwrap());
    }
    assert_eq!(
        workers.len(),
        2,
        "both worker processes took jobs: {workers:?}"
    );
    let per_job = app.store.completions().await.unwrap();
    assert_eq!(per_job.len(), ids.len());
    for (id, completions, reports) in per_job {
        assert_eq!((completions, reports), (1, 1), "job {id}");
    }
    let counts = app.store.counts().await.unwrap();
    assert_eq!(counts.reports as usize, ids.len(), "no report twice");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigterm_releases_an_unfinished_job_without_spending_its_attempt() {
    let app = TestApp::spawn(0).await;
    let mut w = WorkerProcess::spawn(
        &app.db_url,
        "worker-t",
        1,
        &["--heartbeat-ms", "50", "--shutdown-grace-ms", "0"],
    );
    let job = app
        .post_ok("/api/v1/jobs", &long_analysis(4000.0), 202)
        .await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_job_until(&id, Duration::from_secs(60), |j| {
        j["status"] == "running" && j["progress"].as_f64().unwrap_or(0.0) > 0.0
    })
    .await;
    let status = w.terminate();
    assert!(
        status.success(),
        "worker exits cleanly on SIGTERM: {status:?}"
    );
    let j = app.get_json(&format!("/api/v1/jobs/{id}")).await;
    // Either it finished within the stop, or it went back to the queue unspent.
    match j["status"].as_str().unwrap() {
        "queued" => assert_eq!(j["attempt"], 0, "{j}"),
        "succeeded" => assert_eq!(j["attempt"], 1, "{j}"),
        other => panic!("unexpected status {other}: {j}"),
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_prefetched_job_stays_queued_until_its_slot_frees() {
    let app = TestApp::spawn(0).await;
    // One slot, one job prefetched behind it; polling every 20 ms (SQLite has no NOTIFY).
    let _w = WorkerProcess::spawn(
        &app.db_url,
        "worker-p",
        1,
        &["--prefetch", "1", "--poll-ms", "20"],
    );
    let first = app
        .post_ok("/api/v1/jobs", &long_analysis(4000.0), 202)
        .await;
    let first = first["id"].as_str().unwrap().to_string();
    app.wait_job_until(&first, Duration::from_secs(60), |j| {
        j["status"] == "running" && j["worker"] == "worker-p"
    })
    .await;
    // The second one is shorter (400 frequencies instead of 2,000) but long enough to be seen
    // running.
    let mut shorter = long_analysis(4001.0);
    shorter["input"]["frequencies_hz"]["points"] = json!(400);
    let second = app.post_ok("/api/v1/jobs", &shorter, 202).await;
    let second = second["id"].as_str().unwrap().to_string();
    // Prefetched by the worker (its lease names it) while the first runs: still queued, not
    // started.
    let waiting = app
        .wait_job_until(&second, Duration::from_secs(30), |j| {
            j["worker"] == "worker-p"
        })
        .await;
    assert_eq!(waiting["status"], "queued", "{waiting}");
    assert!(waiting["started_at"].is_null(), "{waiting}");
    assert_eq!(waiting["progress"], 0.0, "{waiting}");
    let running = app.get_json(&format!("/api/v1/jobs/{first}")).await;
    assert_eq!(running["status"], "running", "{running}");
    // Still queued a while later (it waits for the slot, its lease renewed meanwhile).
    tokio::time::sleep(Duration::from_millis(300)).await;
    let still = app.get_json(&format!("/api/v1/jobs/{second}")).await;
    assert_eq!(
        (still["status"].as_str(), still["started_at"].is_null()),
        (Some("queued"), true),
        "{still}"
    );

    // The slot frees (the first is cancelled): the second starts then, and succeeds.
    let cancel_at = store::now_ms();
    let res = app
        .post_empty(&format!("/api/v1/jobs/{first}/cancel"))
        .await;
    assert_eq!(res.status(), 202, "{}", res.text().await.unwrap());
    let started = app
        .wait_job_until(&second, Duration::from_secs(60), |j| {
            j["status"] != "queued"
        })
        .await;
    assert_eq!(started["status"], "running", "{started}");
    assert!(!started["started_at"].is_null(), "{started}");
    let done = app.wait_job(&second, Duration::from_secs(120)).await;
    assert_eq!(done["status"], "succeeded", "{done}");
    assert_eq!(done["attempt"], 1, "{done}");
    let rec = app
        .store
        .get_job(store::JobId::parse(&second).unwrap(), store::Scope::Yard)
        .await
        .unwrap()
        .unwrap();
    assert!(
        rec.started_at.unwrap() >= cancel_at,
        "started when the slot freed, not when prefetched: {rec:?}"
    );
    let first_done = app.get_json(&format!("/api/v1/jobs/{first}")).await;
    assert_eq!(first_done["status"], "cancelled", "{first_done}");
    app.stop().await;
}

/// The soak of docs/design.md ("A budget per job"): poison mixed into 1,000 ordinary jobs on
/// two worker processes (both backends: the PostgreSQL pass runs this binary again). Every
/// ordinary job succeeds exactly once; every runaway one fails once as `budget-exceeded`;
/// every absurd request is a 422 and never a job; afterwards no slot is busy (a new job runs
/// at once on each worker).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn poison_inputs_among_a_thousand_jobs_end_and_leave_every_slot_free() {
    const ORDINARY: usize = 1000;
    const RUNAWAY: usize = 10;
    const ABSURD: usize = 20;
    let app = TestApp::spawn(0).await;
    let args = [
        "--prefetch",
        "8",
        "--heartbeat-ms",
        "100",
        "--job-budgets",
        "nonlinear_transmissibility=0.5",
    ];
    let _w1 = WorkerProcess::spawn(&app.db_url, "soak-1", 2, &args);
    let _w2 = WorkerProcess::spawn(&app.db_url, "soak-2", 2, &args);
    let started = Instant::now();
    let mut ordinary = HashSet::new();
    let mut runaway = HashSet::new();
    let mut refused = 0;
    for i in 0..ORDINARY + RUNAWAY + ABSURD {
        let (body, kind) = if i % 100 == 50 && runaway.len() < RUNAWAY {
            (long_analysis(4000.0 + i as f64), "runaway")
        } else if i % 50 == 7 && refused < ABSURD {
            let mut c = cabin(3000.0);
            c["mounts"][i % 4]["stiffness_n_per_m"][i % 3] = json!(1e300);
            (json!({"kind": "modal", "input": {"cabin": c}}), "absurd")
        } else if ordinary.len() < ORDINARY {
            let c = cabin(3000.0 + i as f64);
            (json!({"kind": "modal", "input": {"cabin": c}}), "ordinary")
        } else if runaway.len() < RUNAWAY {
            (long_analysis(4000.0 + i as f64), "runaway")
        } else {
            let mut c = cabin(3000.0);
            c["mass_kg"] = json!(1e300);
            (json!({"kind": "modal", "input": {"cabin": c}}), "absurd")
        };
        let res = app.post("/api/v1/jobs", &body).await;
        let status = res.status().as_u16();
        let v: Value = res.json().await.unwrap();
        if kind == "absurd" {
            assert_eq!(status, 422, "{v}");
            refused += 1;
            continue;
        }
        assert_eq!(status, 202, "{v}");
        let id = v["id"].as_str().unwrap().to_string();
        if kind == "ordinary" {
            ordinary.insert(id);
        } else {
            runaway.insert(id);
        }
    }
    assert_eq!(
        (ordinary.len(), runaway.len(), refused),
        (ORDINARY, RUNAWAY, ABSURD)
    );
    let all = ORDINARY + RUNAWAY;
    let jobs = loop {
        let jobs = app.all_jobs().await;
        let open = jobs
            .iter()
            .filter(|j| {
                matches!(
                    j.status,
                    store::JobStatus::Queued | store::JobStatus::Running
                )
            })
            .count();
        if jobs.len() == all && open == 0 {
            break jobs;
        }
        assert!(
            started.elapsed() < Duration::from_secs(180),
            "{open} still open"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let took = started.elapsed();
    for j in &jobs {
        let id = j.id.to_string();
        if ordinary.contains(&id) {
            assert_eq!(
                (j.status, j.attempt),
                (store::JobStatus::Succeeded, 1),
                "{j:?}"
            );
        } else {
            assert_eq!(
                (j.status, j.attempt),
                (store::JobStatus::Failed, 1),
                "{j:?}"
            );
            let e = j.error.as_deref().unwrap_or("");
            assert!(e.starts_with("budget-exceeded"), "{j:?}");
        }
    }
    let per_job = app.store.completions().await.unwrap();
    let reported: Vec<_> = per_job.iter().filter(|(_, _, r)| *r > 0).collect();
    assert_eq!(
        reported.len(),
        ORDINARY,
        "a report for every ordinary job, none for poison"
    );
    for (id, completions, reports) in &per_job {
        let expected = if ordinary.contains(&id.to_string()) {
            (1, 1)
        } else {
            (0, 0)
        };
        assert_eq!((*completions, *reports), expected, "job {id}");
    }
    // No slot stays busy: four new jobs (one per slot) run at once.
    let after = Instant::now();
    let mut fresh = Vec::new();
    for i in 0..4 {
        let v = app
            .post_ok(
                "/api/v1/jobs",
                &json!({"kind": "modal", "input": {"cabin": cabin(9000.0 + i as f64)}}),
                202,
            )
            .await;
        fresh.push(v["id"].as_str().unwrap().to_string());
    }
    for id in &fresh {
        let done = app.wait_job(id, Duration::from_secs(10)).await;
        assert_eq!(done["status"], "succeeded", "{done}");
    }
    eprintln!(
        "soak ({}): {ORDINARY} ordinary + {RUNAWAY} runaway jobs and {ABSURD} absurd requests in {took:?}; four new jobs done {:?} later",
        if app.is_postgres() { "PostgreSQL" } else { "SQLite" },
        after.elapsed()
    );
    app.stop().await;
}
