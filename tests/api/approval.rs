//! The `response` and `approval_check` kinds through the service: stored cabin and vessel
//! by id, the vessel's spectra inlined by the server (a vessel response with its pinned sea
//! state), and the references checked before any row is written.

use std::time::Duration;

use deckvib_tests::{cabin, TestApp};
use serde_json::{json, Value};

/// Fixed ids of the default catalogue.
const EXAMPLE_VESSEL: &str = "00000000-0000-7000-8000-000000000001";
const SEA_MODERATE: &str = "00000000-0000-7000-8000-000000000101";

async fn report_of(app: &TestApp, job: &Value) -> Value {
    let id = job["id"].as_str().unwrap();
    let j = app.wait_job(id, Duration::from_secs(60)).await;
    assert_eq!(j["status"], "succeeded", "{j}");
    app.get_json(&format!("/api/v1/jobs/{id}/report")).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn approval_check_of_stored_specs_names_its_findings() {
    let app = TestApp::spawn(1).await;
    let c = app.post_ok("/api/v1/cabins", &cabin(3000.0), 201).await;
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "approval_check", "input": {"cabin_id": c["id"], "vessel_id": EXAMPLE_VESSEL,
                    "use": "crew_accommodation", "rules": {"robustness_samples": 100}}}),
            202,
        )
        .await;
    assert_eq!(job["cabin_id"], c["id"]);
    let r = report_of(&app, &job).await;
    assert_eq!(r["kind"], "approval_check");
    let res = &r["result"];
    assert!(
        matches!(res["verdict"].as_str(), Some("pass" | "fail")),
        "{res}"
    );
    assert_eq!(res["rules"]["resonance_margin"], 0.2);
    assert_eq!(res["rules"]["robustness_samples"], 100);
    assert_eq!(res["comfort_guideline_mm_per_s"], json!([3.0, 6.0]));
    // The example vessel's two sea states were inlined and are named as not deck motion.
    let not_used = res["response"]["inputs"]["not_used"].as_array().unwrap();
    assert_eq!(not_used.len(), 2, "{not_used:?}");
    assert!(not_used
        .iter()
        .all(|m| m.as_str().unwrap().contains("not deck motion")));
    for f in res["findings"].as_array().unwrap() {
        assert!(
            f["rule"].is_string() && f["message"].is_string() && f["severity"].is_string(),
            "{f}"
        );
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn response_to_a_stored_vessel_response_reads_its_pinned_sea_state() {
    let app = TestApp::spawn(1).await;
    let zero = json!({"amplitude": [[0.0, 0.0, 0.0]], "phase_deg": [[0.0, 0.0, 0.0]]});
    let rao = json!({"reference_point_m": [0, 0, 0], "frequencies_hz": [0.05, 0.2, 0.5], "headings_deg": [0],
        "surge": zero, "sway": zero, "roll": zero, "pitch": zero, "yaw": zero,
        "heave": {"amplitude": [[1.0, 0.8, 0.1]], "phase_deg": [[0, -10, -90]]}});
    let resp = app
        .post_ok(
            "/api/v1/spectra",
            &json!({"name": "heave in moderate sea", "kind": "vessel_response",
            "sea_state_id": SEA_MODERATE, "rao": rao, "heading_deg": 0, "position_m": [10, 0, 4]}),
            201,
        )
        .await;
    let mut v = deckvib_tests::vessel("with response");
    v["spectrum_ids"] = json!([resp["id"]]);
    let v = app.post_ok("/api/v1/vessels", &v, 201).await;
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "response", "input": {"cabin": cabin(3000.0), "vessel_id": v["id"]}}),
            202,
        )
        .await;
    let r = report_of(&app, &job).await;
    let res = &r["result"];
    assert_eq!(res["inputs"]["broadband"], 1, "{}", res["inputs"]);
    let chair = &res["points"][0];
    assert_eq!(chair["name"], "chair");
    let z = &chair["axes"][2]["broadband"][0];
    // Heave of the deck in a sea: the cabin (modes ≥ 2.6 Hz) follows it at 0.05–0.5 Hz.
    let (cab, deck) = (
        z["velocity_rms_mm_per_s"].as_f64().unwrap(),
        z["deck_velocity_rms_mm_per_s"].as_f64().unwrap(),
    );
    assert!(
        deck > 0.0 && (cab / deck - 1.0).abs() < 0.05,
        "{cab} vs {deck}"
    );
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_references_are_422_and_store_nothing() {
    let app = TestApp::spawn(0).await;
    for (input, pointer) in [
        (
            json!({"cabin": cabin(3000.0), "vessel_id": "00000000-0000-7000-8000-00000000beef", "use": "passenger"}),
            "/input/vessel_id",
        ),
        (
            json!({"cabin": cabin(3000.0), "vessel_id": EXAMPLE_VESSEL, "vessel": {}, "use": "passenger"}),
            "/input/vessel",
        ),
        (
            json!({"cabin": cabin(3000.0), "vessel_id": EXAMPLE_VESSEL, "vessel_revision": 9, "use": "passenger"}),
            "/input/vessel_revision",
        ),
        (
            json!({"cabin": cabin(3000.0), "vessel_id": EXAMPLE_VESSEL, "use": "galley"}),
            "/input/use",
        ),
        (
            json!({"cabin": cabin(3000.0), "vessel_id": EXAMPLE_VESSEL, "use": "passenger", "spectrum_ids": ["nope"]}),
            "/input/spectrum_ids/0",
        ),
    ] {
        let res = app
            .post(
                "/api/v1/jobs",
                &json!({"kind": "approval_check", "input": input}),
            )
            .await;
        assert_eq!(res.status(), 422, "{pointer}");
        let p: Value = res.json().await.unwrap();
        let named = p["pointer"] == pointer
            || p["errors"]
                .as_array()
                .is_some_and(|es| es.iter().any(|e| e["pointer"] == pointer));
        assert!(named, "{pointer}: {p}");
    }
    let jobs = app.get_json("/api/v1/jobs").await;
    assert_eq!(jobs["items"].as_array().unwrap().len(), 0);
    app.stop().await;
}

/// `deckvib-worker check --server` against the real service: the example's two designs.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_check_cli_through_the_service_gives_the_examples_verdicts() {
    let app = TestApp::spawn(1).await;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/shanti-sagar-xvi");
    for (file, code) in [("design-rubber.json", 1), ("design-nsm.json", 0)] {
        let out = tokio::process::Command::new(deckvib_tests::worker_bin())
            .args(["check", "--server", &app.base, "--format", "json"])
            .arg(dir.join(file))
            .output()
            .await
            .expect("the worker binary runs");
        assert_eq!(
            out.status.code(),
            Some(code),
            "{file}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report: Value = serde_json::from_slice(&out.stdout).expect("the report JSON");
        assert_eq!(report["kind"], "approval_check");
        let want = if code == 0 { "pass" } else { "fail" };
        assert_eq!(report["result"]["verdict"], want);
    }
    // The check ran as jobs of the service.
    let jobs = app.get_json("/api/v1/jobs").await;
    assert_eq!(jobs["items"].as_array().unwrap().len(), 2);
    app.stop().await;
}
