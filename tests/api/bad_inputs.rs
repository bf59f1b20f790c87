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
