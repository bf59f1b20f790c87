//! Cabins, vessels and the simple life of a job.

use std::time::Duration;

use deckvib_tests::{cabin, vessel, TestApp};
use serde_json::{json, Value};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cabin_modal_job_report_equals_direct_analysis() {
    let app = TestApp::spawn(2).await;
    let res = app.post("/api/v1/cabins", &cabin(4000.0)).await;
    assert_eq!(res.status(), 201);
    let location = res.headers()["location"].to_str().unwrap().to_string();
    let c: Value = res.json().await.unwrap();
    let id = c["id"].as_str().unwrap();
    assert_eq!(location, format!("/api/v1/cabins/{id}"));
    assert_eq!(c["revision"], 1);

    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin_id": id}}),
            202,
        )
        .await;
    assert_eq!(job["cabin_id"], id);
    assert_eq!(job["cabin_revision"], 1);
    let done = app
        .wait_job(job["id"].as_str().unwrap(), Duration::from_secs(20))
        .await;
    assert_eq!(done["status"], "succeeded", "{done}");
    assert_eq!(done["attempt"], 1);
    assert_eq!(done["progress"], 1.0);
    assert!(done["started_at"].is_string() && done["finished_at"].is_string());

    let report = app
        .get_json(&format!(
            "/api/v1/jobs/{}/report",
            job["id"].as_str().unwrap()
        ))
        .await;
    let direct = analysis::run(
        analysis::Kind::Modal,
        &json!({"cabin": cabin(4000.0)}),
        &analysis::NoControl,
    )
    .unwrap();
    assert_eq!(report, serde_json::to_value(&direct).unwrap());
    assert_eq!(report["input_hash"], done["input_hash"]);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn revisions_are_immutable_archive_keeps_them() {
    let app = TestApp::spawn(1).await;
    let c = app.post_ok("/api/v1/cabins", &cabin(4000.0), 201).await;
    let id = c["id"].as_str().unwrap().to_string();
    let res = app
        .put(&format!("/api/v1/cabins/{id}"), &cabin(5000.0))
        .await;
    assert_eq!(res.status(), 200);
    let r2: Value = res.json().await.unwrap();
    assert_eq!(r2["revision"], 2);
    assert_eq!(r2["spec"]["mass_kg"], 5000.0);

    let latest = app.get_json(&format!("/api/v1/cabins/{id}")).await;
    assert_eq!(
        (
            latest["revision"].clone(),
            latest["spec"]["mass_kg"].clone()
        ),
        (json!(2), json!(5000.0))
    );
    let r1 = app
        .get_json(&format!("/api/v1/cabins/{id}/revisions/1"))
        .await;
    assert_eq!(
        (r1["revision"].clone(), r1["spec"]["mass_kg"].clone()),
        (json!(1), json!(4000.0))
    );
    assert_eq!(r1["latest_revision"], 2);
    let missing = app.get(&format!("/api/v1/cabins/{id}/revisions/3")).await;
    assert_eq!(missing.status(), 404);
    assert_eq!(
        missing.headers()["content-type"],
        "application/problem+json"
    );

    // A job on an explicit old revision runs that revision and records it.
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin_id": id, "cabin_revision": 1}}),
            202,
        )
        .await;
    assert_eq!(job["cabin_revision"], 1);
    assert_eq!(
        job["input_hash"],
        analysis::report::input_hash("modal", &json!({"cabin": cabin(4000.0)}))
    );
    let latest_job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin_id": id}}),
            202,
        )
        .await;
    assert_eq!(latest_job["cabin_revision"], 2);
    let done = app
        .wait_job(job["id"].as_str().unwrap(), Duration::from_secs(20))
        .await;
    let report = app
        .get_json(&format!(
            "/api/v1/jobs/{}/report",
            done["id"].as_str().unwrap()
        ))
        .await;
    assert_eq!(report["result"]["total_mass_kg"], 4000.0);

    // Archive: still readable (every revision), not listed, no new revisions, no new jobs.
    let del = app.delete(&format!("/api/v1/cabins/{id}")).await;
    assert_eq!(del.status(), 204);
    let archived = app.get_json(&format!("/api/v1/cabins/{id}")).await;
    assert_eq!(archived["archived"], true);
    assert!(archived["archived_at"].is_string());
    app.get_json(&format!("/api/v1/cabins/{id}/revisions/1"))
        .await;
    assert_eq!(app.get_json("/api/v1/cabins").await["items"], json!([]));
    assert_eq!(
        app.get_json("/api/v1/cabins?include_archived=true").await["items"][0]["id"],
        id
    );
    let put = app
        .put(&format!("/api/v1/cabins/{id}"), &cabin(6000.0))
        .await;
    assert_eq!(put.status(), 409);
    let res = app
        .post(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin_id": id}}),
        )
        .await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["pointer"], "/input/cabin_id");
    let del = app.delete("/api/v1/cabins/nope").await;
    assert_eq!(del.status(), 404);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cursor_pagination_walks_every_item_once() {
    let app = TestApp::spawn(0).await;
    let mut ids = Vec::new();
    for i in 0..7 {
        let v = app
            .post_ok("/api/v1/vessels", &vessel(&format!("CSD {i}")), 201)
            .await;
        ids.push(v["id"].as_str().unwrap().to_string());
    }
    let mut seen = Vec::new();
    let mut cursor: Option<String> = None;
    let mut pages = 0;
    loop {
        let q = match &cursor {
            Some(c) => format!("/api/v1/vessels?limit=3&cursor={c}"),
            None => "/api/v1/vessels?limit=3".to_string(),
        };
        let page = app.get_json(&q).await;
        pages += 1;
        for item in page["items"].as_array().unwrap() {
            seen.push(item["id"].as_str().unwrap().to_string());
        }
        match page["next_cursor"].as_str() {
            Some(c) => cursor = Some(c.to_string()),
            None => break,
        }
    }
    assert_eq!(pages, 3);
    // The default catalogue's example vessel lists first (its id sorts before minted ids).
    ids.insert(0, "00000000-0000-7000-8000-000000000001".to_string());
    assert_eq!(seen, ids, "creation order, each once");

    // Jobs: the same cursor scheme, with filters.
    for m in [1000.0, 2000.0, 3000.0] {
        app.post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin": cabin(m)}}),
            202,
        )
        .await;
    }
    let p1 = app
        .get_json("/api/v1/jobs?status=queued&kind=modal&limit=2")
        .await;
    assert_eq!(p1["items"].as_array().unwrap().len(), 2);
    let c = p1["next_cursor"].as_str().unwrap();
    let p2 = app
        .get_json(&format!("/api/v1/jobs?status=queued&limit=2&cursor={c}"))
        .await;
    assert_eq!(p2["items"].as_array().unwrap().len(), 1);
    assert!(p2["next_cursor"].is_null());
    assert_eq!(
        app.get_json("/api/v1/jobs?status=succeeded").await["items"],
        json!([])
    );
    assert_eq!(
        app.get_json("/api/v1/jobs?kind=transmissibility").await["items"],
        json!([])
    );

    for (q, pointer) in [
        ("/api/v1/vessels?limit=0", "/query/limit"),
        ("/api/v1/vessels?limit=abc", "/query/limit"),
        ("/api/v1/vessels?colour=red", "/query/colour"),
        ("/api/v1/jobs?status=done", "/query/status"),
        ("/api/v1/jobs?kind=astrology", "/query/kind"),
    ] {
        let res = app.get(q).await;
        assert_eq!(res.status(), 400, "{q}");
        assert_eq!(res.headers()["content-type"], "application/problem+json");
        let p: Value = res.json().await.unwrap();
        assert_eq!(p["pointer"], pointer, "{q}: {p}");
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idempotency_key_and_report_reuse() {
    let app = TestApp::spawn(1).await;
    let body = json!({"kind": "modal", "input": {"cabin": cabin(4200.0)}});
    let send = |key: &'static str, body: Value| {
        let req = app
            .client
            .post(app.url("/api/v1/jobs"))
            .header("Idempotency-Key", key)
            .json(&body);
        async move { req.send().await.unwrap() }
    };
    let a = send("order-42", body.clone()).await;
    assert_eq!(a.status(), 202);
    let a: Value = a.json().await.unwrap();
    let b = send("order-42", body.clone()).await;
    assert_eq!(b.status(), 202);
    assert_eq!(b.headers()["idempotent-replayed"], "true");
    let b: Value = b.json().await.unwrap();
    assert_eq!(a["id"], b["id"]);
    let other = send(
        "order-42",
        json!({"kind": "modal", "input": {"cabin": cabin(9999.0)}}),
    )
    .await;
    assert_eq!(other.status(), 409);
    assert_eq!(other.headers()["content-type"], "application/problem+json");
    assert_eq!(app.store.counts().await.unwrap().jobs, 1);

    // Identical input, no key: a new job that reuses the stored report.
    let first = app
        .wait_job(a["id"].as_str().unwrap(), Duration::from_secs(20))
        .await;
    assert_eq!(first["status"], "succeeded");
    let again = app.post_ok("/api/v1/jobs", &body, 202).await;
    assert_ne!(again["id"], a["id"]);
    assert_eq!(again["status"], "succeeded");
    assert_eq!(again["reused_report_of"], a["id"]);
    assert_eq!(again["attempt"], 0);
    let r1 = app
        .get_json(&format!(
            "/api/v1/jobs/{}/report",
            a["id"].as_str().unwrap()
        ))
        .await;
    let r2 = app
        .get_json(&format!(
            "/api/v1/jobs/{}/report",
            again["id"].as_str().unwrap()
        ))
        .await;
    assert_eq!(r1, r2);
    assert_eq!(
        app.store.counts().await.unwrap().reports,
        1,
        "the report is stored once"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_queued_at_once_and_running_at_next_progress_check() {
    // No workers: the job stays queued until cancelled.
    let app = TestApp::spawn(0).await;
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin": cabin(4000.0)}}),
            202,
        )
        .await;
    let id = job["id"].as_str().unwrap();
    let res = app.post_empty(&format!("/api/v1/jobs/{id}/cancel")).await;
    assert_eq!(res.status(), 202);
    let c: Value = res.json().await.unwrap();
    assert_eq!(c["status"], "cancelled");
    assert!(c["finished_at"].is_string());
    // The job exists without a report: 409 report-not-ready with its status (not a 404).
    let report = app.get(&format!("/api/v1/jobs/{id}/report")).await;
    assert_eq!(report.status(), 409);
    assert_eq!(report.headers()["content-type"], "application/problem+json");
    let p: Value = report.json().await.unwrap();
    assert_eq!(p["type"], "https://deckvib.dev/problems/report-not-ready");
    assert_eq!(p["job_status"], "cancelled");
    let missing = app.post_empty("/api/v1/jobs/nope/cancel").await;
    assert_eq!(missing.status(), 404);
    app.stop().await;

    // One in-process worker, a long analysis: cancel while it runs.
    let app = TestApp::spawn_with(|c| {
        c.workers = Some(1);
        c.queue.heartbeat_ms = 50;
    })
    .await;
    let job = app
        .post_ok("/api/v1/jobs", &deckvib_tests::long_analysis(4000.0), 202)
        .await;
    let id = job["id"].as_str().unwrap().to_string();
    app.wait_job_until(&id, Duration::from_secs(30), |j| j["status"] == "running")
        .await;
    let res = app.post_empty(&format!("/api/v1/jobs/{id}/cancel")).await;
    assert_eq!(res.status(), 202);
    let c: Value = res.json().await.unwrap();
    assert!(
        c["status"] == "running" || c["status"] == "cancelled",
        "{c}"
    );
    assert_eq!(c["cancel_requested"], true);
    let done = app.wait_job(&id, Duration::from_secs(30)).await;
    assert_eq!(done["status"], "cancelled", "{done}");
    assert_eq!(
        app.get(&format!("/api/v1/jobs/{id}/report")).await.status(),
        409
    );
    assert_eq!(app.store.counts().await.unwrap().reports, 0);

    // A finished job cannot be cancelled.
    let quick = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin": cabin(4000.0)}}),
            202,
        )
        .await;
    let qid = quick["id"].as_str().unwrap();
    app.wait_job(qid, Duration::from_secs(20)).await;
    let res = app.post_empty(&format!("/api/v1/jobs/{qid}/cancel")).await;
    assert_eq!(res.status(), 409);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_docs_and_unknown_routes() {
    let app = TestApp::spawn(0).await;
    let h = app.get_json("/health").await;
    assert_eq!(h["status"], "ok");
    assert_eq!(h["database"], "ok");
    let docs = app.get("/docs/").await;
    assert_eq!(docs.status(), 200);
    assert!(docs.text().await.unwrap().contains("swagger"));
    let res = app.get("/api/v1/nothing-here").await;
    assert_eq!(res.status(), 404);
    assert_eq!(res.headers()["content-type"], "application/problem+json");
    let res = app
        .client
        .patch(app.url("/api/v1/jobs"))
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), 405);
    assert_eq!(res.headers()["content-type"], "application/problem+json");
    let res = app.get("/api/v1/jobs/does-not-exist").await;
    assert_eq!(res.status(), 404);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["status"], 404);
    assert!(p["detail"].as_str().unwrap().contains("does-not-exist"));
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_mechanism_is_rejected_on_submission_by_every_cabin_kind() {
    let app = TestApp::spawn(1).await;
    // Valid as a spec, but nothing restrains surge, sway and yaw: a singular stiffness matrix.
    // Each kind's parse finds it, so it is a 422 naming the free DOFs and no job exists.
    let mut mechanism = cabin(4000.0);
    for m in mechanism["mounts"].as_array_mut().unwrap() {
        m["stiffness_n_per_m"] = json!([0.0, 0.0, 1.0e6]);
    }
    for body in [
        json!({"kind": "modal", "input": {"cabin": mechanism}}),
        json!({"kind": "transmissibility", "input": {"cabin": mechanism, "frequencies_hz": [1.0, 2.0]}}),
    ] {
        let p = app.post_ok("/api/v1/jobs", &body, 422).await;
        assert_eq!(p["pointer"], "/input/cabin/mounts", "{p}");
        let detail = p["detail"].as_str().unwrap();
        assert!(
            detail.contains("mechanism") && detail.contains("surge") && detail.contains("yaw"),
            "{detail}"
        );
    }
    let jobs = app.get_json("/api/v1/jobs").await;
    assert_eq!(jobs["items"], json!([]), "{jobs}");
    app.stop().await;
}
