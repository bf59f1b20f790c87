//! The OpenAPI document says what the server enforces: the documented answers are the ones
//! given, every documented request example works on a fresh database, and the document's
//! unions are discriminated (what a generated client needs to name its classes).

use std::collections::BTreeSet;

use deckvib_tests::{cabin, TestApp};
use serde_json::{json, Value};

fn doc() -> Value {
    serde_json::from_str(&server::openapi_json()).unwrap()
}

async fn problem(res: reqwest::Response, status: u16) -> Value {
    assert_eq!(res.status(), status);
    assert_eq!(
        res.headers()["content-type"],
        "application/problem+json",
        "status {status}"
    );
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["status"], status, "{p}");
    p
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_job_without_a_report_is_409_report_not_ready_with_its_status() {
    // No workers: the job stays queued.
    let app = TestApp::spawn(0).await;
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin": cabin(4000.0)}}),
            202,
        )
        .await;
    let id = job["id"].as_str().unwrap();
    let p = problem(app.get(&format!("/api/v1/jobs/{id}/report")).await, 409).await;
    assert_eq!(p["type"], "https://deckvib.dev/problems/report-not-ready");
    assert_eq!(p["job_status"], "queued");
    // An unknown id (well formed or not) stays a 404, without a job status.
    for missing in ["01937c20-1b4e-7d2a-8f11-6a0c3d9e2f70", "nope"] {
        let p = problem(
            app.get(&format!("/api/v1/jobs/{missing}/report")).await,
            404,
        )
        .await;
        assert_eq!(p["type"], "https://deckvib.dev/problems/not-found");
        assert!(p.get("job_status").is_none(), "{p}");
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_cursors_and_empty_booleans_are_400_naming_the_parameter() {
    let app = TestApp::spawn(0).await;
    for path in [
        "/api/v1/cabins?cursor=not-an-id",
        "/api/v1/vessels?cursor=%27%3B--",
        "/api/v1/spectra?cursor=0",
        "/api/v1/jobs?cursor=ZZZ",
        // An id in upper case is not a cursor the server gives.
        "/api/v1/jobs?cursor=01937C20-1B4E-7D2A-8F11-6A0C3D9E2F70",
    ] {
        let p = problem(app.get(path).await, 400).await;
        assert_eq!(p["pointer"], "/query/cursor", "{path}: {p}");
    }
    for path in [
        "/api/v1/cabins?include_archived=",
        "/api/v1/spectra?include_archived=yes",
    ] {
        let p = problem(app.get(path).await, 400).await;
        assert_eq!(p["pointer"], "/query/include_archived", "{path}: {p}");
    }
    // A well-formed cursor that names nothing is a page like any other.
    let page = app
        .get_json("/api/v1/cabins?cursor=01937c20-1b4e-7d2a-8f11-6a0c3d9e2f70")
        .await;
    assert!(page["items"].is_array());
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn errors_outside_the_api_are_problem_json_too() {
    let app = TestApp::spawn(0).await;
    problem(app.get("/docs/no-such-file.js").await, 404).await;
    problem(app.get("/nowhere").await, 404).await;
    let res = app
        .client
        .post(app.url("/openapi.json"))
        .send()
        .await
        .unwrap();
    problem(res, 405).await;
    let res = app.client.delete(app.url("/")).send().await.unwrap();
    problem(res, 405).await;
    // Too many headers, or too large ones: the service's 431, not hyper's bare one.
    let mut many = app.client.get(app.url("/health"));
    for i in 0..150 {
        many = many.header(format!("x-extra-{i}"), "1");
    }
    let res = many.send().await.unwrap();
    let p = problem(res, 431).await;
    assert!(p["detail"].as_str().unwrap().contains("at most 100"), "{p}");
    let res = app
        .client
        .get(app.url("/health"))
        .header("x-large", "x".repeat(40_000))
        .send()
        .await
        .unwrap();
    problem(res, 431).await;
    // A body past the limit (2 MiB) is the service's 413, JSON or CSV.
    let big = "x".repeat(3 * 1024 * 1024);
    for (path, ct) in [
        ("/api/v1/cabins", "application/json"),
        ("/api/v1/spectra", "text/csv"),
    ] {
        let res = app
            .client
            .post(app.url(path))
            .header("content-type", ct)
            .body(big.clone())
            .send()
            .await
            .unwrap();
        problem(res, 413).await;
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn swagger_ui_calls_no_outside_validator() {
    let app = TestApp::spawn(0).await;
    let res = app.get("/docs/swagger-initializer.js").await;
    assert_eq!(res.status(), 200);
    let js = res.text().await.unwrap();
    assert!(js.contains(r#""validatorUrl": "none""#), "{js}");
    assert!(js.contains("/openapi.json"), "{js}");
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn idempotency_key_is_visible_ascii_as_documented() {
    let app = TestApp::spawn(0).await;
    let body = json!({"kind": "modal", "input": {"cabin": cabin(4000.0)}});
    for bad in ["has space", &"k".repeat(256)] {
        let res = app
            .client
            .post(app.url("/api/v1/jobs"))
            .header("Idempotency-Key", bad)
            .json(&body)
            .send()
            .await
            .unwrap();
        let p = problem(res, 400).await;
        assert_eq!(p["pointer"], "/header/idempotency-key");
    }
    let ok = app
        .client
        .post(app.url("/api/v1/jobs"))
        .header("Idempotency-Key", "k".repeat(255))
        .json(&body)
        .send()
        .await
        .unwrap();
    assert_eq!(ok.status(), 202);
    // The documented pattern is the rule the server applies.
    let param = &doc()["paths"]["/api/v1/jobs"]["post"]["parameters"][0];
    assert_eq!(param["name"], "Idempotency-Key");
    assert_eq!(param["schema"]["pattern"], r"^[\x21-\x7E]{1,255}$");
    app.stop().await;
}

/// Every example of a request body: the operation's named examples and its schema's example.
fn request_examples(doc: &Value) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        let Some(post) = item.get("post") else {
            continue;
        };
        let Some(media) = post.pointer("/requestBody/content/application~1json") else {
            continue;
        };
        if let Some(ex) = media.get("examples").and_then(Value::as_object) {
            for (name, e) in ex {
                out.push((format!("{path} {name}"), e["value"].clone()));
            }
        }
        if let Some(r) = media.pointer("/schema/$ref").and_then(Value::as_str) {
            let name = r.trim_start_matches("#/components/schemas/");
            if let Some(e) = doc["components"]["schemas"][name].get("example") {
                out.push((format!("{path} schema {name}"), e.clone()));
            }
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_documented_request_example_works_on_a_fresh_database() {
    let doc = doc();
    let examples = request_examples(&doc);
    assert!(
        examples.len() >= 4,
        "expected the job, cabin, vessel and spectrum examples: {examples:?}"
    );
    // With an admin key: the examples of the administration routes are documented too.
    let (app, k) = TestApp::spawn_keyed(0).await;
    for (what, body) in examples {
        let path = what.split(' ').next().unwrap();
        let res = app.as_key("POST", path, &k.admin, Some(&body)).await;
        let status = res.status().as_u16();
        let text = res.text().await.unwrap();
        assert!((200..300).contains(&status), "{what}: {status} {text}");
    }
    app.stop().await;
}

fn schemas(doc: &Value) -> &serde_json::Map<String, Value> {
    doc["components"]["schemas"].as_object().unwrap()
}

#[test]
fn job_request_and_report_are_discriminated_over_every_kind() {
    let doc = doc();
    let s = schemas(&doc);
    let runnable: BTreeSet<String> = analysis::Kind::ALL
        .into_iter()
        .map(|k| k.as_str().to_string())
        .collect();
    let kind_enum: BTreeSet<String> = s["Kind"]["enum"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    assert_eq!(kind_enum, runnable);
    for union in ["JobRequest", "Report"] {
        let d = &s[union]["discriminator"];
        assert_eq!(d["propertyName"], "kind", "{union}");
        let mapped: BTreeSet<String> = d["mapping"].as_object().unwrap().keys().cloned().collect();
        assert_eq!(mapped, runnable, "{union}");
        assert_eq!(s[union]["oneOf"].as_array().unwrap().len(), runnable.len());
        for (kind, r) in d["mapping"].as_object().unwrap() {
            let name = r
                .as_str()
                .unwrap()
                .trim_start_matches("#/components/schemas/");
            let variant = &s[name];
            assert_eq!(variant["properties"]["kind"]["const"], *kind, "{name}");
            let typed = if union == "JobRequest" {
                "input"
            } else {
                "result"
            };
            let target = variant["properties"][typed]["$ref"].as_str().unwrap();
            let target = target.trim_start_matches("#/components/schemas/");
            assert!(s.contains_key(target), "{name}.{typed} → {target}");
        }
    }
    // Every kind's request is named `…Request` and its result `…Result`; every reference
    // the kind declares is in its request schema, and the inline thing is then optional.
    for kind in analysis::Kind::ALL {
        let (_, input, result) = server::contract::kind_schemas(kind);
        assert!(input.ends_with("Request"), "{kind:?}: {input}");
        assert!(result.ends_with("Result"), "{kind:?}: {result}");
        let p = &s[&input]["properties"];
        let required = s[&input]["required"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        for r in kind.references() {
            match r {
                analysis::Reference::Cabin | analysis::Reference::Vessel => {
                    let name = if *r == analysis::Reference::Cabin {
                        "cabin"
                    } else {
                        "vessel"
                    };
                    assert_eq!(p[format!("{name}_id")]["format"], "uuid", "{input}");
                    assert_eq!(p[format!("{name}_revision")]["minimum"], 1, "{input}");
                    assert!(!required.contains(&json!(name)), "{input}");
                }
                analysis::Reference::Spectra => {
                    assert_eq!(p["spectrum_ids"]["items"]["format"], "uuid", "{input}");
                }
            }
        }
    }
    assert!(!s.contains_key("KindResult"));
}

/// A `oneOf` of inline objects sharing a single-valued property: a tagged union a client
/// generator would number (`…Type0`, `…Type1`).
fn inline_tagged_unions(v: &Value, at: &str, out: &mut Vec<String>) {
    match v {
        Value::Object(o) => {
            if let Some(m) = o.get("oneOf").and_then(Value::as_array) {
                let inline_tagged = m.len() > 1
                    && m.iter().all(|x| {
                        x.get("type") == Some(&json!("object"))
                            && x["properties"].as_object().is_some_and(|p| {
                                p.values()
                                    .any(|p| p["enum"].as_array().is_some_and(|e| e.len() == 1))
                            })
                    });
                if inline_tagged {
                    out.push(at.to_string());
                }
            }
            for (k, x) in o {
                inline_tagged_unions(x, &format!("{at}/{k}"), out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                inline_tagged_unions(x, &format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn tagged_unions_are_discriminated_components() {
    let doc = doc();
    let mut found = Vec::new();
    inline_tagged_unions(&doc, "", &mut found);
    assert!(found.is_empty(), "inline tagged unions: {found:?}");
    let s = schemas(&doc);
    let outcome = &s["CurveOutcome"];
    assert_eq!(outcome["discriminator"]["propertyName"], "status");
    assert_eq!(
        outcome["discriminator"]["mapping"]["stroke_exceeded"],
        "#/components/schemas/CurveOutcomeStrokeExceeded"
    );
    assert_eq!(
        s["CurveOutcomeStrokeExceeded"]["properties"]["status"]["const"],
        "stroke_exceeded"
    );
    assert_eq!(s["Origin"]["discriminator"]["propertyName"], "type");
}

/// Every `(path, property schema)` of the document's component schemas.
fn properties<'a>(v: &'a Value, at: &str, out: &mut Vec<(String, &'a Value)>) {
    if let Value::Object(o) = v {
        if let Some(p) = o.get("properties").and_then(Value::as_object) {
            for (name, s) in p {
                out.push((format!("{at}.{name}"), s));
            }
        }
        for (k, x) in o {
            properties(x, &format!("{at}/{k}"), out);
        }
    } else if let Value::Array(a) = v {
        for x in a {
            properties(x, at, out);
        }
    }
}

#[test]
fn bounds_and_formats_are_in_the_schema() {
    let doc = doc();
    let s = schemas(&doc);
    for (schema, field) in [
        ("CabinSpec", "cog_m"),
        ("CabinSpec", "box_m"),
        ("MountSpec", "position_m"),
        ("MountSpec", "stiffness_n_per_m"),
        ("PointSpec", "position_m"),
    ] {
        let f = &s[schema]["properties"][field];
        assert_eq!(f["minItems"], 3, "{schema}.{field}: {f}");
        assert_eq!(f["maxItems"], 3, "{schema}.{field}: {f}");
    }
    // The physical bounds of the parser (analysis::cabin::bounds), where one field states them.
    let mass = &s["CabinSpec"]["properties"]["mass_kg"];
    assert_eq!(
        (&mass["minimum"], &mass["maximum"]),
        (&json!(1.0), &json!(1e7)),
        "{mass}"
    );
    let k = &s["MountSpec"]["properties"]["stiffness_n_per_m"]["items"];
    assert_eq!(
        (&k["minimum"], &k["maximum"]),
        (&json!(0.0), &json!(1e12)),
        "{k}"
    );
    assert_eq!(
        s["CabinSpec"]["properties"]["box_m"]["items"]["exclusiveMinimum"],
        0.0
    );
    assert_eq!(
        s["MountSpec"]["properties"]["position_m"]["items"]["minimum"],
        -1e3
    );
    assert_eq!(
        s["NsmParams"]["properties"]["bar_length_m"]["exclusiveMinimum"],
        0.0
    );
    assert_eq!(s["InertiaSpec"]["properties"]["ixx"]["maximum"], 1e11);
    for schema in [
        "MountSpec",
        "PointSpec",
        "VesselSpec",
        "SourceSpec",
        "SpectrumSpec",
    ] {
        assert_eq!(s[schema]["properties"]["name"]["minLength"], 1, "{schema}");
    }
    assert_eq!(
        s["VesselSpec"]["properties"]["spectrum_ids"]["items"]["format"],
        "uuid"
    );
    // An inline sea state is a named schema, and nullable references keep their descriptions.
    let sea = &s["SpectrumSpec"]["properties"]["sea_state"];
    assert!(
        sea.to_string()
            .contains("#/components/schemas/SeaStateSpec"),
        "{sea}"
    );
    assert!(s["SeaStateSpec"]["properties"]["hs_m"].is_object());
    let inertia = &s["CabinSpec"]["properties"]["inertia_kg_m2"];
    assert!(
        inertia["description"].as_str().unwrap().contains("box_m"),
        "{inertia}"
    );
    assert_eq!(s["Cutter"]["properties"]["blades"]["minimum"], 1);
    // Query parameters with a closed set of values are enums; revisions start at 1.
    let samples = doc["paths"]["/api/v1/spectra/{id}/samples"]["get"]["parameters"]
        .as_array()
        .unwrap();
    let param = |n: &str| samples.iter().find(|p| p["name"] == n).unwrap()["schema"].clone();
    for (n, schema) in [
        ("spacing", "Spacing"),
        ("quantity", "Quantity"),
        ("dof", "DofName"),
    ] {
        let p = param(n);
        let r = p["$ref"]
            .as_str()
            .or(p["oneOf"][1]["$ref"].as_str())
            .unwrap_or_default()
            .to_string();
        assert!(r.ends_with(schema), "{n}: {p}");
    }
    assert_eq!(param("revision")["minimum"], 1);
    // Descriptions are prose, not rustdoc: no intra-doc link survives into the document.
    let text = doc.to_string();
    let links: Vec<&str> = text
        .match_indices("[`")
        .map(|(i, _)| &text[i..(i + 40).min(text.len())])
        .collect();
    assert!(links.is_empty(), "rustdoc links in descriptions: {links:?}");
    for list in ["/api/v1/cabins", "/api/v1/jobs", "/api/v1/spectra"] {
        let params = doc["paths"][list]["get"]["parameters"].as_array().unwrap();
        let limit = params.iter().find(|p| p["name"] == "limit").unwrap();
        assert_eq!(limit["schema"]["minimum"], 1, "{list}");
        assert_eq!(limit["schema"]["maximum"], 500, "{list}");
    }
    let grid = &s["GridSpec"]["anyOf"][0];
    assert_eq!(grid["items"]["maximum"], analysis::grid::MAX_FREQUENCY_HZ);
    let mut props = Vec::new();
    properties(&doc["components"], "", &mut props);
    for (at, p) in &props {
        let name = at.rsplit('.').next().unwrap();
        if name.ends_with("_at") {
            assert_eq!(p["format"], "date-time", "{at}");
        }
        if name == "id" || name == "cabin_id" || name == "reused_report_of" {
            assert_eq!(p["format"], "uuid", "{at}");
        }
    }
}

#[test]
fn links_lead_from_a_created_cabin_to_a_job_and_its_report() {
    let doc = doc();
    let cabin_links = &doc["paths"]["/api/v1/cabins"]["post"]["responses"]["201"]["links"];
    assert_eq!(cabin_links["GetCabin"]["operationId"], "get_cabin");
    assert_eq!(
        cabin_links["ModalJobOnCabin"]["requestBody"]["input"]["cabin_id"],
        "$response.body#/id"
    );
    let job_links = &doc["paths"]["/api/v1/jobs"]["post"]["responses"]["202"]["links"];
    assert_eq!(job_links["GetReport"]["operationId"], "get_report");
    // Every link names an operation of the document.
    let mut ops = BTreeSet::new();
    for item in doc["paths"].as_object().unwrap().values() {
        for op in item.as_object().unwrap().values() {
            if let Some(id) = op.get("operationId").and_then(Value::as_str) {
                ops.insert(id.to_string());
            }
        }
    }
    for item in doc["paths"].as_object().unwrap().values() {
        for op in item.as_object().unwrap().values() {
            for res in op["responses"]
                .as_object()
                .into_iter()
                .flat_map(|r| r.values())
            {
                for (name, l) in res["links"].as_object().into_iter().flatten() {
                    let target = l["operationId"].as_str().unwrap();
                    assert!(ops.contains(target), "link {name} → {target}");
                }
            }
        }
    }
}

/// A finding of schemathesis: the statistics of a sea state over a band far below its peak
/// were NaN (∞·0 in the spectrum), served as `null` where the schema promises numbers.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn statistics_far_below_the_peak_are_numbers() {
    let app = TestApp::spawn(0).await;
    // The default catalogue's typical North Sea sea state.
    let s = app
        .get_json("/api/v1/spectra/00000000-0000-7000-8000-000000000101/statistics?max_hz=1.0877246708381043e-280")
        .await;
    for m in ["m0", "m1", "m2", "m4", "rms", "hs_m"] {
        assert_eq!(s[m], 0.0, "{m}: {s}");
    }
    app.stop().await;
}
