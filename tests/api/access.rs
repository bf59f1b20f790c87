//! Access: API keys, roles per route, supplier scoping, revision authors, the local engineer.

use std::time::Duration;

use deckvib_tests::{cabin, vessel, Keys, TestApp};
use serde_json::{json, Value};

const A: u8 = 0b100; // admin
const E: u8 = 0b010; // engineer
const S: u8 = 0b001; // supplier
const ALL: u8 = A | E | S;
const YARD: u8 = A | E;
const PUBLIC: u8 = 0;

/// The expected access of every route, written out here independently of the server's own
/// table (a change to either shows up as a failure).
const EXPECTED: &[(&str, &str, u8)] = &[
    ("GET", "/health", PUBLIC),
    ("GET", "/api/v1/me", ALL),
    ("GET", "/api/v1/cabins", ALL),
    ("POST", "/api/v1/cabins", ALL),
    ("GET", "/api/v1/cabins/{id}", ALL),
    ("PUT", "/api/v1/cabins/{id}", ALL),
    ("DELETE", "/api/v1/cabins/{id}", ALL),
    ("GET", "/api/v1/cabins/{id}/revisions", ALL),
    ("GET", "/api/v1/cabins/{id}/revisions/{revision}", ALL),
    ("GET", "/api/v1/vessels", ALL),
    ("POST", "/api/v1/vessels", YARD),
    ("GET", "/api/v1/vessels/{id}", ALL),
    ("PUT", "/api/v1/vessels/{id}", YARD),
    ("DELETE", "/api/v1/vessels/{id}", YARD),
    ("GET", "/api/v1/vessels/{id}/revisions", ALL),
    ("GET", "/api/v1/vessels/{id}/revisions/{revision}", ALL),
    ("GET", "/api/v1/vessels/{id}/excitation", ALL),
    ("GET", "/api/v1/vessels/{id}/shares", YARD),
    ("PUT", "/api/v1/vessels/{id}/shares/{organisation_id}", YARD),
    (
        "DELETE",
        "/api/v1/vessels/{id}/shares/{organisation_id}",
        YARD,
    ),
    ("GET", "/api/v1/spectra", ALL),
    ("POST", "/api/v1/spectra", YARD),
    ("POST", "/api/v1/spectra/csv", YARD),
    ("PUT", "/api/v1/spectra/{id}/csv", YARD),
    ("GET", "/api/v1/spectra/{id}", ALL),
    ("PUT", "/api/v1/spectra/{id}", YARD),
    ("DELETE", "/api/v1/spectra/{id}", YARD),
    ("GET", "/api/v1/spectra/{id}/revisions", ALL),
    ("GET", "/api/v1/spectra/{id}/revisions/{revision}", ALL),
    ("GET", "/api/v1/spectra/{id}/samples", ALL),
    ("GET", "/api/v1/spectra/{id}/statistics", ALL),
    ("GET", "/api/v1/spectra/{id}/shares", YARD),
    ("PUT", "/api/v1/spectra/{id}/shares/{organisation_id}", YARD),
    (
        "DELETE",
        "/api/v1/spectra/{id}/shares/{organisation_id}",
        YARD,
    ),
    ("GET", "/api/v1/jobs", ALL),
    ("POST", "/api/v1/jobs", ALL),
    ("GET", "/api/v1/jobs/{id}", ALL),
    ("POST", "/api/v1/jobs/{id}/cancel", ALL),
    ("GET", "/api/v1/jobs/{id}/report", ALL),
    ("GET", "/api/v1/jobs/{id}/report.html", ALL),
    ("GET", "/api/v1/organisations", YARD),
    ("POST", "/api/v1/organisations", A),
    ("GET", "/api/v1/organisations/{id}", YARD),
    ("GET", "/api/v1/keys", A),
    ("POST", "/api/v1/keys", A),
    ("GET", "/api/v1/keys/{id}", A),
    ("DELETE", "/api/v1/keys/{id}", A),
];

