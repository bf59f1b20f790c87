//! The excitation view of a vessel and the default catalogue a fresh database starts with.

use deckvib_tests::{vessel, TestApp};
use serde_json::{json, Value};

/// Fixed id of the example vessel of the default catalogue.
const EXAMPLE_VESSEL: &str = "00000000-0000-7000-8000-000000000001";
const SEA_MODERATE: &str = "00000000-0000-7000-8000-000000000101";

fn close(a: &Value, b: f64) -> bool {
    a.as_f64().is_some_and(|a| (a - b).abs() < 1e-9)
}

async fn problem(app: &TestApp, res: reqwest::Response, status: u16, pointer: &str) {
    let _ = app;
    assert_eq!(res.status().as_u16(), status);
    let p: Value = res.json().await.unwrap();
    let named = p["pointer"] == pointer
        || p["errors"]
            .as_array()
            .is_some_and(|es| es.iter().any(|e| e["pointer"] == pointer));
    assert!(named, "expected pointer {pointer}: {p}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn fresh_server_lists_the_example_vessel_with_its_window() {
    let app = TestApp::spawn(0).await;
    let list = app.get_json("/api/v1/vessels").await;
    let items = list["items"].as_array().unwrap();
    assert_eq!(items.len(), 1, "{list}");
    assert_eq!(items[0]["id"], EXAMPLE_VESSEL);
    assert_eq!(items[0]["spec"]["length_overall_m"], 104.0);
    assert_eq!(items[0]["spec"]["sources"][0]["typical"], true);

    let e = app
        .get_json(&format!("/api/v1/vessels/{EXAMPLE_VESSEL}/excitation"))
        .await;
    // The gaps between every band the approval check keeps modes off: the cutter's shaft
    // rate (to 40/60 Hz) and blade passing bound the one window; its ×2 and ×3 harmonics
    // and the pumps' shaft rates close the thesis' 4–10 Hz gap.
    let w = e["windows"].as_array().unwrap();
    assert_eq!(w.len(), 1, "{e}");
    assert!(
        close(&w[0]["gap_min_hz"], 40.0 / 60.0) && close(&w[0]["gap_max_hz"], 2.0),
        "{w:?}"
    );
    assert!(
        close(&w[0]["min_hz"], 0.8) && close(&w[0]["max_hz"], 1.6),
        "{w:?}"
    );
    assert!(close(&e["margin"], 0.2));
    assert!(close(&e["target_hz"], (0.8f64 * 1.6).sqrt()));
    // Both seeded sea states, each below the typical 0.3 Hz wave-motion limit.
    let seas = e["sea_states"].as_array().unwrap();
    assert_eq!(seas.len(), 2);
    assert_eq!(seas[0]["spectrum_id"], SEA_MODERATE);
    assert!(
        seas.iter().all(|s| s["max_hz"].as_f64().unwrap() < 0.3),
        "{seas:?}"
    );
    // Bands carry their origin; the cutter's first blade passing is primary, 2–4 Hz.
    let bpf = e["bands"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["source"] == "cutter" && b["origin"]["type"] == "blade_passing")
        .unwrap();
    assert!(close(&bpf["min_hz"], 2.0) && close(&bpf["max_hz"], 4.0) && bpf["primary"] == true);
    assert_eq!(
        bpf["origin"],
        json!({"type": "blade_passing", "blades": 6, "harmonic": 1})
    );
    assert_eq!(
        e["plot"]["spec"]["$schema"],
        "https://vega.github.io/schema/vega-lite/v5.json"
    );

    // A wider margin narrows the window (0.667·1.45 to 2·0.55) and then closes it (0.5).
    let e = app
        .get_json(&format!(
            "/api/v1/vessels/{EXAMPLE_VESSEL}/excitation?margin=0.45&revision=1"
        ))
        .await;
    let w = &e["windows"][0];
    assert!(
        close(&w["min_hz"], 1.45 * 40.0 / 60.0) && close(&w["max_hz"], 1.1),
        "{e}"
    );
    let e = app
        .get_json(&format!(
            "/api/v1/vessels/{EXAMPLE_VESSEL}/excitation?margin=0.5&revision=1"
        ))
        .await;
    assert_eq!(e["windows"].as_array().unwrap().len(), 0, "{e}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sources_and_spectrum_references_are_checked() {
    let app = TestApp::spawn(0).await;
    let mut v = vessel("CSD with pumps");
    v.as_object_mut().unwrap().remove("cutter");
    v["sources"] = json!([
        {"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6},
        {"kind": "pump", "name": "pump", "rpm": 216.0, "blades": 3}
    ]);
    v["spectrum_ids"] = json!([SEA_MODERATE]);
    let stored = app.post_ok("/api/v1/vessels", &v, 201).await;
    let id = stored["id"].as_str().unwrap();
    let e = app
        .get_json(&format!("/api/v1/vessels/{id}/excitation?margin=0"))
        .await;
    // Without a wave-motion limit the thesis' 0.3 Hz bounds the lowest window, as in the
    // approval check; the sea state's own 1 % band lies below it.
    let sea_hi = e["sea_states"][0]["max_hz"].as_f64().unwrap();
    assert!(sea_hi < 0.3, "{e}");
    assert!(close(&e["bands"][0]["max_hz"], 0.3), "{e}");
    assert!(close(&e["windows"][0]["gap_min_hz"], 0.3), "{e}");
    assert!(close(&e["windows"][0]["gap_max_hz"], 20.0 / 60.0), "{e}");

    // The legacy cutter still reads as a cutter source.
    let legacy = app.post_ok("/api/v1/vessels", &vessel("legacy"), 201).await;
    let lid = legacy["id"].as_str().unwrap();
    let e = app
        .get_json(&format!("/api/v1/vessels/{lid}/excitation"))
        .await;
    // Wave motion (the thesis' 0.3 Hz), then the cutter: shaft rate, blade passing ×1…
    assert_eq!(e["bands"][1]["source"], "cutter");
    assert_eq!(e["bands"][2]["origin"]["type"], "blade_passing");
    assert!(close(&e["bands"][2]["min_hz"], 2.0), "{e}");

    // Bad input: a 4xx naming the field, nothing stored.
    let before = app.get_json("/api/v1/vessels?limit=500").await["items"]
        .as_array()
        .unwrap()
        .len();
    let mut missing = v.clone();
    missing["spectrum_ids"] = json!([SEA_MODERATE, "0193c1e8-8f2a-7cc1-9a53-2f0d8e0e4b11"]);
    let res = app.post("/api/v1/vessels", &missing).await;
    problem(&app, res, 422, "/spectrum_ids/1").await;
    let mut dup = v.clone();
    dup["sources"][1]["name"] = json!("cutter");
    let res = app.post("/api/v1/vessels", &dup).await;
    problem(&app, res, 422, "/sources/1/name").await;
    let mut both = v.clone();
    both["cutter"] = json!({"blades": 6, "rpm_min": 20.0, "rpm_max": 40.0});
    let res = app.put(&format!("/api/v1/vessels/{id}"), &both).await;
    problem(&app, res, 422, "/cutter").await;
    let after = app.get_json("/api/v1/vessels?limit=500").await["items"]
        .as_array()
        .unwrap()
        .len();
    assert_eq!(before, after);
    assert_eq!(
        app.get_json(&format!("/api/v1/vessels/{id}")).await["latest_revision"],
        1
    );

    for (q, ptr) in [
        ("margin=-0.1", "/query/margin"),
        ("margin=0.95", "/query/margin"),
        ("margin=abc", "/query/margin"),
        ("margin=NaN", "/query/margin"),
        ("revision=0", "/query/revision"),
    ] {
        let res = app
            .get(&format!("/api/v1/vessels/{id}/excitation?{q}"))
            .await;
        problem(&app, res, 422, ptr).await;
    }
    let res = app
        .get(&format!("/api/v1/vessels/{id}/excitation?colour=red"))
        .await;
    problem(&app, res, 400, "/query/colour").await;
    for path in [
        "/api/v1/vessels/0193c1e8-8f2a-7cc1-9a53-2f0d8e0e4b11/excitation".to_string(),
        format!("/api/v1/vessels/{id}/excitation?revision=7"),
    ] {
        assert_eq!(app.get(&path).await.status().as_u16(), 404, "{path}");
    }
    app.stop().await;
}
