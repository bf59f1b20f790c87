//! The spectrum catalogue: resources of every kind, validation by pointer, CSV uploads with
//! their line and column errors, samples against the library, statistics, and a vessel
//! response built on a stored sea state.

use analysis::spectra::{Normalisation, SeaState, Spectrum};
use deckvib_tests::{vessel, TestApp};
use serde_json::{json, Value};

fn jonswap() -> Value {
    json!({"name": "North Sea design sea", "kind": "jonswap", "hs_m": 2.5, "tp_s": 8.0,
        "gamma": 3.3, "source": "DNV-RP-C205", "typical": true, "date": "2026-03-01",
        "condition": {"cutter_rpm": 30.0, "soil": "sand", "draught_m": 3.2}})
}

/// An RAO table with heave 1 m/m at two frequencies and one heading (nothing else moves).
fn rao() -> Value {
    let zero = json!({"amplitude": [[0.0, 0.0, 0.0]], "phase_deg": [[0.0, 0.0, 0.0]]});
    json!({
        "reference_point_m": [0.0, 0.0, 0.0], "frequencies_hz": [0.05, 0.2, 0.5],
        "headings_deg": [0.0],
        "surge": zero, "sway": zero,
        "heave": {"amplitude": [[1.0, 0.8, 0.1]], "phase_deg": [[0.0, -10.0, -90.0]]},
        "roll": zero, "pitch": zero, "yaw": zero
    })
}

fn vessel_response(sea: Value) -> Value {
    json!({"name": "heave at the cabin", "kind": "vessel_response", "sea_state": sea,
        "rao": rao(), "heading_deg": 0.0, "position_m": [10.0, 0.0, 4.0]})
}

fn measured() -> Value {
    json!({"name": "cabin floor, cutting", "kind": "measured", "quantity": "velocity",
        "metric": "rms", "unit": "mm/s", "direction": "z", "measurement_point": "floor centre",
        "frequency_hz": [4.0, 8.0, 12.5], "value": [0.8, 1.6, 0.9]})
}

/// The sea states of the default catalogue a fresh database holds (they list first: their
/// fixed ids sort before any id the store makes).
const CATALOGUE: [&str; 2] = [
    "00000000-0000-7000-8000-000000000101",
    "00000000-0000-7000-8000-000000000102",
];

