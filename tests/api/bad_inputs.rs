//! A table of bad requests: each gets the right 4xx problem+json naming the field, and the
//! database is unchanged.

use deckvib_tests::{cabin, vessel, TestApp};
use serde_json::{json, Value};

struct Case {
    name: &'static str,
    method: &'static str,
    path: String,
    content_type: &'static str,
    body: Vec<u8>,
    status: u16,
    /// Expected JSON pointer of the problem (None: no pointer expected).
    pointer: Option<&'static str>,
}

fn case(name: &'static str, path: &str, body: Value, status: u16, pointer: &'static str) -> Case {
    Case {
        name,
        method: "POST",
        path: path.to_string(),
        content_type: "application/json",
        body: serde_json::to_vec(&body).unwrap(),
        status,
        pointer: Some(pointer),
    }
}

/// The 1-DOF isolator of examples/nonlinear_transmissibility.json.
fn isolator() -> Value {
    json!({"mass_kg": 1000.0, "main_stiffness_n_per_m": 78956.8,
        "secondary_stiffness_n_per_m": 59217.6, "bar_length_m": 0.3,
        "preload_compression_m": 0.1, "damping_ratio": 0.03})
}

fn with(mut v: Value, pointer: &str, x: Value) -> Value {
    *v.pointer_mut(pointer)
        .unwrap_or_else(|| panic!("{pointer}")) = x;
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_inputs_get_the_right_problem_and_store_nothing() {
    let app = TestApp::spawn(1).await;
    // One stored cabin, so that references and PUT can be tested too.
    let stored = app.post_ok("/api/v1/cabins", &cabin(4000.0), 201).await;
    let sid = stored["id"].as_str().unwrap().to_string();

    let mut unknown_field = cabin(4000.0);
    unknown_field["colour"] = json!("red");
    let mut non_pd = cabin(4000.0);
    non_pd.as_object_mut().unwrap().remove("box_m");
    non_pd["inertia_kg_m2"] =
        json!({"ixx": 1000.0, "iyy": 1000.0, "izz": 1000.0, "ixy": 2000.0, "ixz": 0.0, "iyz": 0.0});
    let mut big = cabin(4000.0);
    big["description"] = json!("x".repeat(3 * 1024 * 1024));

    let cabin_nan = String::from_utf8(serde_json::to_vec(&cabin(4000.0)).unwrap())
        .unwrap()
        .replace("4000.0", "NaN");
    let cases = vec![
        Case {
            name: "malformed JSON",
            method: "POST",
            path: "/api/v1/cabins".into(),
            content_type: "application/json",
            body: br#"{"mass_kg": 4000, "cog_m": [0, 0"#.to_vec(),
            status: 400,
            pointer: Some(""),
        },
        Case {
            name: "NaN (not JSON)",
            method: "POST",
            path: "/api/v1/cabins".into(),
            content_type: "application/json",
            body: cabin_nan.into_bytes(),
            status: 400,
            pointer: Some(""),
        },
        case(
            "wrong type",
            "/api/v1/cabins",
            with(cabin(4000.0), "/mass_kg", json!("heavy")),
            422,
            "/mass_kg",
        ),
        case(
            "wrong type in array",
            "/api/v1/cabins",
            with(cabin(4000.0), "/cog_m/1", json!(true)),
            422,
            "/cog_m/1",
        ),
        case(
            "negative mass",
            "/api/v1/cabins",
            with(cabin(4000.0), "/mass_kg", json!(-4000.0)),
            422,
            "/mass_kg",
        ),
        case(
            "negative stiffness",
            "/api/v1/cabins",
            with(cabin(4000.0), "/mounts/2/stiffness_n_per_m/2", json!(-1.0)),
            422,
            "/mounts/2/stiffness_n_per_m/2",
        ),
        case(
            "non-positive-definite inertia",
            "/api/v1/cabins",
            non_pd.clone(),
            422,
            "/inertia_kg_m2",
        ),
        case(
            "unknown field",
            "/api/v1/cabins",
            unknown_field.clone(),
            422,
            "/colour",
        ),
        case(
            "missing field",
            "/api/v1/cabins",
            json!({"mass_kg": 1.0}),
            422,
            "/cog_m",
        ),
        Case {
            name: "oversized body",
            method: "POST",
            path: "/api/v1/cabins".into(),
            content_type: "application/json",
            body: serde_json::to_vec(&big).unwrap(),
            status: 413,
            pointer: Some(""),
        },
        Case {
            name: "wrong content type",
            method: "POST",
            path: "/api/v1/cabins".into(),
            content_type: "text/plain",
            body: serde_json::to_vec(&cabin(4000.0)).unwrap(),
            status: 415,
            pointer: None,
        },
        Case {
            name: "PUT with a negative mass",
            method: "PUT",
            path: format!("/api/v1/cabins/{sid}"),
            content_type: "application/json",
            body: serde_json::to_vec(&with(cabin(4000.0), "/mass_kg", json!(-1.0))).unwrap(),
            status: 422,
            pointer: Some("/mass_kg"),
        },
        case(
            "vessel draught over depth",
            "/api/v1/vessels",
            with(vessel("V"), "/draught_m", json!(9.0)),
            422,
            "/draught_m",
        ),
        case(
            "vessel unknown type",
            "/api/v1/vessels",
            with(vessel("V"), "/vessel_type", json!("yacht")),
            422,
            "/vessel_type",
        ),
        case(
            "unknown kind",
            "/api/v1/jobs",
            json!({"kind": "astrology", "input": {"cabin": cabin(4000.0)}}),
            422,
            "/kind",
        ),
        case(
            "approval check without its cabin",
            "/api/v1/jobs",
            json!({"kind": "approval_check", "input": {}}),
            422,
            "/input/cabin",
        ),
        case(
            "kind of wrong type",
            "/api/v1/jobs",
            json!({"kind": 7, "input": {}}),
            422,
            "/kind",
        ),
        case(
            "unknown job field",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin": cabin(4000.0)}, "urgent": true}),
            422,
            "/urgent",
        ),
        case(
            "input not an object",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": [1, 2]}),
            422,
            "/input",
        ),
        case(
            "negative mass inline",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin": with(cabin(4000.0), "/mass_kg", json!(-1.0))}}),
            422,
            "/input/cabin/mass_kg",
        ),
        case(
            "non-positive-definite inertia inline",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin": non_pd}}),
            422,
            "/input/cabin/inertia_kg_m2",
        ),
        case(
            "unknown field in input",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin": unknown_field}}),
            422,
            "/input/cabin/colour",
        ),
        case(
            "unknown cabin id",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin_id": "nope"}}),
            422,
            "/input/cabin_id",
        ),
        case(
            "unknown cabin revision",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin_id": sid, "cabin_revision": 9}}),
            422,
            "/input/cabin_revision",
        ),
        case(
            "cabin and cabin_id",
            "/api/v1/jobs",
            json!({"kind": "modal", "input": {"cabin_id": sid, "cabin": cabin(1.0)}}),
            422,
            "/input/cabin",
        ),
        case(
            "bad frequency grid",
            "/api/v1/jobs",
            json!({"kind": "transmissibility", "input": {"cabin": cabin(4000.0), "frequencies_hz": {"start": 10.0, "stop": 1.0, "points": 10}}}),
            422,
            "/input/frequencies_hz/stop",
        ),
        case(
            "absurd frequency in a list",
            "/api/v1/jobs",
            json!({"kind": "transmissibility", "input": {"cabin": cabin(4000.0), "frequencies_hz": [0.0, 1.0e308]}}),
            422,
            "/input/frequencies_hz/1",
        ),
        case(
            "range above the highest frequency",
            "/api/v1/jobs",
            json!({"kind": "transmissibility", "input": {"cabin": cabin(4000.0), "frequencies_hz": {"start": 1.0, "stop": 2.0e4, "points": 10}}}),
            422,
            "/input/frequencies_hz/stop",
        ),
        case(
            "nonlinear job over its steady-state cap",
            "/api/v1/jobs",
            json!({"kind": "nonlinear_transmissibility", "input": {"isolator": isolator(),
                "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": 20000},
                "base_amplitudes_m": vec![0.005; 1000]}}),
            422,
            "/input/frequencies_hz",
        ),
        case(
            "cutter without blades",
            "/api/v1/vessels",
            with(vessel("V"), "/cutter/blades", json!(0)),
            422,
            "/cutter/blades",
        ),
        case(
            "cutter with negative blades",
            "/api/v1/vessels",
            with(vessel("V"), "/cutter/blades", json!(-2)),
            422,
            "/cutter/blades",
        ),
        Case {
            name: "oversized job",
            method: "POST",
            path: "/api/v1/jobs".into(),
            content_type: "application/json",
            body: serde_json::to_vec(&json!({"kind": "modal", "input": {"cabin": big}})).unwrap(),
            status: 413,
            pointer: Some(""),
        },
        Case {
            name: "job without content type",
            method: "POST",
            path: "/api/v1/jobs".into(),
            content_type: "",
            body: b"{}".to_vec(),
            status: 415,
            pointer: None,
        },
    ];

    let before = app.store.counts().await.unwrap();
    for c in &cases {
        let mut req = match c.method {
            "PUT" => app.client.put(app.url(&c.path)),
            _ => app.client.post(app.url(&c.path)),
        };
        if !c.content_type.is_empty() {
            req = req.header("content-type", c.content_type);
        }
        let res = req.body(c.body.clone()).send().await.unwrap();
        let status = res.status().as_u16();
        let ct = res.headers()["content-type"].to_str().unwrap().to_string();
        let text = res.text().await.unwrap();
        assert_eq!(status, c.status, "{}: {text}", c.name);
        assert_eq!(ct, "application/problem+json", "{}", c.name);
        let p: Value =
            serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}: {text}", c.name));
        assert_eq!(p["status"], c.status, "{}", c.name);
        assert!(
            p["type"].as_str().unwrap().starts_with("https://"),
            "{}",
            c.name
        );
        assert!(
            p["title"].is_string() && p["detail"].is_string(),
            "{}",
            c.name
        );
        if let Some(ptr) = c.pointer {
            assert!(
                p["pointer"] == ptr
                    || p["errors"]
                        .as_array()
                        .is_some_and(|es| es.iter().any(|e| e["pointer"] == ptr)),
                "{}: expected pointer {ptr}: {p}",
                c.name
            );
        }
        // Internal details never reach the client.
        assert!(
            !text.contains("sqlx") && !text.contains("SQLITE"),
            "{}: {text}",
            c.name
        );
    }
    let after = app.store.counts().await.unwrap();
    assert_eq!(before, after, "bad requests stored nothing");
    app.stop().await;
}

