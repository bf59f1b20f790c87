//! References inside inputs are resolved in the caller's scope on every path: every reference
//! field × every role × stored/inline. A reference to something the caller may not see answers
//! exactly as one to an id that does not exist, and no report a supplier gets names or
//! carries anything that was not shared with it.

use std::time::Duration;

use deckvib_tests::{cabin, vessel, Keys, TestApp};
use serde_json::{json, Value};

/// An id no store made (the same shape as a real one).
const NOWHERE: &str = "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b99";

/// A measured deck spectrum whose name and levels mark it in any text.
fn measured(name: &str, levels: [f64; 3]) -> Value {
    json!({"name": name, "kind": "measured", "quantity": "velocity", "metric": "rms",
        "unit": "mm/s", "direction": "z", "measurement_point": "floor centre",
        "frequency_hz": [4.0, 8.0, 12.5], "value": levels})
}

/// One stored thing of the world, with the marks (name, distinctive values) that betray it.
struct Thing {
    id: String,
    marks: Vec<&'static str>,
    /// Which roles may see it: bits admin, engineer, supplier A, supplier B.
    seen_by: u8,
}

const ADMIN: u8 = 0b1000;
const ENGINEER: u8 = 0b0100;
const SUP_A: u8 = 0b0010;
const SUP_B: u8 = 0b0001;
const YARD: u8 = ADMIN | ENGINEER;

struct World {
    cabin_a: Thing,
    cabin_b: Thing,
    cabin_yard: Thing,
    spectrum_shared: Thing,
    spectrum_secret: Thing,
    vessel_shared: Thing,
    vessel_secret: Thing,
}

async fn create(app: &TestApp, key: &str, path: &str, body: Value) -> String {
    let v = app.as_key_ok("POST", path, key, Some(&body), 201).await;
    v["id"].as_str().unwrap().to_string()
}

async fn world(app: &TestApp, k: &Keys) -> World {
    let named_cabin = |name: &str| {
        let mut c = cabin(3000.0);
        c["name"] = json!(name);
        c
    };
    let spectrum_shared = create(
        app,
        &k.engineer,
        "/api/v1/spectra",
        measured("shared floor survey", [0.8, 1.6, 0.9]),
    )
    .await;
    let spectrum_secret = create(
        app,
        &k.engineer,
        "/api/v1/spectra",
        measured("SECRET floor survey 7f3", [0.7731, 1.4417, 0.9187]),
    )
    .await;
    let mut v = vessel("shared dredger");
    v["spectrum_ids"] = json!([spectrum_shared]);
    let vessel_shared = create(app, &k.engineer, "/api/v1/vessels", v).await;
    let mut v = vessel("SECRET dredger 7f3");
    v["spectrum_ids"] = json!([spectrum_secret]);
    let vessel_secret = create(app, &k.engineer, "/api/v1/vessels", v).await;
    for path in [
        format!("/api/v1/vessels/{vessel_shared}/shares/{}", k.org_a),
        format!("/api/v1/spectra/{spectrum_shared}/shares/{}", k.org_a),
    ] {
        app.as_key_ok("PUT", &path, &k.engineer, None, 204).await;
    }
    let cabin_a = create(
        app,
        &k.supplier_a,
        "/api/v1/cabins",
        named_cabin("cabin of A"),
    )
    .await;
    let cabin_b = create(
        app,
        &k.supplier_b,
        "/api/v1/cabins",
        named_cabin("SECRET cabin of B"),
    )
    .await;
    let cabin_yard = create(
        app,
        &k.engineer,
        "/api/v1/cabins",
        named_cabin("SECRET yard cabin"),
    )
    .await;
    World {
        cabin_a: Thing {
            id: cabin_a,
            marks: vec!["cabin of A"],
            seen_by: YARD | SUP_A,
        },
        cabin_b: Thing {
            id: cabin_b,
            marks: vec!["SECRET cabin of B"],
            seen_by: YARD | SUP_B,
        },
        cabin_yard: Thing {
            id: cabin_yard,
            marks: vec!["SECRET yard cabin"],
            seen_by: YARD,
        },
        spectrum_shared: Thing {
            id: spectrum_shared,
            marks: vec!["shared floor survey"],
            seen_by: YARD | SUP_A,
        },
        spectrum_secret: Thing {
            id: spectrum_secret,
            marks: vec!["SECRET floor survey 7f3", "0.7731", "1.4417", "0.9187"],
            seen_by: YARD,
        },
        vessel_shared: Thing {
            id: vessel_shared,
            marks: vec!["shared dredger"],
            seen_by: YARD | SUP_A,
        },
        vessel_secret: Thing {
            id: vessel_secret,
            marks: vec!["SECRET dredger 7f3"],
            seen_by: YARD,
        },
    }
}

/// A reference field and how a job names something through it.
struct Field {
    name: &'static str,
    /// The pointer a refused reference is named at.
    pointer: &'static str,
    /// (kind, input) naming `id` through the field.
    job: fn(&str) -> Value,
}

fn fields() -> Vec<Field> {
    vec![
        Field {
            name: "cabin_id (stored cabin)",
            pointer: "/input/cabin_id",
            job: |id| json!({"kind": "modal", "input": {"cabin_id": id}}),
        },
        Field {
            name: "vessel_id (stored vessel, its spectra with it)",
            pointer: "/input/vessel_id",
            job: |id| json!({"kind": "response", "input": {"cabin": cabin(3000.0), "vessel_id": id}}),
        },
        Field {
            name: "spectrum_ids (the input's own)",
            pointer: "/input/spectrum_ids/0",
            job: |id| json!({"kind": "response", "input": {"cabin": cabin(3000.0), "vessel": vessel("inline"), "spectrum_ids": [id]}}),
        },
        Field {
            name: "vessel.spectrum_ids (an inline vessel's)",
            pointer: "/input/vessel/spectrum_ids/0",
            job: |id| {
                let mut v = vessel("inline");
                v["spectrum_ids"] = json!([id]);
                json!({"kind": "response", "input": {"cabin": cabin(3000.0), "vessel": v}})
            },
        },
        Field {
            name: "spectrum_ids of an approval check",
            pointer: "/input/spectrum_ids/0",
            job: |id| json!({"kind": "approval_check", "input": {"cabin": cabin(3000.0), "vessel": vessel("inline"), "use": "passenger", "spectrum_ids": [id]}}),
        },
    ]
}

