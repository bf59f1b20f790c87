//! `deckvib-worker check <design.json>`: the design-approval check a pipeline runs. Exit 0 on
//! pass, 1 on fail, 2 on invalid input; findings as text lines `SEVERITY rule: message`. A
//! design file is an `approval_check` job input, read by the kind's own parser.

use std::process::{Command, Output};

fn check(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_deckvib-worker"))
        .arg("check")
        .args(args)
        .output()
        .unwrap()
}

fn example(name: &str) -> String {
    format!(
        "{}/../examples/shanti-sagar-xvi/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The kind's example input (`examples/approval_check.json`).
fn kind_example() -> String {
    format!(
        "{}/../examples/approval_check.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn read_json(path: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Writes `content` to a fresh file and returns its path.
fn temp_design(name: &str, content: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("deckvib-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

#[test]
fn a_missing_file_is_invalid_input() {
    let out = check(&["/nonexistent/design.json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("cannot read /nonexistent/design.json"));
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_json_is_invalid_input() {
    let p = temp_design("bad.json", "{\"cabin\": ");
    let out = check(&[p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("malformed JSON"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn a_design_without_use_is_invalid_input() {
    let design: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example("design-rubber.json")).unwrap())
            .unwrap();
    let mut d = design.as_object().unwrap().clone();
    d.remove("use");
    let p = temp_design("no-use.json", &serde_json::Value::Object(d).to_string());
    let out = check(&[p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    // The kind's own message, at the field's pointer.
    assert!(err.contains("/use: missing field `use`"), "{err}");
}

#[test]
fn an_unknown_key_is_invalid_input_naming_it() {
    let mut d = read_json(&example("design-rubber.json"));
    d["usage"] = serde_json::json!("crew_accommodation");
    let p = temp_design("unknown-key.json", &d.to_string());
    let out = check(&[p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("/usage: unknown field `usage`, expected one of"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

/// The kind's optional fields the old key list refused: `cabin_origin_m` (where the cabin
/// sits on deck) and `frequencies_hz` (the analysis grid) run offline to a verdict.
#[test]
fn cabin_origin_and_frequencies_run_offline() {
    let mut d = read_json(&example("design-rubber.json"));
    d["cabin_origin_m"] = serde_json::json!([-20.0, 0.0, 8.0]);
    d["frequencies_hz"] =
        serde_json::json!({"start": 0.5, "stop": 80.0, "points": 120, "spacing": "log"});
    let p = temp_design("origin-grid.json", &d.to_string());
    let out = check(&[p.to_str().unwrap(), "--format", "json"]);
    let code = out.status.code();
    assert!(
        matches!(code, Some(0 | 1)),
        "exit {code:?}, stderr: {}",
        text(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let verdict = &report["result"]["verdict"];
    assert_eq!(
        code,
        Some(if verdict == "pass" { 0 } else { 1 }),
        "{verdict}"
    );
    // The origin was applied: the CoG on deck is the cabin's CoG moved by it.
    let cog: Vec<f64> = serde_json::from_value(d["cabin"]["cog_m"].clone()).unwrap();
    let on_deck: Vec<f64> =
        serde_json::from_value(report["result"]["response"]["cog_deck_m"].clone()).unwrap();
    for (i, o) in [-20.0, 0.0, 8.0].iter().enumerate() {
        assert!((on_deck[i] - (cog[i] + o)).abs() < 1e-9, "{on_deck:?}");
    }
}

/// What the service reads by id (a vessel's `spectrum_ids`, `spectrum_ids`, `cabin_id`,
/// `vessel_id`) cannot be read offline: invalid input naming the field and `--server`.
#[test]
fn references_offline_need_the_server() {
    let design = read_json(&example("design-rubber.json"));
    let id = "00000000-0000-7000-8000-000000000101";
    type Edit = fn(&mut serde_json::Map<String, serde_json::Value>, &str);
    let cases: [(&str, Edit); 4] = [
        ("/vessel/spectrum_ids", |d, id| {
            d["vessel"]["spectrum_ids"] = serde_json::json!([id]);
        }),
        ("/spectrum_ids", |d, id| {
            d.insert("spectrum_ids".into(), serde_json::json!([id]));
        }),
        ("/cabin_id", |d, id| {
            d.remove("cabin");
            d.insert("cabin_id".into(), id.into());
        }),
        ("/vessel_id", |d, id| {
            d.remove("vessel");
            d.insert("vessel_id".into(), id.into());
        }),
    ];
    for (pointer, edit) in cases {
        let mut d = design.as_object().unwrap().clone();
        edit(&mut d, id);
        let p = temp_design(
            &format!("ref-{}.json", pointer.replace('/', "_")),
            &serde_json::Value::Object(d).to_string(),
        );
        let out = check(&[p.to_str().unwrap()]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{pointer}: {}",
            text(&out.stderr)
        );
        let err = text(&out.stderr);
        assert!(
            err.contains(&format!("{pointer}: ")) && err.contains("--server"),
            "{pointer}: {err}"
        );
    }
}

/// The kind's example input runs from the CLI offline with the report — so the verdict —
/// of the library call on the same JSON, whatever optional fields it carries.
#[test]
fn the_kinds_example_runs_from_the_cli_as_the_kind_runs_it() {
    let example = read_json(&kind_example());
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit); 3] = [
        ("as given (with cabin_origin_m)", |_| {}),
        ("with frequencies_hz", |d| {
            d["frequencies_hz"] =
                serde_json::json!({"start": 1.0, "stop": 80.0, "points": 60, "spacing": "log"});
        }),
        ("with rules, no cabin_origin_m", |d| {
            d.as_object_mut().unwrap().remove("cabin_origin_m");
            d["rules"] = serde_json::json!({"resonance_margin": 0.1, "robustness_samples": 50});
        }),
    ];
    for (name, edit) in cases {
        let mut input = example.clone();
        edit(&mut input);
        let p = temp_design(
            &format!(
                "kind-example-{}.json",
                name.replace([' ', '(', ')', ','], "_")
            ),
            &input.to_string(),
        );
        let out = check(&[p.to_str().unwrap(), "--format", "json"]);
        let direct = analysis::run(analysis::Kind::ApprovalCheck, &input, &analysis::NoControl)
            .unwrap_or_else(|e| panic!("{name}: the kind refuses its example: {e}"));
        let direct = serde_json::to_value(direct).unwrap();
        let verdict = direct["result"]["verdict"].as_str().unwrap();
        let expected = match verdict {
            "pass" => 0,
            "fail" => 1,
            v => panic!("{name}: verdict {v}"),
        };
        assert_eq!(
            out.status.code(),
            Some(expected),
            "{name}: verdict {verdict}, stderr: {}",
            text(&out.stderr)
        );
        let report: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{name}: {e}: {}", text(&out.stdout)));
        assert_eq!(report["result"]["verdict"], verdict, "{name}");
        assert_eq!(report, direct, "{name}: the CLI's report is the library's");
    }
}

#[test]
fn an_unreachable_server_is_not_a_pass() {
    // Port 9 (discard) on localhost: nothing listens, the connection is refused at once.
    let out = check(&[
        &example("design-rubber.json"),
        "--server",
        "http://127.0.0.1:9",
        "--timeout",
        "5",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("POST /api/v1/jobs"));
}

/// The reference case (examples/shanti-sagar-xvi): the rubber design fails as the thesis
/// reports — surge (4.44 Hz) next to the cutter's blade passing ×1 (2–4 Hz), heave (8.03 Hz) on
/// its 2nd harmonic (4–8 Hz) — and the NSM redesign near 1 Hz passes.
#[test]
fn check_verdicts_of_the_shanti_sagar_designs() {
    let out = check(&[&example("design-rubber.json")]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "stdout: {stdout}\nstderr: {}",
        text(&out.stderr)
    );
    assert!(stdout.starts_with("verdict: FAIL"), "{stdout}");
    let resonance: Vec<&str> = stdout
        .lines()
        .filter(|l| l.starts_with("ERROR resonance_margin:"))
        .collect();
    assert!(
        resonance
            .iter()
            .any(|l| l.contains("4.44") && l.contains("cutter")),
        "no resonance error for surge 4.44 Hz next to the cutter's blade passing: {stdout}"
    );
    assert!(
        resonance
            .iter()
            .any(|l| l.contains("8.03") && l.contains("cutter")),
        "no resonance error for heave 8.03 Hz on the cutter's 2nd harmonic: {stdout}"
    );

    // The same in JSON: the findings name the modes and the bands.
    let out = check(&[&example("design-rubber.json"), "--format", "json"]);
    assert_eq!(out.status.code(), Some(1));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["kind"], "approval_check");
    assert_eq!(report["result"]["verdict"], "fail");
    let findings = report["result"]["findings"].as_array().unwrap();
    let near = |f_hz: f64| {
        findings.iter().any(|f| {
            f["rule"] == "resonance_margin"
                && f["severity"] == "error"
                && f["frequency_hz"]
                    .as_f64()
                    .is_some_and(|x| (x - f_hz).abs() < 0.01)
                && f["band"]["source"] == "cutter"
        })
    };
    assert!(near(4.44), "surge at 4.44 Hz: {findings:?}");
    assert!(near(8.03), "heave at 8.03 Hz: {findings:?}");
    assert!(report["result"]["rules"].is_object());

    let out = check(&[&example("design-nsm.json")]);
    let stdout = text(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "stdout: {stdout}\nstderr: {}",
        text(&out.stderr)
    );
    assert!(stdout.starts_with("verdict: PASS"), "{stdout}");
    assert!(!stdout.lines().any(|l| l.starts_with("ERROR ")), "{stdout}");
}

/// `(method, path)` → `(status, body)`.
type Route = ((&'static str, String), (u16, serde_json::Value));

/// A one-thread HTTP stand-in for the deckvib server: answers each request by method and path
/// from `routes` (`(method, path) -> (status, body)`), one connection per request.
fn fake_server(routes: Vec<Route>) -> String {
    fake_server_recording(routes).0
}

/// [`fake_server`], also handing over each request as `(method, path, body)`.
fn fake_server_recording(
    routes: Vec<Route>,
) -> (String, std::sync::mpsc::Receiver<(String, String, String)>) {
    use std::io::{BufRead, BufReader, Read, Write};
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let (seen, requests) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for stream in listener.incoming() {
            let Ok(mut stream) = stream else { return };
            let mut reader = BufReader::new(stream.try_clone().unwrap());
            let mut request_line = String::new();
            if reader.read_line(&mut request_line).is_err() {
                continue;
            }
            let mut length = 0usize;
            loop {
                let mut h = String::new();
                if reader.read_line(&mut h).is_err() || h == "\r\n" || h.is_empty() {
                    break;
                }
                if let Some(v) = h.to_ascii_lowercase().strip_prefix("content-length:") {
                    length = v.trim().parse().unwrap_or(0);
                }
            }
            let mut body = vec![0; length];
            let _ = reader.read_exact(&mut body);
            let mut parts = request_line.split_whitespace();
            let (method, path) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
            let _ = seen.send((
                method.to_string(),
                path.to_string(),
                String::from_utf8_lossy(&body).into_owned(),
            ));
            let (status, answer) = routes
                .iter()
                .find(|((m, p), _)| *m == method && p == path)
                .map(|(_, a)| a.clone())
                .unwrap_or((
                    404,
                    serde_json::json!({"title": "Not Found", "detail": path}),
                ));
            let text = answer.to_string();
            let ctype = if status >= 400 {
                "application/problem+json"
            } else {
                "application/json"
            };
            let _ = write!(
                stream,
                "HTTP/1.1 {status} X\r\nContent-Type: {ctype}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{text}",
                text.len()
            );
        }
    });
    (format!("http://{addr}"), requests)
}

#[test]
fn with_a_server_the_job_is_followed_to_its_report() {
    let id = "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11";
    let report = serde_json::json!({"kind": "approval_check", "result": {
        "verdict": "fail",
        "findings": [{"rule": "resonance_margin", "severity": "error",
                      "mode": 1, "frequency_hz": 4.44, "message": "surge 4.44 Hz next to cutter"}],
        "rules": {"resonance_margin": {"margin_percent": 20.0}}}});
    let url = fake_server(vec![
        (
            ("POST", "/api/v1/jobs".into()),
            (202, serde_json::json!({"id": id, "status": "queued"})),
        ),
        (
            ("GET", format!("/api/v1/jobs/{id}")),
            (200, serde_json::json!({"id": id, "status": "succeeded"})),
        ),
        (("GET", format!("/api/v1/jobs/{id}/report")), (200, report)),
    ]);
    let out = check(&[&example("design-rubber.json"), "--server", &url]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.starts_with("verdict: FAIL"), "{stdout}");
    assert!(
        stdout.contains("ERROR resonance_margin: surge 4.44 Hz next to cutter"),
        "{stdout}"
    );
}

#[test]
fn with_a_server_a_422_is_invalid_input() {
    let url = fake_server(vec![(
        ("POST", "/api/v1/jobs".into()),
        (
            422,
            serde_json::json!({"title": "Invalid input", "status": 422, "detail": "invalid input",
                "errors": [{"pointer": "/input/use", "detail": "unknown variant `hotel`"}]}),
        ),
    )]);
    let out = check(&[&example("design-rubber.json"), "--server", &url]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("/input/use: unknown variant `hotel`"),
        "{}",
        text(&out.stderr)
    );
}

/// With a server the design file is the job's input as it is: what the service resolves by id
/// (here `cabin_id`) is posted, not refused, and the service's parser judges it.
#[test]
fn with_a_server_the_design_is_posted_unchanged() {
    let id = "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b12";
    let report = serde_json::json!({"kind": "approval_check", "result": {
        "verdict": "pass", "findings": [], "rules": {}}});
    let (url, requests) = fake_server_recording(vec![
        (
            ("POST", "/api/v1/jobs".into()),
            (202, serde_json::json!({"id": id, "status": "succeeded"})),
        ),
        (("GET", format!("/api/v1/jobs/{id}/report")), (200, report)),
    ]);
    let mut d = read_json(&example("design-rubber.json"));
    let o = d.as_object_mut().unwrap();
    o.remove("cabin");
    o.insert(
        "cabin_id".into(),
        "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11".into(),
    );
    o.insert(
        "cabin_origin_m".into(),
        serde_json::json!([-20.0, 0.0, 8.0]),
    );
    let p = temp_design("server-cabin-id.json", &d.to_string());
    let out = check(&[p.to_str().unwrap(), "--server", &url]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stdout).starts_with("verdict: PASS"));
    let (method, path, body) = requests.recv().unwrap();
    assert_eq!((method.as_str(), path.as_str()), ("POST", "/api/v1/jobs"));
    let posted: serde_json::Value = serde_json::from_str(&body).unwrap();
    assert_eq!(
        posted,
        serde_json::json!({"kind": "approval_check", "input": d})
    );
}
