//! No input makes an analysis run without end: absurd numbers are refused when submitted or
//! stored, a job past its wall-clock budget fails as `budget-exceeded` without a retry (its
//! slot free again for the next job), and a cancel stops a running analysis within a second.

use std::time::{Duration, Instant};

use deckvib_tests::{cabin, long_analysis, TestApp};
use serde_json::{json, Value};

/// The input that once sent the modal solver into an endless loop: a finite stiffness near
/// the largest double. Now a 422 that names the field, the bound and the value — on a job and
/// on a stored cabin alike; and a layout that restrains nothing is refused when saved.
#[tokio::test]
async fn absurd_numbers_and_mechanisms_are_refused_before_anything_runs() {
    let app = TestApp::spawn(1).await;
    let mut c = cabin(3000.0);
    c["mounts"][0]["stiffness_n_per_m"] = json!([1.7e308, 4e5, 1e6]);
    for (path, body) in [
        (
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin": c}}),
        ),
        ("/api/v1/cabins", c.clone()),
    ] {
        let res = app.post(path, &body).await;
        assert_eq!(res.status(), 422, "{path}");
        let p: Value = res.json().await.unwrap();
        let e = p["errors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| {
                e["pointer"]
                    .as_str()
                    .unwrap()
                    .ends_with("mounts/0/stiffness_n_per_m/0")
            })
            .unwrap_or_else(|| panic!("{path}: {p}"));
        let detail = e["detail"].as_str().unwrap();
        assert!(
            detail.contains("1e12") && detail.contains("1.7e308"),
            "{detail}"
        );
    }
    // A single mount with no horizontal stiffness restrains neither sway nor surge nor yaw.
    let mut one = cabin(3000.0);
    one["mounts"] = json!([{"name": "only", "position_m": [0.0, 0.0, 0.0], "stiffness_n_per_m": [0.0, 0.0, 1e6]}]);
    let res = app.post("/api/v1/cabins", &one).await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["errors"][0]["pointer"], "/mounts", "{p}");
    assert!(
        p["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("mechanism"),
        "{p}"
    );
    // Nothing was stored, nothing enqueued.
    assert_eq!(app.count("/api/v1/cabins").await, 0);
    assert_eq!(app.count("/api/v1/jobs").await, 0);
    app.stop().await;
}

async fn wait_terminal(app: &TestApp, id: &str, within: Duration) -> Value {
    let start = Instant::now();
    loop {
        let j = app.get_json(&format!("/api/v1/jobs/{id}")).await;
        if matches!(
            j["status"].as_str(),
            Some("succeeded" | "failed" | "cancelled")
        ) {
            return j;
        }
        assert!(
            start.elapsed() < within,
            "not finished within {within:?}: {j}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// One slot; a long analysis with a 1 s budget fails as budget-exceeded on its first attempt
/// (no retry: it would run out of time again), and the modal job queued behind it runs.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_past_its_budget_fails_once_and_frees_its_slot() {
    let app = TestApp::spawn_with(|c| {
        c.workers = Some(1);
        c.queue.heartbeat_ms = 100;
        c.queue.job_budgets =
            worker::budgets::Budgets::parse("nonlinear_transmissibility=1").unwrap();
    })
    .await;
    let long = app
        .post_ok("/api/v1/jobs", &long_analysis(4000.0), 202)
        .await;
    let long = long["id"].as_str().unwrap().to_string();
    let next = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin": cabin(3000.0)}}),
            202,
        )
        .await;
    let next = next["id"].as_str().unwrap().to_string();
    let t0 = Instant::now();
    let failed = wait_terminal(&app, &long, Duration::from_secs(30)).await;
    let took = t0.elapsed();
    assert_eq!(failed["status"], "failed", "{failed}");
    assert_eq!(failed["attempt"], 1, "no retry: {failed}");
    let error = failed["error"].as_str().unwrap();
    assert!(error.starts_with("budget-exceeded"), "{error}");
    assert!(error.contains("1 s"), "{error}");
    // The budget (1 s) plus a heartbeat and a checkpoint, far from the ~5 s the analysis takes.
    assert!(took < Duration::from_secs(4), "stopped after {took:?}");
    let done = wait_terminal(&app, &next, Duration::from_secs(30)).await;
    assert_eq!(
        done["status"], "succeeded",
        "the slot is free again: {done}"
    );
    eprintln!("budget: the 1 s job failed {took:?} after it was queued; the next one then ran");
    app.stop().await;
}

/// A cancel stops a running analysis within a second: the stop flag is polled inside the
/// time integration, not only between frequency points.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancel_stops_a_running_analysis_within_a_second() {
    let app = TestApp::spawn_with(|c| {
        c.workers = Some(1);
        c.queue.heartbeat_ms = 100;
    })
    .await;
    // About 5 s of work (the polling inside a point is shown by the analysis' own test,
    // `a_stop_request_ends_a_sweep_inside_its_only_point`).
    let job = app
        .post_ok("/api/v1/jobs", &long_analysis(4000.0), 202)
        .await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_job_until(&id, Duration::from_secs(30), |j| j["status"] == "running")
        .await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    let t0 = Instant::now();
    let res = app.post_empty(&format!("/api/v1/jobs/{id}/cancel")).await;
    assert_eq!(res.status(), 202);
    let done = wait_terminal(&app, &id, Duration::from_secs(10)).await;
    let took = t0.elapsed();
    if done["status"] == "succeeded" {
        // Finished before the cancel arrived: nothing to measure (the job was too short).
        panic!("the analysis finished before the cancel: make it longer ({done})");
    }
    assert_eq!(done["status"], "cancelled", "{done}");
    assert!(took < Duration::from_secs(1), "cancelled after {took:?}");
    eprintln!("cancel: the running analysis was cancelled {took:?} after the request");
    app.stop().await;
}
