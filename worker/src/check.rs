//! `deckvib-worker check <design.json>`: the design-approval check for pipelines.
//!
//! A design file is `{cabin, vessel, use, rules?, spectra?}` with the cabin and vessel JSON of
//! the API, inline. The check runs the `approval_check` analysis offline (default) or, with
//! `--server URL`, as a job of a running deckvib service. Exit codes: 0 the verdict is pass,
//! 1 it is fail (or the check could not be completed: server unreachable, job failed, timeout),
//! 2 the input is invalid. A failing check is a normal report, printed like a passing one.

use std::time::{Duration, Instant};

use serde_json::{json, Map, Value};

use crate::analyze::{EXIT_FAILURE, EXIT_INVALID_INPUT, EXIT_OK};

/// Keys of a design file; each is passed to the analysis under the same name.
const DESIGN_KEYS: [&str; 5] = ["cabin", "vessel", "use", "rules", "spectra"];
const REQUIRED_KEYS: [&str; 3] = ["cabin", "vessel", "use"];

/// How findings are printed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Format {
    /// Verdict, one line per finding, the rule set used.
    #[default]
    Text,
    /// The report JSON.
    Json,
}

/// Options of `check`.
#[derive(Debug, Clone)]
pub struct CheckOptions {
    /// Design file path.
    pub design: String,
    /// Base URL of a deckvib server (`http://host:port`); `None` runs offline.
    pub server: Option<String>,
    /// With `server`: the API key sent as `Authorization: Bearer …` (a server that requires
    /// keys answers 401 without one).
    pub api_key: Option<String>,
    /// How long to wait for the server's job to finish.
    pub timeout: Duration,
    pub format: Format,
}

/// Why the check produced no verdict: the exit code and the lines for stderr.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub code: u8,
    pub lines: Vec<String>,
}

impl Failure {
    fn invalid(lines: Vec<String>) -> Self {
        Failure {
            code: EXIT_INVALID_INPUT,
            lines,
        }
    }

    fn failed(line: impl Into<String>) -> Self {
        Failure {
            code: EXIT_FAILURE,
            lines: vec![line.into()],
        }
    }
}

/// Runs the check and writes the findings (`out`) or the reasons there are none (`err`).
/// Returns the exit code.
pub fn check(
    opts: &CheckOptions,
    out: &mut dyn std::io::Write,
    err: &mut dyn std::io::Write,
) -> u8 {
    match run_check(opts) {
        Ok(report) => match render(&report, opts.format) {
            Ok((text, code)) => {
                let _ = write!(out, "{text}");
                code
            }
            Err(f) => report_failure(err, &f),
        },
        Err(f) => report_failure(err, &f),
    }
}

fn report_failure(err: &mut dyn std::io::Write, f: &Failure) -> u8 {
    for l in &f.lines {
        let _ = writeln!(err, "deckvib-worker check: {l}");
    }
    f.code
}

fn run_check(opts: &CheckOptions) -> Result<Value, Failure> {
    let text = std::fs::read_to_string(&opts.design)
        .map_err(|e| Failure::invalid(vec![format!("cannot read {}: {e}", opts.design)]))?;
    let design: Value = serde_json::from_str(&text)
        .map_err(|e| Failure::invalid(vec![format!("{}: malformed JSON: {e}", opts.design)]))?;
    let input = design_input(&design).map_err(Failure::invalid)?;
    match &opts.server {
        None => run_offline(&input),
        Some(url) => run_on_server(url, opts.api_key.as_deref(), &input, opts.timeout),
    }
}

