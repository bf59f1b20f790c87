//! The `approval_check` section of the printable page.

use std::fmt::Write;

use serde_json::Value;

use super::response::response;
use super::{figure, table, Section};
use crate::fmt::{esc, opt, sig};
use crate::plots::{self, colour, Axis, Chart, Line, Stroke};
use analysis::kinds::approval_check::ApprovalCheckResult;

impl Section for ApprovalCheckResult {
    fn section(&self, out: &mut String) {
        approval(out, self)
    }
}

/// The whole section: verdict, the tables, the frequency map, the rules and the response.
fn approval(out: &mut String, r: &ApprovalCheckResult) {
    verdict(out, r);
    findings_table(out, r);
    natural_frequencies_table(out, r);
    bands_table(out, r);
    robustness_line(out, r);
    frequency_map(out, r);
    rules_table(out, r);
    out.push_str("<h3>Response the comfort rule read</h3>");
    response(out, &r.response);
}

/// The verdict badge and the use with its ISO 6954 guideline.
fn verdict(out: &mut String, r: &ApprovalCheckResult) {
    let verdict = serde_json::to_value(r.verdict)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let use_ = serde_json::to_value(r.use_)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let _ = write!(
        out,
        r#"<p><span class="verdict {v}">Verdict: {V}</span></p><p>Use: {u}; ISO 6954 guideline {lo}/{hi} mm/s.</p>"#,
        v = esc(&verdict),
        V = esc(&verdict.to_uppercase()),
        u = esc(&use_),
        lo = sig(r.comfort_guideline_mm_per_s[0], 2),
        hi = sig(r.comfort_guideline_mm_per_s[1], 2),
    );
}

/// The table of findings, one row per rule hit.
fn findings_table(out: &mut String, r: &ApprovalCheckResult) {
    let rows: Vec<Vec<String>> = r
        .findings
        .iter()
        .map(|f| {
            let sev = serde_json::to_value(f.severity)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            vec![
                format!(r#"<span class="sev-{s}">{s}</span>"#, s = esc(&sev)),
                esc(&f.rule).to_string(),
                f.mode.map_or("—".into(), |m| m.to_string()),
                opt(f.frequency_hz, 4),
                f.band.as_ref().map_or("—".into(), |b| {
                    format!(
                        "{} {}–{}",
                        esc(&b.source),
                        sig(b.min_hz, 4),
                        sig(b.max_hz, 4)
                    )
                }),
                opt(f.margin_percent, 3),
                opt(f.value, 4),
                opt(f.limit, 4),
                esc(&f.message).to_string(),
            ]
        })
        .collect();
    table(
        out,
        "Findings",
        &[
            "Severity",
            "Rule",
            "Mode",
            "f [Hz]",
            "Band [Hz]",
            "Margin [%]",
            "Value",
            "Limit",
            "Message",
        ],
        &rows,
        &[0, 1, 4, 8],
    );
}

/// The natural frequencies with their range over the robustness samples.
fn natural_frequencies_table(out: &mut String, r: &ApprovalCheckResult) {
    let rows: Vec<Vec<String>> = r
        .natural_frequencies_hz
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let range = r
                .robustness
                .as_ref()
                .and_then(|rb| rb.frequency_range_hz.get(i))
                .map_or("—".into(), |x| {
                    format!("{}–{}", sig(x[0], 4), sig(x[1], 4))
                });
            vec![
                (i + 1).to_string(),
                sig(*f, 4),
                esc(r.mode_dofs.get(i).map_or("", String::as_str)).to_string(),
                range,
            ]
        })
        .collect();
    table(
        out,
        "Natural frequencies",
        &[
            "Mode",
            "f [Hz]",
            "Dominant",
            "Range over the robustness samples [Hz]",
        ],
        &rows,
        &[2],
    );
}