/// The limits that protect the service answer 422 naming the limit (a client can act on it),
/// and a job just under a cap is accepted.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn limits_name_their_cap() {
    let app = TestApp::spawn(0).await;
    // Every rule broken, joined (the cap's is one of them).
    let detail = |p: &Value| {
        p["errors"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|e| e["detail"].as_str().unwrap_or_default())
            .collect::<Vec<_>>()
            .join("; ")
    };
    let over = |input: Value| json!({"kind": "nonlinear_transmissibility", "input": input});
    // 20,000 frequencies × 1,000 amplitudes (the issue's two-hour job): refused.
    let res = app
        .post(
            "/api/v1/jobs",
            &over(json!({"isolator": isolator(),
                "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": 20000},
                "base_amplitudes_m": vec![0.005; 1000]})),
        )
        .await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert!(detail(&p).contains("40000000 steady states"), "{p}");
    assert!(detail(&p).contains("MAX_STEADY_STATES_ISOLATOR"), "{p}");
    // At the cap exactly (the largest grid, both sweeps): accepted.
    let grid = analysis::grid::MAX_POINTS;
    let amplitudes = analysis::kinds::nonlinear::MAX_STEADY_STATES_ISOLATOR / (2 * grid);
    assert_eq!(
        amplitudes * 2 * grid,
        analysis::kinds::nonlinear::MAX_STEADY_STATES_ISOLATOR
    );
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &over(json!({"isolator": isolator(),
                "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": grid},
                "base_amplitudes_m": vec![0.005; amplitudes]})),
            202,
        )
        .await;
    assert_eq!(job["status"], "queued");
    // A 6-DOF cabin has its own, smaller cap.
    let nsm_cabin = deckvib_tests::long_analysis(4000.0)["input"]["cabin"].clone();
    let amplitudes = analysis::kinds::nonlinear::MAX_STEADY_STATES_CABIN / grid + 1;
    let res = app
        .post(
            "/api/v1/jobs",
            &over(json!({"cabin": nsm_cabin, "sweep": "up",
                "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": grid},
                "base_amplitudes_m": vec![0.005; amplitudes]})),
        )
        .await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert!(detail(&p).contains("MAX_STEADY_STATES_CABIN"), "{p}");
    // The continuation's points per curve count, not its grid.
    let res = app
        .post(
            "/api/v1/jobs",
            &over(json!({"isolator": isolator(), "method": "continuation",
                "frequencies_hz": [0.2, 10.0], "base_amplitudes_m": vec![0.005; 1000],
                "continuation": {"max_points": 5000}})),
        )
        .await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["pointer"], "/input/continuation/max_points", "{p}");
    assert!(
        detail(&p).contains("MAX_CONTINUATION_POINTS_ISOLATOR"),
        "{p}"
    );
    // The highest frequency is accepted; above it is not (and the rule says the limit).
    let res = app
        .post(
            "/api/v1/jobs",
            &json!({"kind": "transmissibility", "input": {"cabin": cabin(4000.0),
                "frequencies_hz": [analysis::grid::MAX_FREQUENCY_HZ, 1.0e308]}}),
        )
        .await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["errors"].as_array().unwrap().len(), 1, "{p}");
    assert!(detail(&p).contains("10000 Hz"), "{p}");
    app.stop().await;
}

