//! `GET /api/v1/jobs/{id}/report.html`: a self-contained printable page for every kind (its
//! table values printed, inline SVG, no script, no external resource), the JSON report's
//! 404s as problem+json; and compressed responses when the client accepts them.

use std::io::Read;
use std::time::Duration;

use deckvib_tests::{cabin, TestApp};
use serde_json::{json, Value};

const EXAMPLE_VESSEL: &str = "00000000-0000-7000-8000-000000000001";

async fn finished(app: &TestApp, kind: &str, input: Value) -> (String, Value) {
    let job = app
        .post_ok("/api/v1/jobs", &json!({"kind": kind, "input": input}), 202)
        .await;
    let id = job["id"].as_str().unwrap().to_string();
    let j = app.wait_job(&id, Duration::from_secs(120)).await;
    assert_eq!(j["status"], "succeeded", "{kind}: {j}");
    let report = app.get_json(&format!("/api/v1/jobs/{id}/report")).await;
    (id, report)
}

async fn html_of(app: &TestApp, id: &str) -> String {
    let res = app.get(&format!("/api/v1/jobs/{id}/report.html")).await;
    assert_eq!(res.status(), 200);
    let ct = res.headers()["content-type"].to_str().unwrap().to_string();
    assert!(ct.starts_with("text/html"), "{ct}");
    // No script may run and nothing may load from elsewhere, whatever the page holds.
    let csp = res.headers()["content-security-policy"]
        .to_str()
        .unwrap()
        .to_string();
    assert!(csp.starts_with("default-src 'none';"), "{csp}");
    assert!(
        !csp.contains("script-src") && !csp.contains("http"),
        "{csp}"
    );
    res.text().await.unwrap()
}

/// The page opens offline: no script, and no tag names a URL (an `http(s)://` may only
/// appear in plain text).
fn assert_self_contained(kind: &str, html: &str) {
    assert!(html.starts_with("<!DOCTYPE html>"), "{kind}");
    assert!(html.contains("<svg"), "{kind}: no inline SVG");
    let mut rest = html;
    while let Some(i) = rest.find('<') {
        let j = rest[i..].find('>').map_or(rest.len(), |j| i + j + 1);
        let tag = rest[i..j].to_ascii_lowercase();
        assert!(!tag.starts_with("<script"), "{kind}: {tag}");
        assert!(
            !tag.contains("http://") && !tag.contains("https://") && !tag.contains("url("),
            "{kind}: external reference in {tag}"
        );
        rest = &rest[j..];
    }
}

/// Every kind of the registry through the service from its example (`examples/<kind>.json`):
/// submitted, run, its JSON report is the kind's, and its page renders self-contained.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_kind_runs_its_example_through_the_service_and_prints() {
    let app = TestApp::spawn(2).await;
    for kind in analysis::Kind::ALL {
        let path = format!(
            "{}/../examples/{}.json",
            env!("CARGO_MANIFEST_DIR"),
            kind.as_str()
        );
        let input: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        let (id, r) = finished(&app, kind.as_str(), input).await;
        assert_eq!(r["kind"], kind.as_str());
        assert!(r["result"].is_object(), "{kind:?}");
        let html = html_of(&app, &id).await;
        assert_self_contained(kind.as_str(), &html);
    }
    app.stop().await;
}