async fn wait_succeeded(app: &TestApp, key: &str, job: &str) {
    let start = std::time::Instant::now();
    loop {
        let j = app
            .as_key_ok("GET", &format!("/api/v1/jobs/{job}"), key, None, 200)
            .await;
        match j["status"].as_str() {
            Some("succeeded") => return,
            Some("failed" | "cancelled") => panic!("{j}"),
            _ => {}
        }
        assert!(start.elapsed() < Duration::from_secs(60), "{j}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// The text of every answer a job gives its submitter: the job, the report, the printout.
async fn job_texts(app: &TestApp, key: &str, job: &str) -> String {
    let mut all = String::new();
    for path in [
        format!("/api/v1/jobs/{job}"),
        format!("/api/v1/jobs/{job}/report"),
        format!("/api/v1/jobs/{job}/report.html"),
    ] {
        let res = app.as_key("GET", &path, key, None).await;
        assert_eq!(res.status(), 200, "{path}");
        all.push_str(&res.text().await.unwrap());
    }
    all
}

#[tokio::test]
async fn every_reference_is_resolved_in_the_callers_scope_and_nothing_leaks() {
    let (app, k) = TestApp::spawn_keyed(2).await;
    let w = world(&app, &k).await;
    let roles: [(&str, &str, u8); 4] = [
        ("admin", &k.admin, ADMIN),
        ("engineer", &k.engineer, ENGINEER),
        ("supplier A", &k.supplier_a, SUP_A),
        ("supplier B", &k.supplier_b, SUP_B),
    ];
    let everything = [
        &w.cabin_a,
        &w.cabin_b,
        &w.cabin_yard,
        &w.spectrum_shared,
        &w.spectrum_secret,
        &w.vessel_shared,
        &w.vessel_secret,
    ];
    let mut tried = 0;
    for field in fields() {
        let targets: Vec<&Thing> = match field.pointer {
            "/input/cabin_id" => vec![&w.cabin_a, &w.cabin_b, &w.cabin_yard],
            "/input/vessel_id" => vec![&w.vessel_shared, &w.vessel_secret],
            _ => vec![&w.spectrum_shared, &w.spectrum_secret],
        };
        for (role, key, bit) in roles {
            // What an id that does not exist answers, with that id in place of the target's.
            let nowhere = app
                .as_key("POST", "/api/v1/jobs", key, Some(&(field.job)(NOWHERE)))
                .await;
            assert_eq!(nowhere.status(), 422, "{role}, {}", field.name);
            let nowhere: Value = nowhere.json().await.unwrap();
            assert_eq!(
                nowhere["errors"][0]["pointer"], field.pointer,
                "{role}, {}: {nowhere}",
                field.name
            );
            for t in &targets {
                tried += 1;
                let case = format!("{role}, {} → {}", field.name, t.marks[0]);
                let res = app
                    .as_key("POST", "/api/v1/jobs", key, Some(&(field.job)(&t.id)))
                    .await;
                let status = res.status().as_u16();
                let text = res.text().await.unwrap();
                if t.seen_by & bit == 0 {
                    // Not the caller's: the very answer of an id that does not exist.
                    assert_eq!(status, 422, "{case}: {text}");
                    let got: Value = serde_json::from_str(&text).unwrap();
                    let expected: Value =
                        serde_json::from_str(&nowhere.to_string().replace(NOWHERE, &t.id)).unwrap();
                    assert_eq!(got, expected, "{case}");
                    continue;
                }
                assert_eq!(status, 202, "{case}: {text}");
                let job: Value = serde_json::from_str(&text).unwrap();
                let job = job["id"].as_str().unwrap();
                wait_succeeded(&app, key, job).await;
                let texts = job_texts(&app, key, job).await;
                // The target itself shows (the test would prove nothing otherwise) …
                assert!(
                    texts.contains(&t.id) || texts.contains(t.marks[0]),
                    "{case}: the report shows nothing of what it referenced"
                );
                // … and nothing the caller may not see does.
                for other in everything.iter().filter(|o| o.seen_by & bit == 0) {
                    for mark in &other.marks {
                        assert!(!texts.contains(mark), "{case}: the answers show `{mark}`");
                    }
                    assert!(
                        !texts.contains(&other.id),
                        "{case}: the answers show {}",
                        other.id
                    );
                }
            }
        }
    }
    assert_eq!(tried, 4 * (3 + 2 + 2 + 2 + 2));
}

/// A stored spec's references are read in the writer's scope too (a vessel naming spectra).
/// Only the yard writes vessels, so this is the yard's own check: an unknown spectrum is
/// refused at its pointer when the vessel is stored or revised.
#[tokio::test]
async fn a_vessel_is_stored_only_with_spectra_its_writer_can_see() {
    let (app, k) = TestApp::spawn_keyed(0).await;
    let mut v = vessel("V");
    v["spectrum_ids"] = json!([NOWHERE]);
    let res = app
        .as_key("POST", "/api/v1/vessels", &k.engineer, Some(&v))
        .await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["errors"][0]["pointer"], "/spectrum_ids/0", "{p}");
}