/// Every band checked: which rules judged it, the nearest mode, the transmissibility, the
/// outcome (so a band between "resonance" and "isolation" is visibly judged).
fn bands_table(out: &mut String, r: &ApprovalCheckResult) {
    let rows: Vec<Vec<String>> = r
        .bands
        .iter()
        .zip(&r.band_checks)
        .map(|(b, c)| {
            let origin = serde_json::to_value(b.origin)
                .ok()
                .and_then(|v| v.get("type").and_then(Value::as_str).map(str::to_string))
                .unwrap_or_default();
            vec![
                esc(&b.source).to_string(),
                esc(&origin).to_string(),
                sig(b.min_hz, 4),
                sig(b.max_hz, 4),
                if c.level_known {
                    "yes".into()
                } else {
                    "no".into()
                },
                esc(&c.rules.join(", ")).to_string(),
                match (c.nearest_mode, c.margin_percent) {
                    (Some(m), Some(p)) => format!("{m}: {}", sig(p, 4)),
                    _ => "–".into(),
                },
                c.transmissibility_max.map_or("–".into(), |t| sig(t, 4)),
                match c.severity {
                    Some(analysis::kinds::approval_check::Severity::Error) => "error".into(),
                    Some(analysis::kinds::approval_check::Severity::Warning) => "warning".into(),
                    _ => "pass".into(),
                },
            ]
        })
        .collect();
    table(
        out,
        "Excitation bands checked",
        &[
            "Source",
            "Origin",
            "From [Hz]",
            "To [Hz]",
            "Level known",
            "Judged by",
            "Nearest mode: margin [%]",
            "Transmissibility (max)",
            "Outcome",
        ],
        &rows,
        &[0, 1, 5, 8],
    );
}

/// The robustness study's pass fraction with its interval, the rules that failed, the first
/// failure (nothing without robustness).
fn robustness_line(out: &mut String, r: &ApprovalCheckResult) {
    if let Some(rb) = &r.robustness {
        let [lo, hi] = rb.pass_fraction_ci95;
        let by_rule: Vec<String> = rb
            .failures_by_rule
            .iter()
            .filter(|f| f.samples > 0)
            .map(|f| format!("{} {}", esc(&f.rule), f.samples))
            .collect();
        let _ = write!(
            out,
            "<p>Robustness: {} of {} samples fail; pass fraction {} % (95 % Wilson interval {}–{} %){}{}.</p>",
            rb.failed_samples,
            rb.samples,
            sig(100.0 * rb.pass_fraction, 4),
            sig(100.0 * lo, 4),
            sig(100.0 * hi, 4),
            if by_rule.is_empty() {
                String::new()
            } else {
                format!("; failures by rule: {}", by_rule.join(", "))
            },
            rb.first_failure
                .as_ref()
                .map_or(String::new(), |(rule, n)| format!(
                    " (first: sample {n}, rule {})",
                    esc(rule)
                ))
        );
    }
}

/// Frequency map figure: the bands shaded, each mode at its frequency (dot) with its range
/// over the robustness samples (line).
fn frequency_map(out: &mut String, r: &ApprovalCheckResult) {
    let mut c = Chart::new(
        "Natural frequencies against the excitation bands",
        Axis::log("frequency [Hz]"),
        Axis::lin("mode"),
    );
    c.bands = r.bands.iter().map(|b| (b.min_hz, b.max_hz)).collect();
    c.lines.push(Line {
        name: "natural frequency".into(),
        colour: colour(0),
        stroke: Stroke::Dots,
        points: r
            .natural_frequencies_hz
            .iter()
            .enumerate()
            .map(|(i, f)| Some((*f, (i + 1) as f64)))
            .collect(),
    });
    if let Some(rb) = &r.robustness {
        let mut pts = Vec::new();
        for (i, x) in rb.frequency_range_hz.iter().enumerate() {
            let y = (i + 1) as f64;
            pts.extend([Some((x[0], y)), Some((x[1], y)), None]);
        }
        c.lines.push(Line {
            name: "range over samples".into(),
            colour: colour(3),
            stroke: Stroke::Solid,
            points: pts,
        });
    }
    figure(
        out,
        plots::line_chart(&c),
        "Excitation bands (shaded) and the natural frequencies; the resonance rule wants every mode clear of every band by the margin.",
    );
}

/// The rules the check used, as their JSON names and values.
fn rules_table(out: &mut String, r: &ApprovalCheckResult) {
    let rules = serde_json::to_value(&r.rules).unwrap_or(Value::Null);
    if let Some(o) = rules.as_object() {
        let rows: Vec<Vec<String>> = o
            .iter()
            .map(|(k, v)| {
                vec![
                    format!("<code>{}</code>", esc(k)),
                    match v {
                        Value::Number(n) => n.as_f64().map_or(n.to_string(), |x| sig(x, 4)),
                        Value::String(s) => esc(s).to_string(),
                        other => esc(&other.to_string()).to_string(),
                    },
                ]
            })
            .collect();
        table(out, "Rules used", &["Rule", "Value"], &rows, &[0, 1]);
    }
}