/// The `approval_check` input of a design file: its keys, checked and passed on as they are.
/// Errors are `pointer: message` lines.
pub fn design_input(design: &Value) -> Result<Value, Vec<String>> {
    let Some(obj) = design.as_object() else {
        return Err(vec![
            "/: a design file is a JSON object {cabin, vessel, use, rules?, spectra?}".into(),
        ]);
    };
    let mut errors = Vec::new();
    for k in obj.keys() {
        if !DESIGN_KEYS.contains(&k.as_str()) {
            errors.push(format!(
                "/{k}: unknown key; a design file has {}",
                DESIGN_KEYS.join(", ")
            ));
        }
    }
    for k in REQUIRED_KEYS {
        if !obj.contains_key(k) {
            errors.push(format!(
                "/{k}: required{}",
                match k {
                    "use" => ": the cabin's use, passenger, crew_accommodation or work_space",
                    "cabin" => ": the cabin JSON of the API, inline",
                    _ => ": the vessel JSON of the API, inline",
                }
            ));
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let input: Map<String, Value> = DESIGN_KEYS
        .iter()
        .filter_map(|k| obj.get(*k).map(|v| (k.to_string(), v.clone())))
        .collect();
    Ok(Value::Object(input))
}

fn field_error_lines(e: &analysis::InputError) -> Vec<String> {
    e.errors
        .iter()
        .map(|f| {
            let p = if f.pointer.is_empty() {
                "/"
            } else {
                &f.pointer
            };
            format!("{p}: {}", f.detail)
        })
        .collect()
}

fn run_offline(input: &Value) -> Result<Value, Failure> {
    let has_ids = input["vessel"]["spectrum_ids"]
        .as_array()
        .is_some_and(|a| !a.is_empty());
    if has_ids && input.get("spectra").is_none() {
        return Err(Failure::invalid(vec![
            "/vessel/spectrum_ids: stored spectra are read from the service: run with --server URL, or give the spectra inline as `spectra` in the design file".into(),
        ]));
    }
    match analysis::run(analysis::Kind::ApprovalCheck, input, &analysis::NoControl) {
        Ok(report) => Ok(serde_json::to_value(report).expect("a report always serialises")),
        Err(analysis::AnalysisError::Invalid(e)) => Err(Failure::invalid(field_error_lines(&e))),
        Err(analysis::AnalysisError::Cancelled) => Err(Failure::failed("analysis cancelled")),
    }
}

/// The lines of a problem+json answer: each `errors[]` entry, else its `detail`.
fn problem_lines(status: u16, body: &Value) -> Vec<String> {
    let mut lines: Vec<String> = body["errors"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|e| {
                    let p = e["pointer"]
                        .as_str()
                        .filter(|p| !p.is_empty())
                        .unwrap_or("/");
                    format!("{p}: {}", e["detail"].as_str().unwrap_or("(no detail)"))
                })
                .collect()
        })
        .unwrap_or_default();
    if lines.is_empty() {
        lines.push(format!(
            "server answered {status}: {}",
            body["detail"]
                .as_str()
                .or(body["title"].as_str())
                .map(str::to_string)
                .unwrap_or_else(|| body.to_string())
        ));
    }
    lines
}

fn run_on_server(
    url: &str,
    api_key: Option<&str>,
    input: &Value,
    timeout: Duration,
) -> Result<Value, Failure> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| Failure::failed(format!("cannot start the runtime: {e}")))?;
    rt.block_on(server_check(
        url.trim_end_matches('/'),
        api_key,
        input,
        timeout,
    ))
}

/// GET or POST, answering `(status, body JSON)`; a 4xx is invalid input (exit 2), a network
/// error or a 5xx a failure (exit 1).
async fn call(req: reqwest::RequestBuilder, what: &str) -> Result<Value, Failure> {
    let res = req
        .send()
        .await
        .map_err(|e| Failure::failed(format!("{what}: {e}")))?;
    let status = res.status();
    let text = res
        .text()
        .await
        .map_err(|e| Failure::failed(format!("{what}: reading the answer: {e}")))?;
    let body: Value = serde_json::from_str(&text).unwrap_or(Value::String(text));
    if status.is_client_error() {
        return Err(Failure::invalid(problem_lines(status.as_u16(), &body)));
    }
    if !status.is_success() {
        let mut f = Failure::failed(format!("{what}: server answered {status}"));
        f.lines.extend(problem_lines(status.as_u16(), &body));
        return Err(f);
    }
    Ok(body)
}

async fn server_check(
    base: &str,
    api_key: Option<&str>,
    input: &Value,
    timeout: Duration,
) -> Result<Value, Failure> {
    let mut headers = reqwest::header::HeaderMap::new();
    if let Some(key) = api_key {
        let mut v = reqwest::header::HeaderValue::from_str(&format!("Bearer {}", key.trim()))
            .map_err(|_| Failure::invalid(vec!["--api-key: not a valid header value".into()]))?;
        v.set_sensitive(true);
        headers.insert(reqwest::header::AUTHORIZATION, v);
    }
    let client = reqwest::Client::builder()
        .default_headers(headers)
        .timeout(Duration::from_secs(30))
        .build()
        .map_err(|e| Failure::failed(format!("cannot build the HTTP client: {e}")))?;
    let job = call(
        client
            .post(format!("{base}/api/v1/jobs"))
            .json(&json!({"kind": "approval_check", "input": input})),
        "POST /api/v1/jobs",
    )
    .await?;
    let Some(id) = job["id"].as_str().map(str::to_string) else {
        return Err(Failure::failed(format!(
            "POST /api/v1/jobs: the answer has no job id: {job}"
        )));
    };
    let start = Instant::now();
    let mut wait = Duration::from_millis(100);
    let mut job = job;
    loop {
        match job["status"].as_str() {
            Some("succeeded") => break,
            Some(s @ ("failed" | "cancelled")) => {
                return Err(Failure::failed(format!(
                    "job {id} {s}: {}",
                    job["error"].as_str().unwrap_or("(no reason given)")
                )))
            }
            _ => {}
        }
        if start.elapsed() >= timeout {
            return Err(Failure::failed(format!(
                "job {id} not finished after {:.0} s (status {}); raise --timeout or follow GET {base}/api/v1/jobs/{id}",
                timeout.as_secs_f64(),
                job["status"]
            )));
        }
        tokio::time::sleep(wait.min(timeout.saturating_sub(start.elapsed()))).await;
        wait = (wait * 2).min(Duration::from_secs(2));
        job = call(
            client.get(format!("{base}/api/v1/jobs/{id}")),
            "GET /api/v1/jobs/{id}",
        )
        .await?;
    }
    call(
        client.get(format!("{base}/api/v1/jobs/{id}/report")),
        "GET /api/v1/jobs/{id}/report",
    )
    .await
}