fn sig4(x: f64) -> String {
    render::fmt::sig(x, 4)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_kind_has_a_printable_report_with_its_numbers() {
    let app = TestApp::spawn(2).await;
    let mut named = cabin(3000.0);
    named["name"] = json!("<script>alert('oc')</script>");
    let stored = app.post_ok("/api/v1/cabins", &named, 201).await;
    let cabin_id = stored["id"].as_str().unwrap().to_string();

    // modal, by reference: the page names the stored cabin and its revision and prints the
    // modal frequencies of the JSON report.
    let (id, r) = finished(&app, "modal", json!({"cabin_id": cabin_id})).await;
    let html = html_of(&app, &id).await;
    assert_self_contained("modal", &html);
    assert!(html.contains(&cabin_id) && html.contains("revision 1"));
    assert!(html.contains(r["input_hash"].as_str().unwrap()));
    for m in r["result"]["modes"].as_array().unwrap() {
        let f = sig4(m["frequency_hz"].as_f64().unwrap());
        assert!(html.contains(&format!("<td>{f}</td>")), "modal: {f} Hz");
    }
    // The cabin's name is user input: escaped, never markup.
    assert!(!html.contains("<script"));
    assert!(html.contains("&lt;script&gt;alert(&#39;oc&#39;)&lt;/script&gt;"));

    // transmissibility: the peaks.
    let (id, r) = finished(
        &app,
        "transmissibility",
        json!({"cabin": cabin(3000.0), "frequencies_hz": {"start": 0.5, "stop": 50.0, "points": 120, "spacing": "log"}}),
    )
    .await;
    let html = html_of(&app, &id).await;
    assert_self_contained("transmissibility", &html);
    for p in r["result"]["peaks"].as_array().unwrap() {
        let f = sig4(p["frequency_hz"].as_f64().unwrap());
        assert!(html.contains(&format!("<td>{f}</td>")), "peak {f} Hz");
    }
    assert!(html.contains("Point chair"));

    // nsm_sizing (cabin-wide): k1 per mount.
    let (id, r) = finished(
        &app,
        "nsm_sizing",
        json!({"cabin": cabin(3000.0), "target_frequency_hz": 1.0, "allowable_static_deflection_m": 0.03,
               "max_deflection_ratio": 0.5, "secondary_stiffness_n_per_m": 1.0e6, "stroke_m": 0.05}),
    )
    .await;
    let html = html_of(&app, &id).await;
    assert_self_contained("nsm_sizing", &html);
    for m in r["result"]["mounts"].as_array().unwrap() {
        let k1 = sig4(m["sizing"]["main_stiffness_n_per_m"].as_f64().unwrap());
        assert!(html.contains(&format!("<td>{k1}</td>")), "k1 {k1}");
    }

    // nonlinear_transmissibility (1 DOF): the outcome counts.
    let (id, r) = finished(
        &app,
        "nonlinear_transmissibility",
        json!({"isolator": {"mass_kg": 1000.0, "main_stiffness_n_per_m": 78956.8, "secondary_stiffness_n_per_m": 59217.6,
                "bar_length_m": 0.3, "preload_compression_m": 0.1, "damping_ratio": 0.03},
               "base_amplitudes_m": [0.01], "frequencies_hz": {"start": 0.3, "stop": 3.0, "points": 10, "spacing": "log"},
               "sweep": "both", "method": "time_domain"}),
    )
    .await;
    let html = html_of(&app, &id).await;
    assert_self_contained("nonlinear_transmissibility", &html);
    let o = &r["result"]["outcomes"];
    assert!(
        html.contains(&format!("<td>{}</td>", o["converged"])),
        "{o}"
    );
    assert!(html.contains(&format!(
        "<td>{}</td>",
        sig4(r["result"]["natural_frequency_hz"].as_f64().unwrap())
    )));

    // response to the example vessel: the ISO 6954 maximum per point.
    let (id, r) = finished(
        &app,
        "response",
        json!({"cabin": cabin(3000.0), "vessel_id": EXAMPLE_VESSEL}),
    )
    .await;
    let html = html_of(&app, &id).await;
    assert_self_contained("response", &html);
    for p in r["result"]["points"].as_array().unwrap() {
        let v = render::fmt::sig(p["iso6954_max_mm_per_s"].as_f64().unwrap(), 3);
        assert!(html.contains(&format!("<td>{v}</td>")), "iso6954 {v}");
    }

    // approval_check: the verdict and every finding's message.
    let (id, r) = finished(
        &app,
        "approval_check",
        json!({"cabin_id": cabin_id, "vessel_id": EXAMPLE_VESSEL, "use": "crew_accommodation",
               "rules": {"robustness_samples": 20}}),
    )
    .await;
    let html = html_of(&app, &id).await;
    assert_self_contained("approval_check", &html);
    let verdict = r["result"]["verdict"].as_str().unwrap().to_uppercase();
    assert!(html.contains(&format!("Verdict: {verdict}")));
    assert!(!r["result"]["findings"].as_array().unwrap().is_empty());
    for f in r["result"]["natural_frequencies_hz"].as_array().unwrap() {
        assert!(html.contains(&format!("<td>{}</td>", sig4(f.as_f64().unwrap()))));
    }
    assert!(!html.contains("<script"));
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn report_html_answers_like_the_json_report_before_there_is_one() {
    // No workers: the job stays queued.
    let app = TestApp::spawn(0).await;
    let job = app
        .post_ok(
            "/api/v1/jobs",
            &json!({"kind": "modal", "input": {"cabin": cabin(3000.0)}}),
            202,
        )
        .await;
    let id = job["id"].as_str().unwrap();
    // A queued job: 409 report-not-ready; an unknown or malformed id: 404 — for both.
    for (path, status) in [
        (format!("/api/v1/jobs/{id}/report.html"), 409),
        (
            "/api/v1/jobs/00000000-0000-7000-8000-00000000dead/report.html".to_string(),
            404,
        ),
        ("/api/v1/jobs/not-a-job/report.html".to_string(), 404),
    ] {
        let json_path = path.trim_end_matches(".html").to_string();
        let (a, b) = (app.get(&path).await, app.get(&json_path).await);
        assert_eq!(a.status(), status, "{path}");
        assert_eq!(b.status(), status, "{json_path}");
        assert_eq!(
            a.headers()["content-type"],
            "application/problem+json",
            "{path}"
        );
        let (a, b): (Value, Value) = (a.json().await.unwrap(), b.json().await.unwrap());
        assert_eq!(a["detail"], b["detail"], "{path}");
        assert_eq!(a["type"], b["type"], "{path}");
    }
    app.stop().await;
}

fn decode(encoding: &str, bytes: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    match encoding {
        "gzip" => flate2::read::GzDecoder::new(bytes)
            .read_to_end(&mut out)
            .unwrap(),
        "br" => brotli::Decompressor::new(bytes, 4096)
            .read_to_end(&mut out)
            .unwrap(),
        other => panic!("unexpected encoding {other}"),
    };
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_large_report_comes_back_compressed_when_the_client_accepts_it() {
    let app = TestApp::spawn(1).await;
    let (id, _) = finished(
        &app,
        "transmissibility",
        json!({"cabin": cabin(3000.0), "frequencies_hz": {"start": 0.5, "stop": 50.0, "points": 300, "spacing": "log"}}),
    )
    .await;
    let path = format!("/api/v1/jobs/{id}/report");
    // Without Accept-Encoding: identity, as before.
    let plain = app.get(&path).await;
    assert!(plain.headers().get("content-encoding").is_none());
    let plain = plain.bytes().await.unwrap();
    for (accept, expect) in [
        ("gzip", "gzip"),
        ("br", "br"),
        ("br;q=1.0, gzip;q=0.5", "br"),
    ] {
        let res = app
            .client
            .get(app.url(&path))
            .header("accept-encoding", accept)
            .send()
            .await
            .unwrap();
        assert_eq!(res.status(), 200);
        assert_eq!(res.headers()["content-encoding"], expect, "{accept}");
        let packed = res.bytes().await.unwrap();
        let unpacked = decode(expect, &packed);
        assert_eq!(
            serde_json::from_slice::<Value>(&unpacked).unwrap(),
            serde_json::from_slice::<Value>(&plain).unwrap()
        );
        assert_eq!(unpacked, plain.to_vec(), "{accept}: the same bytes");
        // The figures of BENCHMARKS.md (Compression).
        eprintln!(
            "300-frequency transmissibility report: {} bytes identity, {} bytes {expect} ({:.1} %)",
            plain.len(),
            packed.len(),
            100.0 * packed.len() as f64 / plain.len() as f64
        );
        // Full-precision floats are most of the text: gzip keeps about a quarter of it.
        assert!(
            packed.len() * 2 < plain.len(),
            "{expect}: {} of {}",
            packed.len(),
            plain.len()
        );
    }
    // The page compresses too.
    let res = app
        .client
        .get(app.url(&format!("/api/v1/jobs/{id}/report.html")))
        .header("accept-encoding", "gzip")
        .send()
        .await
        .unwrap();
    assert_eq!(res.headers()["content-encoding"], "gzip");
    let html = String::from_utf8(decode("gzip", &res.bytes().await.unwrap())).unwrap();
    assert!(html.contains("<svg"));
    app.stop().await;
}
