//! `GET /jobs/{id}/report?wait_ms=N`: a client follows a job with one request. The request
//! answers as the job finishes (committed by this server's pool, by a worker process, or
//! cancelled), or at its limit with the job's status, and never waits on a finished job.

use std::time::{Duration, Instant};

use deckvib_tests::{cabin, TestApp, WorkerProcess};
use serde_json::{json, Value};

async fn modal_job(app: &TestApp, mass_kg: f64) -> String {
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin": cabin(mass_kg)}}),
            202,
        )
        .await;
    job["id"].as_str().unwrap().to_string()
}

/// `GET …/report?wait_ms=30000` for job `id`, sent in the background: the test acts while it
/// waits.
fn wait_for_report(app: &TestApp, id: &str) -> tokio::task::JoinHandle<reqwest::Response> {
    let (client, url) = (
        app.client.clone(),
        app.url(&format!("/api/v1/jobs/{id}/report?wait_ms=30000")),
    );
    tokio::spawn(async move { client.get(url).send().await.unwrap() })
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_in_process_pool_answers_a_waiting_request_with_the_report() {
    let app = TestApp::spawn(1).await;
    for i in 0..20 {
        let id = modal_job(&app, 4000.0 + i as f64).await;
        let res = app
            .get(&format!("/api/v1/jobs/{id}/report?wait_ms=20000"))
            .await;
        let status = res.status();
        let report: Value = res.json().await.unwrap();
        assert_eq!(status, 200, "one request, the report: {report}");
        assert_eq!(report["kind"], "modal");
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_a_worker_process_runs_is_seen_by_the_waiting_request() {
    let app = TestApp::spawn(0).await;
    let id = modal_job(&app, 4100.0).await;
    let started = Instant::now();
    let waiting = wait_for_report(&app, &id);
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(!waiting.is_finished(), "no worker yet: still waiting");
    let _w = WorkerProcess::spawn(&app.db_url, "worker-w", 1, &[]);
    let res = waiting.await.unwrap();
    assert_eq!(res.status(), 200);
    assert!(started.elapsed() >= Duration::from_millis(300));
    let report: Value = res.json().await.unwrap();
    assert_eq!(report["kind"], "modal");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_wait_ends_at_its_limit_or_at_a_cancel_with_the_status() {
    let app = TestApp::spawn(0).await;
    let id = modal_job(&app, 4200.0).await;
    // No worker: at its limit the answer is the one without waiting.
    let started = Instant::now();
    let res = app
        .get(&format!("/api/v1/jobs/{id}/report?wait_ms=300"))
        .await;
    assert!(started.elapsed() >= Duration::from_millis(300));
    assert_eq!(res.status(), 409);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["type"], "https://deckvib.dev/problems/report-not-ready");
    assert_eq!(p["job_status"], "queued");

    // A cancel while it waits ends the wait with the new status.
    let waiting = wait_for_report(&app, &id);
    tokio::time::sleep(Duration::from_millis(200)).await;
    assert!(!waiting.is_finished());
    assert_eq!(
        app.post_empty(&format!("/api/v1/jobs/{id}/cancel"))
            .await
            .status(),
        202
    );
    let res = waiting.await.unwrap();
    assert_eq!(res.status(), 409);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["job_status"], "cancelled");

    // A finished job without a report, and an unknown one, answer at once whatever the wait.
    let started = Instant::now();
    let res = app
        .get(&format!("/api/v1/jobs/{id}/report?wait_ms=30000"))
        .await;
    assert_eq!(res.status(), 409);
    let missing = app
        .get("/api/v1/jobs/01937c20-1b4e-7d2a-8f11-6a0c3d9e2f70/report?wait_ms=30000")
        .await;
    assert_eq!(missing.status(), 404);
    assert!(
        started.elapsed() < Duration::from_secs(20),
        "neither waited out its 30 s"
    );
    app.stop().await;
}

#[tokio::test]
async fn a_bad_wait_is_a_400_naming_the_parameter() {
    let app = TestApp::spawn(0).await;
    let id = modal_job(&app, 4300.0).await;
    for bad in ["-1", "30001", "1.5", "soon"] {
        let res = app
            .get(&format!("/api/v1/jobs/{id}/report?wait_ms={bad}"))
            .await;
        assert_eq!(res.status(), 400, "wait_ms={bad}");
        let p: Value = res.json().await.unwrap();
        assert_eq!(p["pointer"], "/query/wait_ms", "{p}");
        assert!(p["detail"].as_str().unwrap().contains("0 to 30000"), "{p}");
    }
    let res = app.get(&format!("/api/v1/jobs/{id}/report?wait=5")).await;
    assert_eq!(res.status(), 400, "an unknown parameter is refused");
    // Nothing was changed by any of it: the job is still queued.
    assert_eq!(
        app.get_json(&format!("/api/v1/jobs/{id}")).await["status"],
        "queued"
    );
    app.stop().await;
}