/// The ids of the spectra this test stored (the default catalogue left out).
async fn ids(app: &TestApp) -> Vec<String> {
    let page = app.get_json("/api/v1/spectra?include_archived=true").await;
    page["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["id"].as_str().unwrap().to_string())
        .filter(|id| !CATALOGUE.contains(&id.as_str()))
        .collect()
}

fn pointers(problem: &Value) -> Vec<String> {
    problem["errors"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["pointer"].as_str().unwrap().to_string())
        .collect()
}

async fn post_csv(app: &TestApp, query: &str, csv: &str) -> (u16, Value) {
    let res = app
        .client
        .post(app.url(&format!("/api/v1/spectra?{query}")))
        .header("content-type", "text/csv")
        .body(csv.to_string())
        .send()
        .await
        .unwrap();
    let status = res.status().as_u16();
    (status, res.json().await.unwrap())
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_kind_is_created_read_listed_revised_and_archived() {
    let app = TestApp::spawn(0).await;
    let v = app
        .post_ok("/api/v1/vessels", &vessel("Shanti Sagar XVI"), 201)
        .await;
    let mut sea = jonswap();
    sea["vessel_id"] = v["id"].clone();
    sea["position_m"] = json!([0.0, 0.0, 0.0]);
    let pm = json!({"name": "PM", "kind": "pierson_moskowitz", "hs_m": 1.0, "tp_s": 6.0});
    let inline_sea = json!({"kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0});
    let bodies = [sea, pm, vessel_response(inline_sea), measured()];
    let mut created = Vec::new();
    for body in &bodies {
        let res = app.post("/api/v1/spectra", body).await;
        assert_eq!(res.status(), 201);
        let location = res.headers()["location"].to_str().unwrap().to_string();
        let r: Value = res.json().await.unwrap();
        let id = r["id"].as_str().unwrap().to_string();
        assert_eq!(location, format!("/api/v1/spectra/{id}"));
        assert_eq!(r["revision"], 1);
        assert_eq!(&r["spec"], body, "stored as submitted");
        let got = app.get_json(&format!("/api/v1/spectra/{id}")).await;
        assert_eq!(&got["spec"], body);
        created.push(id);
    }
    assert_eq!(ids(&app).await, created);
    // Pagination: pages of two; the default catalogue's two sea states fill the first.
    let p1 = app.get_json("/api/v1/spectra?limit=2").await;
    let first: Vec<&str> = p1["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["id"].as_str().unwrap())
        .collect();
    assert_eq!(first, CATALOGUE);
    let cursor = p1["next_cursor"].as_str().unwrap();
    let p2 = app
        .get_json(&format!("/api/v1/spectra?limit=2&cursor={cursor}"))
        .await;
    assert_eq!(p2["items"][0]["id"], created[0].as_str());
    let cursor = p2["next_cursor"].as_str().unwrap();
    let p3 = app
        .get_json(&format!("/api/v1/spectra?limit=2&cursor={cursor}"))
        .await;
    assert_eq!(p3["items"][0]["id"], created[2].as_str());

    for (id, body) in created.iter().zip(&bodies) {
        let mut next = body.clone();
        next["notes"] = json!("revised");
        let res = app.put(&format!("/api/v1/spectra/{id}"), &next).await;
        assert_eq!(res.status(), 200);
        let r: Value = res.json().await.unwrap();
        assert_eq!(r["revision"], 2);
        let old = app
            .get_json(&format!("/api/v1/spectra/{id}/revisions/1"))
            .await;
        assert_eq!(&old["spec"], body, "revision 1 is unchanged");
        assert_eq!(old["latest_revision"], 2);
    }
    let res = app.delete(&format!("/api/v1/spectra/{}", created[1])).await;
    assert_eq!(res.status(), 204);
    let listed = app.get_json("/api/v1/spectra").await;
    assert_eq!(
        listed["items"].as_array().unwrap().len(),
        CATALOGUE.len() + 3,
        "the archived one is no longer listed"
    );
    let archived = app
        .get_json(&format!("/api/v1/spectra/{}", created[1]))
        .await;
    assert_eq!(archived["archived"], true);
    let res = app
        .put(&format!("/api/v1/spectra/{}", created[1]), &bodies[1])
        .await;
    assert_eq!(res.status(), 409);
    let res = app
        .get("/api/v1/spectra/01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11")
        .await;
    assert_eq!(res.status(), 404);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn invalid_bodies_are_named_by_pointer_and_not_stored() {
    let app = TestApp::spawn(0).await;
    let cases: Vec<(Value, Vec<&str>)> = vec![
        (
            json!({"kind": "jonswap", "hs_m": -2.0, "tp_s": 8.0}),
            vec!["/name", "/hs_m"],
        ),
        (
            json!({"name": "x", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0, "date": "2026-02-30",
                "position_m": [0.0, 1.0], "condition": {"draught_m": -1.0}}),
            vec!["/position_m"],
        ),
        (
            json!({"name": "x", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0, "date": "2026-02-30",
                "condition": {"draught_m": -1.0}}),
            vec!["/condition/draught_m", "/date"],
        ),
        (
            json!({"name": "x", "kind": "pierson_moskowitz", "hs_m": 2.0, "tp_s": 8.0, "gamma": 3.3}),
            vec!["/gamma"],
        ),
        (json!({"name": "x", "kind": "wind"}), vec!["/kind"]),
        (
            json!({"name": "x", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0,
                "vessel_id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11"}),
            vec!["/vessel_id"],
        ),
        (
            {
                let mut m = measured();
                m["direction"] = json!("up");
                m
            },
            vec!["/direction"],
        ),
        (
            {
                let mut m = measured();
                m["unit"] = json!("(mm/s)^2/Hz");
                m
            },
            vec!["/unit"],
        ),
        (
            {
                let mut m = measured();
                m["frequency_hz"] = json!([4.0, 4.0, -1.0]);
                m
            },
            vec!["/frequency_hz/1", "/frequency_hz/2"],
        ),
        (
            {
                let mut r = vessel_response(json!({"kind": "jonswap", "hs_m": 2.0, "tp_s": 0.0}));
                r.as_object_mut().unwrap().remove("position_m");
                r
            },
            vec!["/position_m"],
        ),
        (
            vessel_response(json!({"kind": "jonswap", "hs_m": 2.0, "tp_s": 0.0})),
            vec!["/sea_state/tp_s"],
        ),
    ];
    for (body, expected) in cases {
        let res = app.post("/api/v1/spectra", &body).await;
        assert_eq!(res.status(), 422, "{body}");
        assert_eq!(
            res.headers()["content-type"],
            "application/problem+json",
            "{body}"
        );
        let p: Value = res.json().await.unwrap();
        assert_eq!(pointers(&p), expected, "{body}: {p}");
    }
    assert!(ids(&app).await.is_empty(), "nothing stored");
    app.stop().await;
}

/// A handheld vibration meter's export: `;` separated, decimal commas, a unit in the header.
const HANDHELD_EXPORT: &str = "Frequency [Hz];Velocity RMS [mm/s]\n\
4,0;0,80\n\
8,0;1,60\n\
12,5;0,90\n\
25,0;0,35\n";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn csv_from_a_handheld_meter_is_stored_as_measured_json() {
    let app = TestApp::spawn(0).await;
    let (status, r) = post_csv(
        &app,
        "name=Cabin%20floor&quantity=velocity&metric=rms&unit=mm/s&direction=z&measurement_point=floor%20centre&position_m=10,0,4.5&cutter_rpm=32&soil=clay&date=2026-11-03&author=J.%20Smit",
        HANDHELD_EXPORT,
    )
    .await;
    assert_eq!(status, 201, "{r}");
    let spec = &r["spec"];
    assert_eq!(spec["kind"], "measured");
    assert_eq!(spec["unit"], "mm/s", "the original unit is kept");
    assert_eq!(spec["frequency_hz"], json!([4.0, 8.0, 12.5, 25.0]));
    assert_eq!(
        spec["value"],
        json!([0.8, 1.6, 0.9, 0.35]),
        "values as given"
    );
    assert_eq!(spec["csv_lines"], 4);
    assert_eq!(spec["position_m"], json!([10.0, 0.0, 4.5]));
    assert_eq!(
        spec["condition"],
        json!({"cutter_rpm": 32.0, "soil": "clay"})
    );
    assert_eq!(spec["measurement_point"], "floor centre");
    // Samples come back in SI: 0.8 mm/s → 8e-4 m/s.
    let id = r["id"].as_str().unwrap();
    let s = app
        .get_json(&format!("/api/v1/spectra/{id}/samples?frequency_hz=4,8"))
        .await;
    assert_eq!(s["unit"], "m/s");
    assert_eq!(s["metric"], "rms");
    assert!((s["value"][0].as_f64().unwrap() - 8e-4).abs() < 1e-15);
    // The stored JSON is an ordinary body: a PUT of it as JSON is revision 2.
    let mut again = spec.clone();
    again["notes"] = json!("re-read");
    let res = app.put(&format!("/api/v1/spectra/{id}"), &again).await;
    assert_eq!(res.status(), 200);
    // A CSV PUT replaces it too.
    let res = app
        .client
        .put(app.url(&format!(
            "/api/v1/spectra/{id}?name=x&quantity=velocity&metric=rms&unit=mm/s&direction=y"
        )))
        .header("content-type", "text/csv")
        .body("f,value\n5,1\n")
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), 200);
    let r: Value = res.json().await.unwrap();
    assert_eq!(r["revision"], 3);
    assert_eq!(r["spec"]["direction"], "y");
    // Metadata errors name the query parameter; nothing is stored.
    let (status, p) = post_csv(
        &app,
        "name=x&quantity=speed&metric=rms&unit=mm/s&position_m=1,2",
        HANDHELD_EXPORT,
    )
    .await;
    assert_eq!(status, 422, "{p}");
    assert_eq!(pointers(&p), vec!["/query/position_m"]);
    let (status, p) = post_csv(
        &app,
        "name=x&quantity=speed&metric=rms&unit=mm/s",
        HANDHELD_EXPORT,
    )
    .await;
    assert_eq!(status, 422, "{p}");
    assert_eq!(pointers(&p), vec!["/query/quantity"]);
    let (status, p) = post_csv(&app, "name=x&colour=red", HANDHELD_EXPORT).await;
    assert_eq!(status, 422, "{p}");
    assert_eq!(pointers(&p), vec!["/query/colour"]);
    assert_eq!(ids(&app).await, vec![id.to_string()]);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_csv_files_name_line_and_column_and_store_nothing() {
    let app = TestApp::spawn(0).await;
    let query = "name=x&quantity=velocity&metric=rms&unit=mm/s&direction=z";
    let cases: [(&str, &str, u64, usize, &str); 4] = [
        ("missing column", "Frequency [Hz]\n4\n8\n", 1, 2, ""),
        (
            "text in a number",
            "Frequency [Hz];Velocity RMS [mm/s]\n4,0;0,80\n8,0;1,6x\n",
            3,
            2,
            "Velocity RMS [mm/s]",
        ),
        (
            "negative frequency",
            "Frequency [Hz];Velocity RMS [mm/s]\n-4,0;0,80\n8,0;1,60\n",
            2,
            1,
            "Frequency [Hz]",
        ),
        (
            "unsorted",
            "Frequency [Hz];Velocity RMS [mm/s]\n4,0;0,80\n12,5;0,90\n8,0;1,60\n",
            4,
            1,
            "Frequency [Hz]",
        ),
    ];
    // A JSON body with a CSV upload's metadata in the query string: they would be ignored, so
    // the request is refused naming the first, and nothing is stored.
    let r = app
        .post("/api/v1/spectra?name=x&cutter_rpm=30", &jonswap())
        .await;
    assert_eq!(r.status(), 422);
    let p: Value = r.json().await.unwrap();
    assert_eq!(p["pointer"], "/query/name", "{p}");
    assert!(ids(&app).await.is_empty(), "nothing stored");
    // Likewise a revision (PUT takes JSON or CSV as POST does): no new revision.
    let url = format!("/api/v1/spectra/{}", CATALOGUE[0]);
    let before = app.get_json(&url).await["latest_revision"].clone();
    let r = app.put(&format!("{url}?typical=true"), &jonswap()).await;
    assert_eq!(r.status(), 422);
    let p: Value = r.json().await.unwrap();
    assert_eq!(p["pointer"], "/query/typical", "{p}");
    assert_eq!(app.get_json(&url).await["latest_revision"], before);
    for (what, csv, line, column, column_name) in cases {
        let (status, p) = post_csv(&app, query, csv).await;
        assert_eq!(status, 422, "{what}: {p}");
        assert_eq!(p["pointer"], "/csv", "{what}");
        let e = &p["errors"][0];
        assert_eq!(e["pointer"], "/csv", "{what}");
        assert_eq!(e["line"], line, "{what}: {p}");
        assert_eq!(e["column"], column, "{what}: {p}");
        assert_eq!(e["column_name"], column_name, "{what}: {p}");
        assert!(e["detail"].as_str().is_some_and(|d| !d.is_empty()));
        assert!(ids(&app).await.is_empty(), "{what}: nothing stored");
    }
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn jonswap_samples_equal_the_library_and_convert() {
    let app = TestApp::spawn(0).await;
    let r = app.post_ok("/api/v1/spectra", &jonswap(), 201).await;
    let id = r["id"].as_str().unwrap();
    let sea = SeaState::jonswap(
        2.5,
        8.0,
        Some(3.3),
        SeaState::SIGMA_A,
        SeaState::SIGMA_B,
        Normalisation::Dnv,
    )
    .unwrap();
    let f: Vec<f64> = (1..=1000).map(|i| i as f64 * 0.001).collect();
    let list = f
        .iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(",");
    let s = app
        .get_json(&format!("/api/v1/spectra/{id}/samples?frequency_hz={list}"))
        .await;
    assert_eq!(s["unit"], "m^2/Hz");
    assert_eq!(s["quantity"], "displacement");
    assert_eq!(s["metric"], "psd");
    let values = s["value"].as_array().unwrap();
    assert_eq!(values.len(), 1000);
    for (x, v) in f.iter().zip(values) {
        let want = sea.s_hz(*x);
        let got = v.as_f64().unwrap();
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{x} Hz: {got} vs {want}"
        );
    }
    // Velocity: S_v = ω² S_x, on a range grid.
    let s = app
        .get_json(&format!(
            "/api/v1/spectra/{id}/samples?start=0.05&stop=0.5&points=10&spacing=lin&quantity=velocity"
        ))
        .await;
    assert_eq!(s["unit"], "(m/s)^2/Hz");
    for (x, v) in s["frequency_hz"]
        .as_array()
        .unwrap()
        .iter()
        .zip(s["value"].as_array().unwrap())
    {
        let x = x.as_f64().unwrap();
        let w = 2.0 * std::f64::consts::PI * x;
        let want = w * w * sea.s_hz(x);
        assert!((v.as_f64().unwrap() - want).abs() <= 1e-12 * want);
    }
    // Bad parameters name themselves; unknown ids and revisions are 404.
    for (q, pointer) in [
        ("frequency_hz=0.1,abc", "/query/frequency_hz/1"),
        ("frequency_hz=0.1,-1", "/query/frequency_hz/1"),
        ("", "/query/frequency_hz"),
        ("start=0&stop=1&points=10", "/query/start"),
        ("start=0.1&stop=1", "/query/points"),
        ("frequency_hz=0.1&points=3", "/query/frequency_hz"),
        ("frequency_hz=0.1&quantity=jerk", "/query/quantity"),
        ("frequency_hz=0.1&dof=heave", "/query/dof"),
        ("frequency_hz=0.1&revision=0", "/query/revision"),
        (
            "frequency_hz=0.1,1e300&quantity=acceleration",
            "/query/frequency_hz/1",
        ),
        (
            "start=1&stop=1e300&points=5&quantity=velocity",
            "/query/stop",
        ),
    ] {
        let res = app.get(&format!("/api/v1/spectra/{id}/samples?{q}")).await;
        assert_eq!(res.status(), 422, "{q}");
        let p: Value = res.json().await.unwrap();
        assert_eq!(p["pointer"], pointer, "{q}: {p}");
    }
    let res = app
        .get(&format!(
            "/api/v1/spectra/{id}/samples?frequency_hz=0.1&revision=7"
        ))
        .await;
    assert_eq!(res.status(), 404);
    let res = app
        .get("/api/v1/spectra/01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11/samples?frequency_hz=0.1")
        .await;
    assert_eq!(res.status(), 404);
    let res = app.get("/api/v1/spectra/nope/statistics").await;
    assert_eq!(res.status(), 404);
    app.stop().await;
}

/// The revision a samples answer came from, by its entity tag.
fn etag(res: &reqwest::Response) -> String {
    res.headers()["etag"].to_str().unwrap().to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn samples_name_their_revision_and_see_new_revisions() {
    let a = TestApp::spawn(0).await;
    let r = a.post_ok("/api/v1/spectra", &jonswap(), 201).await;
    let id = r["id"].as_str().unwrap().to_string();
    let path = format!("/api/v1/spectra/{id}/samples?frequency_hz=0.1,0.2");
    let first = a.get(&path).await;
    assert_eq!(etag(&first), "\"r1\"");
    let v1: Value = first.json().await.unwrap();
    // If-None-Match with the tag: 304, no body.
    let res = a
        .client
        .get(a.url(&path))
        .header("if-none-match", "\"r1\"")
        .send()
        .await
        .unwrap();
    assert_eq!(res.status(), 304);
    assert_eq!(etag(&res), "\"r1\"");
    // A revision written through this server is sampled at once.
    let mut body = jonswap();
    body["hs_m"] = json!(5.0);
    assert_eq!(
        a.put(&format!("/api/v1/spectra/{id}"), &body)
            .await
            .status(),
        200
    );
    let res = a.get(&path).await;
    assert_eq!(etag(&res), "\"r2\"");
    let v2: Value = res.json().await.unwrap();
    // Hs doubled: the PSD is four times as high at every frequency.
    for (x, y) in v1["value"]
        .as_array()
        .unwrap()
        .iter()
        .zip(v2["value"].as_array().unwrap())
    {
        let ratio = y.as_f64().unwrap() / x.as_f64().unwrap();
        assert!((ratio - 4.0).abs() < 1e-12, "{ratio}");
    }
    // A pinned revision is exact whatever is latest.
    let res = a.get(&format!("{path}&revision=1")).await;
    assert_eq!(etag(&res), "\"r1\"");
    assert_eq!(res.json::<Value>().await.unwrap(), v1);

    // A second server on the same database (another process, as far as caches go) sees a
    // revision written through the first within the stated second.
    let db = a.db_url.clone();
    let b = TestApp::spawn_with(move |c| {
        c.workers = Some(0);
        c.database_url = db;
    })
    .await;
    assert_eq!(etag(&b.get(&path).await), "\"r2\"");
    body["hs_m"] = json!(1.0);
    assert_eq!(
        a.put(&format!("/api/v1/spectra/{id}"), &body)
            .await
            .status(),
        200
    );
    tokio::time::sleep(server::spectrum_cache::LATEST_TTL + std::time::Duration::from_millis(100))
        .await;
    assert_eq!(etag(&b.get(&path).await), "\"r3\"");
    b.stop().await;
    a.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn statistics_of_an_integral_jonswap_give_its_hs() {
    let app = TestApp::spawn(0).await;
    let body = json!({"name": "integral", "kind": "jonswap", "hs_m": 3.0, "tp_s": 9.0,
        "gamma": 3.3, "normalisation": "integral"});
    let r = app.post_ok("/api/v1/spectra", &body, 201).await;
    let id = r["id"].as_str().unwrap();
    let s = app
        .get_json(&format!("/api/v1/spectra/{id}/statistics"))
        .await;
    assert_eq!(s["min_hz"], 0.0);
    assert_eq!(s["max_hz"], 2.0);
    assert_eq!(s["points"], 20_000);
    assert_eq!(s["unit"], "m^2/Hz");
    let hs = s["hs_m"].as_f64().unwrap();
    assert!((hs - 3.0).abs() < 1e-3, "Hs {hs}");
    let tp = s["tp_s"].as_f64().unwrap();
    assert!((tp - 9.0).abs() < 0.01, "Tp {tp}");
    let m0 = s["m0"].as_f64().unwrap();
    assert!((s["rms"].as_f64().unwrap() - m0.sqrt()).abs() < 1e-12);
    // A band around the peak holds less; velocity has its own unit.
    let b = app
        .get_json(&format!(
            "/api/v1/spectra/{id}/statistics?min_hz=0.08&max_hz=0.14&quantity=velocity"
        ))
        .await;
    assert_eq!(b["unit"], "(m/s)^2/Hz");
    assert_eq!(b["min_hz"], 0.08);
    for (q, pointer) in [
        ("min_hz=0.5&max_hz=0.1", "/query/max_hz"),
        ("max_hz=-1", "/query/max_hz"),
        ("min_hz=x", "/query/min_hz"),
        ("max_hz=1e300", "/query/max_hz"),
    ] {
        let res = app
            .get(&format!("/api/v1/spectra/{id}/statistics?{q}"))
            .await;
        assert_eq!(res.status(), 422, "{q}");
        let p: Value = res.json().await.unwrap();
        assert_eq!(p["pointer"], pointer, "{q}: {p}");
    }
    // A measured line spectrum has no moments.
    let m = app.post_ok("/api/v1/spectra", &measured(), 201).await;
    let res = app
        .get(&format!(
            "/api/v1/spectra/{}/statistics",
            m["id"].as_str().unwrap()
        ))
        .await;
    assert_eq!(res.status(), 422);
    app.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn vessel_response_on_a_stored_sea_state_pins_its_revision() {
    let app = TestApp::spawn(0).await;
    let sea = app.post_ok("/api/v1/spectra", &jonswap(), 201).await;
    let sea_id = sea["id"].as_str().unwrap().to_string();
    let mut body = vessel_response(Value::Null);
    let o = body.as_object_mut().unwrap();
    o.remove("sea_state");
    o.insert("sea_state_id".into(), json!(sea_id));
    let r = app.post_ok("/api/v1/spectra", &body, 201).await;
    assert_eq!(
        r["spec"]["sea_state_revision"], 1,
        "the revision used is pinned"
    );
    let id = r["id"].as_str().unwrap().to_string();

    // A later revision of the sea state does not change the response.
    let mut rougher = jonswap();
    rougher["hs_m"] = json!(4.0);
    let res = app
        .put(&format!("/api/v1/spectra/{sea_id}"), &rougher)
        .await;
    assert_eq!(res.status(), 200);
    let inline = vessel_response(json!({"kind": "jonswap", "hs_m": 2.5, "tp_s": 8.0,
        "gamma": 3.3}));
    let mut kind_only = inline.clone();
    kind_only.as_object_mut().unwrap().remove("name");
    let direct = Spectrum::from_json(&kind_only, "").unwrap();
    let f = [0.05, 0.1, 0.2, 0.35, 0.5, 0.8];
    let want = direct.samples(&f, None, Some(2)).unwrap();
    let got = app
        .get_json(&format!(
            "/api/v1/spectra/{id}/samples?frequency_hz=0.05,0.1,0.2,0.35,0.5,0.8&dof=heave"
        ))
        .await;
    assert_eq!(got["unit"], "m^2/Hz");
    assert_eq!(got["value"][5], Value::Null, "outside the RAO table");
    for (g, w) in got["value"].as_array().unwrap().iter().zip(&want.value) {
        match w {
            Some(w) => assert!((g.as_f64().unwrap() - w).abs() <= 1e-12 * w.abs()),
            None => assert!(g.is_null()),
        }
    }
    // The dof is required, a rotation has no velocity in m, statistics over the RAO range.
    let res = app
        .get(&format!("/api/v1/spectra/{id}/samples?frequency_hz=0.1"))
        .await;
    assert_eq!(res.status(), 422);
    let p: Value = res.json().await.unwrap();
    assert_eq!(p["pointer"], "/query/dof");
    let res = app
        .get(&format!(
            "/api/v1/spectra/{id}/samples?frequency_hz=0.1&dof=roll&quantity=velocity"
        ))
        .await;
    assert_eq!(res.status(), 422);
    let st = app
        .get_json(&format!("/api/v1/spectra/{id}/statistics?dof=heave"))
        .await;
    assert_eq!(st["min_hz"], 0.05);
    assert_eq!(st["max_hz"], 0.5);
    assert!(st["m0"].as_f64().unwrap() > 0.0);

    // Naming the new revision explicitly works too; references that cannot be resolved are
    // the referring field's 422, and nothing is stored.
    let mut at2 = body.clone();
    at2["sea_state_revision"] = json!(2);
    let r2 = app.post_ok("/api/v1/spectra", &at2, 201).await;
    assert_eq!(r2["spec"]["sea_state_revision"], 2);
    let before = ids(&app).await;
    let measured_id = {
        let m = app.post_ok("/api/v1/spectra", &measured(), 201).await;
        m["id"].as_str().unwrap().to_string()
    };
    let before = [before, vec![measured_id.clone()]].concat();
    for (edit, pointer) in [
        (
            json!({"sea_state_id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11"}),
            "/sea_state_id",
        ),
        (json!({"sea_state_id": "not-an-id"}), "/sea_state_id"),
        (json!({"sea_state_id": measured_id}), "/sea_state_id"),
        (json!({"sea_state_id": id}), "/sea_state_id"),
        (json!({"sea_state_revision": 9}), "/sea_state_revision"),
        (
            json!({"sea_state": {"kind": "jonswap", "hs_m": 1.0, "tp_s": 5.0}}),
            "/sea_state_id",
        ),
    ] {
        let mut b = body.clone();
        for (k, v) in edit.as_object().unwrap() {
            b[k] = v.clone();
        }
        let res = app.post("/api/v1/spectra", &b).await;
        assert_eq!(res.status(), 422, "{edit}");
        let p: Value = res.json().await.unwrap();
        assert_eq!(pointers(&p), vec![pointer], "{edit}: {p}");
    }
    assert_eq!(ids(&app).await, before);
    app.stop().await;
}

/// The CSV-only routes (`POST /spectra/csv`, `PUT /spectra/{id}/csv`) store what the CSV
/// upload of `POST /spectra` stores, refuse JSON with a 415 naming the JSON route, and
/// declare the metadata a CSV needs as required parameters in the contract.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_csv_routes_store_the_same_and_declare_their_required_metadata() {
    let app = TestApp::spawn(0).await;
    let query = "name=Cabin%20floor&quantity=velocity&metric=rms&unit=mm/s&direction=z";
    let send = |method: reqwest::Method, path: String, ct: &'static str, body: String| {
        let app = &app;
        async move {
            let res = app
                .client
                .request(method, app.url(&path))
                .header("content-type", ct)
                .body(body)
                .send()
                .await
                .unwrap();
            let status = res.status().as_u16();
            (status, res.json::<Value>().await.unwrap())
        }
    };
    let (status, a) = send(
        reqwest::Method::POST,
        format!("/api/v1/spectra/csv?{query}"),
        "text/csv",
        HANDHELD_EXPORT.into(),
    )
    .await;
    assert_eq!(status, 201, "{a}");
    let (status, b) = post_csv(&app, query, HANDHELD_EXPORT).await;
    assert_eq!(status, 201, "{b}");
    assert_eq!(a["spec"], b["spec"], "the same stored body either way");
    let id = a["id"].as_str().unwrap();
    let (status, r) = send(
        reqwest::Method::PUT,
        format!("/api/v1/spectra/{id}/csv?{query}"),
        "text/csv",
        "f,value\n5,1\n".into(),
    )
    .await;
    assert_eq!((status, r["revision"].as_i64()), (200, Some(2)), "{r}");
    // Missing metadata is named; a JSON body is sent elsewhere.
    let (status, p) = send(
        reqwest::Method::POST,
        "/api/v1/spectra/csv?quantity=velocity&metric=rms&unit=mm/s&direction=z".into(),
        "text/csv",
        HANDHELD_EXPORT.into(),
    )
    .await;
    assert_eq!(status, 422, "{p}");
    assert!(pointers(&p).contains(&"/query/name".to_string()), "{p}");
    let (status, p) = send(
        reqwest::Method::POST,
        "/api/v1/spectra/csv".into(),
        "application/json",
        measured().to_string(),
    )
    .await;
    assert_eq!(status, 415, "{p}");
    assert!(
        p["detail"].as_str().unwrap().contains("/api/v1/spectra"),
        "{p}"
    );
    // The contract requires what a CSV upload needs.
    let doc = app.get_json("/openapi.json").await;
    for (path, method) in [
        ("/api/v1/spectra/csv", "post"),
        ("/api/v1/spectra/{id}/csv", "put"),
    ] {
        let params = doc["paths"][path][method]["parameters"].as_array().unwrap();
        for name in ["name", "quantity", "metric", "unit", "direction"] {
            let p = params.iter().find(|p| p["name"] == name).unwrap();
            assert_eq!(p["required"], true, "{method} {path} {name}");
        }
        assert_eq!(
            params.iter().find(|p| p["name"] == "notes").unwrap()["required"],
            false
        );
    }
    app.stop().await;
}