/// The output for a report and the exit code of its verdict.
pub fn render(report: &Value, format: Format) -> Result<(String, u8), Failure> {
    let result = &report["result"];
    let code = match result["verdict"].as_str() {
        Some("pass") => EXIT_OK,
        Some("fail") => EXIT_FAILURE,
        _ => {
            return Err(Failure::failed(format!(
                "the report has no verdict (kind {}): {}",
                report["kind"], result["verdict"]
            )))
        }
    };
    if format == Format::Json {
        let text = serde_json::to_string_pretty(report).expect("JSON serialises");
        return Ok((format!("{text}\n"), code));
    }
    let mut s = String::new();
    let findings = result["findings"].as_array().cloned().unwrap_or_default();
    let count = |sev: &str| findings.iter().filter(|f| f["severity"] == sev).count();
    s.push_str(&format!(
        "verdict: {} ({} errors, {} warnings, {} notes)\n",
        if code == EXIT_OK { "PASS" } else { "FAIL" },
        count("error"),
        count("warning"),
        count("info")
    ));
    for f in &findings {
        s.push_str(&format!(
            "{} {}: {}\n",
            f["severity"].as_str().unwrap_or("info").to_uppercase(),
            f["rule"].as_str().unwrap_or("?"),
            f["message"].as_str().unwrap_or("")
        ));
    }
    s.push_str(&format!("rules: {}\n", result["rules"]));
    Ok((s, code))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_input_passes_the_keys_on_and_names_what_is_missing() {
        let d = json!({"cabin": {"a": 1}, "vessel": {}, "use": "passenger", "rules": {"x": 1}});
        assert_eq!(design_input(&d).unwrap(), d);
        let e = design_input(&json!({"cabin": {}, "vessel": {}, "usage": 1})).unwrap_err();
        assert!(
            e.iter().any(|l| l.starts_with("/usage: unknown key")),
            "{e:?}"
        );
        assert!(e.iter().any(|l| l.starts_with("/use: required")), "{e:?}");
        assert!(design_input(&json!([1])).is_err());
    }

    #[test]
    fn text_lists_verdict_findings_and_rules() {
        let report = json!({"kind": "approval_check", "result": {
            "verdict": "fail",
            "findings": [
                {"rule": "resonance_margin", "severity": "error", "message": "surge 4.44 Hz"},
                {"rule": "isolation", "severity": "warning", "message": "T = 0.7"}
            ],
            "rules": {"resonance_margin": {"margin_percent": 20.0}}
        }});
        let (text, code) = render(&report, Format::Text).unwrap();
        assert_eq!(code, EXIT_FAILURE);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "verdict: FAIL (1 errors, 1 warnings, 0 notes)");
        assert_eq!(lines[1], "ERROR resonance_margin: surge 4.44 Hz");
        assert_eq!(lines[2], "WARNING isolation: T = 0.7");
        assert!(lines[3].starts_with("rules: {"));
        let (json_text, code) = render(&report, Format::Json).unwrap();
        assert_eq!(code, EXIT_FAILURE);
        assert_eq!(serde_json::from_str::<Value>(&json_text).unwrap(), report);
        let pass = json!({"result": {"verdict": "pass", "findings": [], "rules": {}}});
        assert_eq!(render(&pass, Format::Text).unwrap().1, EXIT_OK);
        assert_eq!(
            render(&json!({"result": {}}), Format::Text)
                .unwrap_err()
                .code,
            1
        );
    }

    #[test]
    fn problem_lines_prefer_the_field_errors() {
        let p = json!({"detail": "invalid input", "errors": [{"pointer": "/input/use", "detail": "unknown variant"}]});
        assert_eq!(problem_lines(422, &p), vec!["/input/use: unknown variant"]);
        let p = json!({"title": "Not Found", "detail": "no such cabin"});
        assert_eq!(
            problem_lines(404, &p),
            vec!["server answered 404: no such cabin"]
        );
    }
}