fn sea_state(name: &str) -> Value {
    json!({"name": name, "kind": "jonswap", "hs_m": 2.0, "tp_s": 7.0, "source": "design basis"})
}

/// What every route of the table is tried on: a vessel and a spectrum shared with supplier A,
/// a cabin of supplier A and its finished modal job.
struct World {
    vessel: String,
    spectrum: String,
    cabin_a: String,
    job_a: String,
    spare_key: String,
}

async fn world(app: &TestApp, k: &Keys) -> World {
    let v = app
        .as_key_ok(
            "POST",
            "/api/v1/vessels",
            &k.engineer,
            Some(&vessel("V")),
            201,
        )
        .await;
    let vessel = v["id"].as_str().unwrap().to_string();
    let s = app
        .as_key_ok(
            "POST",
            "/api/v1/spectra",
            &k.engineer,
            Some(&sea_state("S")),
            201,
        )
        .await;
    let spectrum = s["id"].as_str().unwrap().to_string();
    for path in [
        format!("/api/v1/vessels/{vessel}/shares/{}", k.org_a),
        format!("/api/v1/spectra/{spectrum}/shares/{}", k.org_a),
    ] {
        app.as_key_ok("PUT", &path, &k.engineer, None, 204).await;
    }
    let c = app
        .as_key_ok(
            "POST",
            "/api/v1/cabins",
            &k.supplier_a,
            Some(&cabin(3000.0)),
            201,
        )
        .await;
    let cabin_a = c["id"].as_str().unwrap().to_string();
    let j = app
        .as_key_ok(
            "POST",
            "/api/v1/jobs",
            &k.supplier_a,
            Some(&json!({"kind": "modal", "input": {"cabin_id": cabin_a}})),
            202,
        )
        .await;
    let job_a = j["id"].as_str().unwrap().to_string();
    wait_for(app, &k.supplier_a, &job_a).await;
    let spare = app
        .as_key_ok(
            "POST",
            "/api/v1/keys",
            &k.admin,
            Some(&json!({"name": "spare", "role": "engineer"})),
            201,
        )
        .await;
    World {
        vessel,
        spectrum,
        cabin_a,
        job_a,
        spare_key: spare["key"]["id"].as_str().unwrap().to_string(),
    }
}