/// A body with a key twice means two things (serde keeps the last, other readers the first):
/// a 400 naming the key and the object, and nothing stored or run.
#[tokio::test]
async fn duplicate_keys_are_refused_naming_the_key() {
    let app = TestApp::spawn(1).await;
    let cabin_text = cabin(3000.0).to_string();
    let doubled = cabin_text.replacen("{", r#"{"mass_kg": -5, "#, 1);
    for (path, body, pointer) in [
        ("/api/v1/cabins", doubled.clone(), ""),
        (
            "/api/v1/jobs",
            r#"{"kind": "modal", "kind": "nsm_sizing", "input": {}}"#.to_string(),
            "",
        ),
        (
            "/api/v1/jobs",
            format!(r#"{{"kind": "modal", "input": {{"cabin": {doubled}}}}}"#),
            "/input/cabin",
        ),
    ] {
        let res = app
            .client
            .post(app.url(path))
            .header("content-type", "application/json")
            .body(body)
            .send()
            .await
            .unwrap();
        assert_eq!(res.status(), 400, "{path}");
        let p: Value = res.json().await.unwrap();
        assert_eq!(p["pointer"], pointer, "{p}");
        assert!(
            p["detail"].as_str().unwrap().contains("duplicate key"),
            "{p}"
        );
    }
    assert_eq!(app.count("/api/v1/cabins").await, 0);
    assert_eq!(app.count("/api/v1/jobs").await, 0);
    app.stop().await;
}

/// The order of the queue is the yard's: a supplier may not ask for a more urgent priority
/// than the configured cap (default 0), and every role stays within -1000 … 1000.
#[tokio::test]
async fn priority_is_capped_for_suppliers_and_bounded_for_everyone() {
    let (app, k) = TestApp::spawn_keyed(0).await;
    let job = |p: Option<i64>| {
        let mut j = json!({"kind": "modal", "input": {"cabin": cabin(3000.0)}});
        if let Some(p) = p {
            j["priority"] = json!(p);
        }
        j
    };
    for (key, p, status) in [
        (&k.supplier_a, Some(-1), 422),
        (&k.supplier_a, Some(0), 202),
        (&k.supplier_a, None, 202),
        (&k.supplier_a, Some(5), 202),
        (&k.engineer, Some(-1000), 202),
        (&k.engineer, Some(-1001), 422),
        (&k.admin, Some(1001), 422),
        (&k.supplier_b, Some(1001), 422),
    ] {
        let res = app.as_key("POST", "/api/v1/jobs", key, Some(&job(p))).await;
        let got = res.status().as_u16();
        let body: Value = res.json().await.unwrap();
        assert_eq!(got, status, "{p:?}: {body}");
        if status == 422 {
            assert_eq!(body["errors"][0]["pointer"], "/priority", "{body}");
        } else {
            assert_eq!(body["priority"], p.unwrap_or(0), "{body}");
        }
    }
    let res = app
        .as_key("POST", "/api/v1/jobs", &k.supplier_a, Some(&job(Some(-1))))
        .await;
    let body: Value = res.json().await.unwrap();
    assert!(
        body["errors"][0]["detail"]
            .as_str()
            .unwrap()
            .contains("priority 0"),
        "{body}"
    );
    app.stop().await;
}
