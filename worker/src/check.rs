//! `deckvib-worker check <design.json>`: the design-approval check for pipelines.
//!
//! A design file is exactly the input of an `approval_check` job (the kind's request,
//! `analysis::kinds::approval_check::ApprovalCheckRequest`): the cabin and vessel JSON of the
//! API inline, `use`, and any of the kind's other fields (`rules`, `spectra`,
//! `cabin_origin_m`, `frequencies_hz`). There is no list of keys here: offline, the file goes
//! to [`analysis::run`], which reads and checks it with the kind's own parser
//! (`analysis::kinds::parse_input`, the parser [`analysis::validate`] runs when the service
//! accepts a job and the worker runs when it computes one), so the fields accepted, and the
//! message for a missing, unknown or wrong one, are the kind's. With `--server URL` the file
//! is posted unchanged as the job's input and the service resolves and parses it the same
//! way; stored things given by id (`cabin_id`, `vessel_id`, `spectrum_ids`, a vessel's
//! `spectrum_ids`) are read from the service, so offline they are refused with a pointer to
//! `--server` (a vessel's `spectrum_ids` are accepted offline when its spectra are inline in
//! `spectra`). A file that runs as a job runs here, and one that runs here runs as a job.
//!
//! Exit codes: 0 the verdict is pass, 1 it is fail (or the check could not be completed:
//! server unreachable, job failed, timeout), 2 the input is invalid. A failing check is a
//! normal report, printed like a passing one.

use std::time::{Duration, Instant};

use analysis::{Kind, Reference};
use serde_json::{json, Value};

use crate::analyze::{EXIT_FAILURE, EXIT_INVALID_INPUT, EXIT_OK};

/// The analysis kind a design file is the input of.
pub const KIND: Kind = Kind::ApprovalCheck;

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
    match &opts.server {
        None => run_offline(&design),
        // The file as it is: the service resolves what it names by id and parses the rest
        // with the kind's parser, as for any job.
        Some(url) => run_on_server(url, opts.api_key.as_deref(), &design, opts.timeout),
    }
}

/// What a design file names by id that only the service can read (the stored things the
/// kind may reference, [`Kind::references`]): one `pointer: message` line each, empty when
/// the file can run offline. Everything else is the kind parser's to judge.
pub fn offline_references(design: &Value) -> Vec<String> {
    let Some(obj) = design.as_object() else {
        return Vec::new();
    };
    let server = "is read from the service: run with --server URL";
    let by_id = |name: &str| {
        [format!("{name}_id"), format!("{name}_revision")]
            .into_iter()
            .find(|k| obj.contains_key(k))
            .map(|k| {
                format!("/{k}: a stored {name} {server}, or give the {name} inline as `{name}` in the design file")
            })
    };
    let spectra = |pointer: &str| {
        format!("{pointer}: stored spectra are read from the service: run with --server URL, or give the spectra inline as `spectra` in the design file")
    };
    let mut lines = Vec::new();
    for r in KIND.references() {
        match r {
            Reference::Cabin => lines.extend(by_id("cabin")),
            Reference::Vessel => lines.extend(by_id("vessel")),
            Reference::Spectra => {
                if obj.contains_key("spectrum_ids") {
                    lines.push(spectra("/spectrum_ids"));
                }
                let vessel_ids = obj
                    .get("vessel")
                    .and_then(|v| v.get("spectrum_ids"))
                    .and_then(Value::as_array)
                    .is_some_and(|a| !a.is_empty());
                if vessel_ids && !obj.contains_key("spectra") {
                    lines.push(spectra("/vessel/spectrum_ids"));
                }
            }
        }
    }
    lines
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

/// Runs the design file as the kind's input: [`analysis::run`] reads it into the kind's
/// request and parses it (the job path's parser), then computes. Invalid input is the
/// kind's field errors, `pointer: message` (pointers relative to the design file).
pub fn run_offline(design: &Value) -> Result<Value, Failure> {
    let refs = offline_references(design);
    if !refs.is_empty() {
        return Err(Failure::invalid(refs));
    }
    match analysis::run(KIND, design, &analysis::NoControl) {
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
            .json(&json!({"kind": KIND.as_str(), "input": input})),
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
    fn offline_only_what_the_service_resolves_is_refused_here() {
        let d = json!({"cabin": {}, "vessel": {}, "use": "passenger", "usage": 1});
        assert!(
            offline_references(&d).is_empty(),
            "the kind judges the rest"
        );
        assert!(offline_references(&json!([1])).is_empty());
        let d = json!({"cabin_id": "x", "cabin_revision": 2, "vessel_revision": 1,
                       "spectrum_ids": ["y"], "vessel": {"spectrum_ids": ["z"]}});
        let lines = offline_references(&d);
        let pointers: Vec<&str> = lines.iter().map(|l| l.split(':').next().unwrap()).collect();
        assert_eq!(
            pointers,
            [
                "/cabin_id",
                "/vessel_revision",
                "/spectrum_ids",
                "/vessel/spectrum_ids"
            ]
        );
        assert!(
            lines.iter().all(|l| l.contains("--server URL")),
            "{lines:?}"
        );
        // A vessel's spectra given inline run offline.
        let d = json!({"vessel": {"spectrum_ids": ["z"]}, "spectra": []});
        assert!(offline_references(&d).is_empty());
    }

    #[test]
    fn offline_input_errors_are_the_kinds() {
        let e = run_offline(&json!({"cabin": {}, "vessel": {}, "use": "passenger", "usage": 1}))
            .unwrap_err();
        assert_eq!(e.code, EXIT_INVALID_INPUT);
        assert_eq!(e.lines.len(), 1, "{e:?}");
        assert!(
            e.lines[0].starts_with("/usage: unknown field `usage`, expected one of"),
            "{e:?}"
        );
        let e = run_offline(&json!({"cabin": {}, "vessel": {}})).unwrap_err();
        assert_eq!(e.code, EXIT_INVALID_INPUT);
        assert_eq!(e.lines, ["/use: missing field `use`"]);
        let e = run_offline(&json!([1])).unwrap_err();
        assert_eq!(e.code, EXIT_INVALID_INPUT);
        assert!(e.lines[0].starts_with("/: "), "{e:?}");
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