async fn wait_for(app: &TestApp, key: &str, job: &str) -> Value {
    let start = std::time::Instant::now();
    loop {
        let j = app
            .as_key_ok("GET", &format!("/api/v1/jobs/{job}"), key, None, 200)
            .await;
        if matches!(
            j["status"].as_str(),
            Some("succeeded" | "failed" | "cancelled")
        ) {
            assert_eq!(j["status"], "succeeded", "{j}");
            return j;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "{j}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// The concrete URL of a route of the table in `w`.
fn concrete(path: &str, w: &World, k: &Keys) -> String {
    let id = if path.starts_with("/api/v1/cabins/") {
        &w.cabin_a
    } else if path.starts_with("/api/v1/vessels/") {
        &w.vessel
    } else if path.starts_with("/api/v1/spectra/") {
        &w.spectrum
    } else if path.starts_with("/api/v1/jobs/") {
        &w.job_a
    } else if path.starts_with("/api/v1/keys/") {
        &w.spare_key
    } else {
        &k.org_a
    };
    let mut p = path
        .replace("{id}", id)
        .replace("{revision}", "1")
        .replace("{organisation_id}", &k.org_a);
    if p.ends_with("/samples") {
        p.push_str("?frequency_hz=0.1,0.2");
    }
    p
}

#[tokio::test]
async fn every_role_on_every_route_is_allowed_or_denied_as_the_table_says() {
    let (app, k) = TestApp::spawn_keyed(1).await;
    let w = world(&app, &k).await;
    let roles = [
        (A, "admin", &k.admin),
        (E, "engineer", &k.engineer),
        (S, "supplier", &k.supplier_a),
    ];
    // Refusals first, allowed calls after (some of them change state: archive, unshare, revoke).
    let mut checked = 0;
    for pass_allowed in [false, true] {
        for (method, path, allowed) in EXPECTED {
            let url = concrete(path, &w, &k);
            for (bit, role, key) in roles {
                let ok = *allowed == PUBLIC || allowed & bit != 0;
                if ok != pass_allowed {
                    continue;
                }
                let body = matches!(*method, "POST" | "PUT").then(|| json!({}));
                let res = app.as_key(method, &url, key, body.as_ref()).await;
                let status = res.status().as_u16();
                let text = res.text().await.unwrap();
                if ok {
                    assert!(
                        !matches!(status, 401 | 403),
                        "{role} must be let through {method} {path}: {status} {text}"
                    );
                } else {
                    assert_eq!(
                        status, 403,
                        "{role} must be refused {method} {path}: {text}"
                    );
                    let p: Value = serde_json::from_str(&text).unwrap();
                    assert_eq!(p["type"], "https://deckvib.dev/problems/forbidden");
                }
                checked += 1;
            }
            // Without a key a protected route is a 401 that says how to authenticate.
            if !pass_allowed && *allowed != PUBLIC {
                let res = app
                    .client
                    .request(method.parse().unwrap(), app.url(&url))
                    .send()
                    .await
                    .unwrap();
                assert_eq!(res.status(), 401, "{method} {path} without a key");
                assert_eq!(
                    res.headers()["www-authenticate"],
                    "Bearer realm=\"deckvib\"",
                    "{method} {path}"
                );
            }
        }
    }
    assert_eq!(checked, EXPECTED.len() * 3);
    app.stop().await;
}

#[tokio::test]
async fn the_table_covers_every_operation_of_the_contract() {
    let doc = server::openapi();
    let mut ops = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for (method, op) in item.as_object().unwrap() {
            if !op.is_object() {
                continue;
            }
            let m = method.to_uppercase();
            let expected = EXPECTED
                .iter()
                .find(|(em, ep, _)| *em == m && *ep == path)
                .unwrap_or_else(|| panic!("{m} {path} is not in the access table of this test"));
            let names: Vec<&str> = [(A, "admin"), (E, "engineer"), (S, "supplier")]
                .iter()
                .filter(|(b, _)| expected.2 & b != 0)
                .map(|(_, n)| *n)
                .collect();
            let want = if names.is_empty() {
                json!([])
            } else {
                json!([{"api_key": names}])
            };
            assert_eq!(op["security"], want, "{m} {path}: security of the contract");
            ops.push((m, path.clone()));
        }
    }
    assert_eq!(
        ops.len(),
        EXPECTED.len(),
        "every row of the table is a documented operation"
    );
    assert_eq!(
        doc["components"]["securitySchemes"]["api_key"]["scheme"],
        "bearer"
    );
}

#[tokio::test]
async fn suppliers_see_their_own_and_what_is_shared_and_nothing_else() {
    let (app, k) = TestApp::spawn_keyed(1).await;
    let w = world(&app, &k).await;
    let a = &k.supplier_a;
    let b = &k.supplier_b;
    // A yard cabin and a vessel nobody shared.
    let yard_cabin = app
        .as_key_ok(
            "POST",
            "/api/v1/cabins",
            &k.engineer,
            Some(&cabin(5000.0)),
            201,
        )
        .await["id"]
        .as_str()
        .unwrap()
        .to_string();
    let private_vessel = app
        .as_key_ok(
            "POST",
            "/api/v1/vessels",
            &k.engineer,
            Some(&vessel("private")),
            201,
        )
        .await["id"]
        .as_str()
        .unwrap()
        .to_string();

    // Another supplier's ids answer exactly as ids that do not exist: 404, the same problem.
    let unknown = "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11";
    for (method, path) in [
        ("GET", format!("/api/v1/cabins/{}", w.cabin_a)),
        ("GET", format!("/api/v1/cabins/{}/revisions", w.cabin_a)),
        ("GET", format!("/api/v1/cabins/{}/revisions/1", w.cabin_a)),
        ("DELETE", format!("/api/v1/cabins/{}", w.cabin_a)),
        ("GET", format!("/api/v1/jobs/{}", w.job_a)),
        ("GET", format!("/api/v1/jobs/{}/report", w.job_a)),
        ("GET", format!("/api/v1/jobs/{}/report.html", w.job_a)),
        ("POST", format!("/api/v1/jobs/{}/cancel", w.job_a)),
        ("GET", format!("/api/v1/vessels/{}", w.vessel)),
        ("GET", format!("/api/v1/vessels/{}/excitation", w.vessel)),
        ("GET", format!("/api/v1/spectra/{}", w.spectrum)),
        (
            "GET",
            format!("/api/v1/spectra/{}/samples?frequency_hz=0.1", w.spectrum),
        ),
        ("GET", format!("/api/v1/spectra/{}/statistics", w.spectrum)),
    ] {
        let theirs = app.as_key(method, &path, b, None).await;
        assert_eq!(theirs.status(), 404, "supplier B: {method} {path}");
        let theirs: Value = theirs.json().await.unwrap();
        let last = path.split('/').find(|s| s.len() == 36).unwrap();
        let none = app
            .as_key(method, &path.replace(last, unknown), b, None)
            .await;
        assert_eq!(none.status(), 404);
        let none: Value = none.json().await.unwrap();
        assert_eq!(theirs["type"], none["type"], "{path}");
        assert_eq!(theirs["title"], none["title"], "{path}");
    }
    let put = app
        .as_key(
            "PUT",
            &format!("/api/v1/cabins/{}", w.cabin_a),
            b,
            Some(&cabin(1.0)),
        )
        .await;
    assert_eq!(put.status(), 404, "B cannot revise A's cabin");
    // A reads its own, and what is shared; not the yard's cabin nor the private vessel.
    for path in [
        format!("/api/v1/cabins/{}", w.cabin_a),
        format!("/api/v1/jobs/{}/report", w.job_a),
        format!("/api/v1/vessels/{}", w.vessel),
        format!("/api/v1/vessels/{}/excitation", w.vessel),
        format!("/api/v1/spectra/{}/samples?frequency_hz=0.1", w.spectrum),
    ] {
        app.as_key_ok("GET", &path, a, None, 200).await;
    }
    for path in [
        format!("/api/v1/cabins/{yard_cabin}"),
        format!("/api/v1/vessels/{private_vessel}"),
    ] {
        assert_eq!(
            app.as_key("GET", &path, a, None).await.status(),
            404,
            "{path}"
        );
    }
    let listed = |v: &Value| -> Vec<String> {
        v["items"]
            .as_array()
            .unwrap()
            .iter()
            .map(|i| i["id"].as_str().unwrap().to_string())
            .collect()
    };
    let cabins = app.as_key_ok("GET", "/api/v1/cabins", a, None, 200).await;
    assert_eq!(listed(&cabins), vec![w.cabin_a.clone()]);
    let vessels = app.as_key_ok("GET", "/api/v1/vessels", a, None, 200).await;
    assert_eq!(listed(&vessels), vec![w.vessel.clone()]);
    let spectra = app.as_key_ok("GET", "/api/v1/spectra", a, None, 200).await;
    assert_eq!(
        listed(&spectra),
        vec![w.spectrum.clone()],
        "no catalogue entry unless shared"
    );
    let jobs = app.as_key_ok("GET", "/api/v1/jobs", a, None, 200).await;
    assert_eq!(listed(&jobs), vec![w.job_a.clone()]);
    for path in [
        "/api/v1/cabins",
        "/api/v1/vessels",
        "/api/v1/spectra",
        "/api/v1/jobs",
    ] {
        let page = app.as_key_ok("GET", path, b, None, 200).await;
        assert!(
            listed(&page).is_empty(),
            "supplier B sees nothing in {path}: {page}"
        );
    }
    // The yard sees everything, A's cabin included.
    let all = app
        .as_key_ok("GET", "/api/v1/cabins", &k.engineer, None, 200)
        .await;
    assert_eq!(listed(&all).len(), 2);
    // A job of A's on the shared vessel resolves; one naming the yard's cabin is refused at
    // its field, as for an id that does not exist.
    let bad = app
        .as_key(
            "POST",
            "/api/v1/jobs",
            a,
            Some(&json!({"kind": "modal", "input": {"cabin_id": yard_cabin}})),
        )
        .await;
    assert_eq!(bad.status(), 422);
    let bad: Value = bad.json().await.unwrap();
    assert_eq!(bad["pointer"], "/input/cabin_id");
    // Shares are withdrawn at once.
    app.as_key_ok(
        "DELETE",
        &format!("/api/v1/vessels/{}/shares/{}", w.vessel, k.org_a),
        &k.engineer,
        None,
        204,
    )
    .await;
    let gone = app
        .as_key("GET", &format!("/api/v1/vessels/{}", w.vessel), a, None)
        .await;
    assert_eq!(gone.status(), 404);
    let shares = app
        .as_key_ok(
            "GET",
            &format!("/api/v1/spectra/{}/shares", w.spectrum),
            &k.engineer,
            None,
            200,
        )
        .await;
    assert_eq!(shares["items"][0]["id"], k.org_a.as_str());
    // Sharing with the yard or an unknown organisation is refused.
    let yard = app
        .as_key(
            "PUT",
            &format!(
                "/api/v1/vessels/{}/shares/{}",
                w.vessel, "00000000-0000-7000-8000-000000000001"
            ),
            &k.engineer,
            None,
        )
        .await;
    assert_eq!(yard.status(), 422);
    let nobody = app
        .as_key(
            "PUT",
            &format!("/api/v1/vessels/{}/shares/{unknown}", w.vessel),
            &k.engineer,
            None,
        )
        .await;
    assert_eq!(nobody.status(), 404);
    app.stop().await;
}

#[tokio::test]
async fn revoked_keys_fail_at_once_and_used_keys_record_their_last_use() {
    let (app, k) = TestApp::spawn_keyed(0).await;
    let created = app
        .as_key_ok(
            "POST",
            "/api/v1/keys",
            &k.admin,
            Some(&json!({"name": "short-lived", "role": "engineer"})),
            201,
        )
        .await;
    let token = created["token"].as_str().unwrap().to_string();
    let id = created["key"]["id"].as_str().unwrap().to_string();
    assert!(token.starts_with("dvk_"), "{token}");
    assert_eq!(created["key"]["last_used_at"], Value::Null);
    let me = app.as_key_ok("GET", "/api/v1/me", &token, None, 200).await;
    assert_eq!(me["name"], "short-lived");
    assert_eq!(me["mode"], "keys");
    // The use is recorded (written off the request path, so poll briefly).
    let start = std::time::Instant::now();
    loop {
        let key = app
            .as_key_ok("GET", &format!("/api/v1/keys/{id}"), &k.admin, None, 200)
            .await;
        if key["last_used_at"].is_string() {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(5), "{key}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    // The list never shows a secret.
    let list = app
        .as_key_ok("GET", "/api/v1/keys", &k.admin, None, 200)
        .await;
    assert!(!list.to_string().contains(&token[40..]), "{list}");
    let revoked = app
        .as_key_ok("DELETE", &format!("/api/v1/keys/{id}"), &k.admin, None, 200)
        .await;
    assert_eq!(revoked["revoked"], true);
    let res = app.as_key("GET", "/api/v1/me", &token, None).await;
    assert_eq!(
        res.status(),
        401,
        "a revoked key fails on the very next request"
    );
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["type"], "https://deckvib.dev/problems/unauthorized");
    // Revoking again is idempotent.
    app.as_key_ok("DELETE", &format!("/api/v1/keys/{id}"), &k.admin, None, 200)
        .await;
    // An admin cannot revoke the key it is using (no lock-out by a slip).
    let me = app
        .as_key_ok("GET", "/api/v1/me", &k.admin, None, 200)
        .await;
    let own = app
        .as_key(
            "DELETE",
            &format!("/api/v1/keys/{}", me["key_id"].as_str().unwrap()),
            &k.admin,
            None,
        )
        .await;
    assert_eq!(own.status(), 409);
    app.as_key_ok("GET", "/api/v1/me", &k.admin, None, 200)
        .await;
    // A wrong secret for a real key id, a malformed token and a non-Bearer header all fail.
    let mut wrong = token.clone();
    let last = wrong.pop().unwrap();
    wrong.push(if last == '0' { '1' } else { '0' });
    for bad in [
        k.admin[..k.admin.len() - 1].to_string() + if k.admin.ends_with('0') { "1" } else { "0" },
        wrong,
        "dvk_nope".into(),
    ] {
        let res = app.as_key("GET", "/api/v1/me", &bad, None).await;
        assert_eq!(res.status(), 401, "{bad}");
    }
    let basic = app
        .client
        .get(app.url("/api/v1/me"))
        .header("authorization", "Basic YWRtaW46YWRtaW4=")
        .send()
        .await
        .unwrap();
    assert_eq!(basic.status(), 401);
    // Strict parsing: one scheme (any case), one space, the key, nothing else.
    let header = |h: String| {
        let app = &app;
        async move {
            app.client
                .get(app.url("/api/v1/me"))
                .header("authorization", h)
                .send()
                .await
                .unwrap()
                .status()
        }
    };
    assert_eq!(header(format!("bearer {}", k.admin)).await, 200);
    for bad in [
        format!("Bearer  {}", k.admin),
        format!("Bearer\t{}", k.admin),
        format!("Bearer {}, Basic YWRtaW46YWRtaW4=", k.admin),
        format!("Bearer{}", k.admin),
    ] {
        assert_eq!(header(bad.clone()).await, 401, "{bad:?}");
    }
    app.stop().await;
}

#[tokio::test]
async fn keys_are_made_for_a_role_within_the_right_organisation() {
    let (app, k) = TestApp::spawn_keyed(0).await;
    for (body, pointer) in [
        (json!({"name": "x", "role": "supplier"}), "/organisation_id"),
        (
            json!({"name": "x", "role": "engineer", "organisation_id": k.org_a}),
            "/organisation_id",
        ),
        (
            json!({"name": "x", "role": "supplier", "organisation_id": "00000000-0000-7000-8000-000000000001"}),
            "/organisation_id",
        ),
        (
            json!({"name": "x", "role": "supplier", "organisation_id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11"}),
            "/organisation_id",
        ),
        (json!({"name": " ", "role": "engineer"}), "/name"),
        (json!({"name": "x", "role": "root"}), "/role"),
    ] {
        let res = app
            .as_key("POST", "/api/v1/keys", &k.admin, Some(&body))
            .await;
        assert_eq!(res.status(), 422, "{body}");
        let p: Value = res.json().await.unwrap();
        assert_eq!(p["pointer"], pointer, "{body}: {p}");
    }
    let before = app
        .as_key_ok("GET", "/api/v1/keys", &k.admin, None, 200)
        .await;
    assert_eq!(
        before["items"].as_array().unwrap().len(),
        4,
        "nothing was stored"
    );
    let org = app
        .as_key_ok(
            "POST",
            "/api/v1/organisations",
            &k.admin,
            Some(&json!({"name": "C"})),
            201,
        )
        .await;
    assert_eq!(org["kind"], "supplier");
    let dup = app
        .as_key(
            "POST",
            "/api/v1/organisations",
            &k.admin,
            Some(&json!({"name": "C"})),
        )
        .await;
    assert_eq!(dup.status(), 409);
    let made = app
        .as_key_ok(
            "POST",
            "/api/v1/keys",
            &k.admin,
            Some(&json!({"name": "C portal", "role": "supplier", "organisation_id": org["id"]})),
            201,
        )
        .await;
    let me = app
        .as_key_ok(
            "GET",
            "/api/v1/me",
            made["token"].as_str().unwrap(),
            None,
            200,
        )
        .await;
    assert_eq!(me["role"], "supplier");
    assert_eq!(me["organisation_id"], org["id"]);
    app.stop().await;
}

#[tokio::test]
async fn every_revision_records_who_made_it() {
    let (app, k) = TestApp::spawn_keyed(0).await;
    let c = app
        .as_key_ok(
            "POST",
            "/api/v1/cabins",
            &k.supplier_a,
            Some(&cabin(3000.0)),
            201,
        )
        .await;
    let id = c["id"].as_str().unwrap();
    assert_eq!(c["organisation_id"], k.org_a.as_str());
    assert_eq!(c["revision_author"]["name"], "A integration");
    app.as_key_ok(
        "PUT",
        &format!("/api/v1/cabins/{id}"),
        &k.engineer,
        Some(&cabin(3100.0)),
        200,
    )
    .await;
    app.as_key_ok(
        "PUT",
        &format!("/api/v1/cabins/{id}"),
        &k.supplier_a,
        Some(&cabin(3200.0)),
        200,
    )
    .await;
    let revs = app
        .as_key_ok(
            "GET",
            &format!("/api/v1/cabins/{id}/revisions"),
            &k.supplier_a,
            None,
            200,
        )
        .await;
    let who: Vec<(i64, String, String)> = revs["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["revision"].as_i64().unwrap(),
                r["author"]["name"].as_str().unwrap().to_string(),
                r["author"]["role"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(
        who,
        vec![
            (1, "A integration".into(), "supplier".into()),
            (2, "yard engineer".into(), "engineer".into()),
            (3, "A integration".into(), "supplier".into()),
        ]
    );
    // The seeded catalogue was written by the migration.
    let spectra = app
        .as_key_ok("GET", "/api/v1/spectra", &k.engineer, None, 200)
        .await;
    let first = spectra["items"][0]["id"].as_str().unwrap();
    let revs = app
        .as_key_ok(
            "GET",
            &format!("/api/v1/spectra/{first}/revisions"),
            &k.engineer,
            None,
            200,
        )
        .await;
    assert_eq!(revs["items"][0]["author"]["name"], "migration");
    app.stop().await;
}

#[tokio::test]
async fn a_keyless_loopback_server_is_the_single_local_engineer() {
    let app = TestApp::spawn(0).await;
    let me = app.get_json("/api/v1/me").await;
    assert_eq!(me["role"], "engineer");
    assert_eq!(me["mode"], "local");
    assert_eq!(me["key_id"], Value::Null);
    let c = app.post_ok("/api/v1/cabins", &cabin(2000.0), 201).await;
    assert_eq!(c["revision_author"]["name"], "local engineer");
    // Administration needs an admin key even here.
    let res = app
        .post("/api/v1/keys", &json!({"name": "x", "role": "admin"}))
        .await;
    assert_eq!(res.status(), 403);
    app.stop().await;
}

#[tokio::test]
async fn a_server_on_another_address_refuses_to_start_without_keys() {
    let db = store::TestDatabase::create().await;
    let mut cfg = server::Config::for_database(&db.url);
    cfg.workers = Some(0);
    // Binding is local; nothing is sent anywhere.
    cfg.bind = "0.0.0.0:0".parse().unwrap();
    let err = server::Application::build(cfg.clone())
        .await
        .err()
        .expect("refused");
    let msg = format!("{err:#}");
    assert!(msg.contains("keys create --role admin"), "{msg}");
    // With a key in the database it starts.
    let seed = store::Store::open(&db.url).await.unwrap();
    server::auth::create_key(
        &seed,
        &store::NewKey {
            name: "first admin".into(),
            role: store::Role::Admin,
            organisation_id: store::YARD,
        },
    )
    .await
    .unwrap();
    seed.close().await;
    let app = server::Application::build(cfg)
        .await
        .expect("starts with keys");
    app.store().close().await;
}
