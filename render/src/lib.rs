//! deckvib's printable report: one self-contained HTML page per finished job, for a design
//! file. Inputs with their ids, revisions and input hash; a drawing of the cabin (plan and
//! side view, each mode shape); the kind's tables, verdict and warnings; plots as inline
//! SVG drawn by plotters from the typed result. No script, no external resource: the page
//! opens with no network and prints on A4 (a print stylesheet, a page break per section).
//!
//! Pure: no I/O, no async. The server reads the report and the job's input from the store
//! and calls [`report_from_json`] and [`report_html`].

use std::fmt::Write;

use analysis::cabin::CabinSpec;
use analysis::Report;
use serde_json::Value;

pub mod drawing;
pub mod fmt;
pub mod plots;
mod sections;

use fmt::esc;

/// What the page says about the job beside the report (from the job record).
#[derive(Debug, Clone, Default)]
pub struct JobMeta {
    pub job_id: String,
    /// The stored cabin the input referred to and the revision used (none: inline cabin).
    pub cabin_id: Option<String>,
    pub cabin_revision: Option<i64>,
    /// Set when the report was reused from an earlier job with the same input hash.
    pub reused_report_of: Option<String>,
    pub created_at: Option<String>,
    pub finished_at: Option<String>,
}

/// The typed report from its stored JSON (`GET …/report`'s body) as a `Value`, read from the
/// tree (the kind names the result's type, [`analysis::KindResult::deserialize_as`]); the
/// server reads the text instead, [`report_from_str`]. `plots` stay empty.
pub fn report_from_json(v: &Value) -> Result<Report, String> {
    let kind = v["kind"]
        .as_str()
        .ok_or("the report has no kind")
        .and_then(|k| analysis::Kind::parse(k).map_err(|_| "the report's kind is unknown"))?;
    let result = analysis::KindResult::deserialize_as(kind, &v["result"]).map_err(|e| {
        format!(
            "the stored {} result does not read back: {e}",
            kind.as_str()
        )
    })?;
    let strings = |key: &str| -> Vec<String> {
        v[key]
            .as_array()
            .map(|a| {
                a.iter()
                    .filter_map(|s| s.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default()
    };
    Ok(Report {
        kind,
        input_hash: v["input_hash"].as_str().unwrap_or_default().to_string(),
        summary: v["summary"].as_str().unwrap_or_default().to_string(),
        result,
        plots: Vec::new(),
        warnings: strings("warnings"),
    })
}

/// The typed report from its stored text, as the server has it
/// ([`analysis::Report::from_stored`]: the kind names the result's type; `plots` stay empty,
/// the page draws its own from the numbers).
pub fn report_from_str(s: &str) -> Result<Report, String> {
    Report::from_stored(s)
}

/// The print and screen stylesheet: A4 with 15 mm margins, one section per page, figures
/// and table rows never split, plots scaled to the text width.
const STYLE: &str = r#"
:root { font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; font-size: 10.5pt; color: #111; }
body { max-width: 190mm; margin: 1em auto; padding: 0 1em; }
h1 { font-size: 18pt; margin: 0 0 .3em; } h2 { font-size: 14pt; border-bottom: 1px solid #999; margin-top: 1.2em; }
h3 { font-size: 11.5pt; margin: 1em 0 .3em; }
table { border-collapse: collapse; margin: .4em 0 .8em; font-size: 9pt; }
th, td { border: 1px solid #bbb; padding: 2px 5px; text-align: right; vertical-align: top; }
th { background: #eee; } td.text, th.text { text-align: left; } td.text:last-child { min-width: 55mm; }
table.meta td, table.meta th { text-align: left; } code, .hash { font-family: "DejaVu Sans Mono", monospace; font-size: 8.5pt; word-break: break-all; }
caption { caption-side: top; text-align: left; font-weight: bold; padding: 2px 0; }
figure { margin: .5em 0; } figcaption { font-size: 8.5pt; color: #333; }
svg.plot { width: 100%; height: auto; }
.views { display: flex; flex-wrap: wrap; gap: 8px; align-items: flex-start; }
.views svg { max-width: 100%; height: auto; border: 1px solid #ddd; }
.verdict { font-size: 14pt; font-weight: bold; padding: .3em .6em; display: inline-block; border: 2px solid; }
.verdict.pass { color: #1e7b34; } .verdict.fail { color: #b02a1e; }
.sev-error { color: #b02a1e; font-weight: bold; } .sev-warning { color: #9a6000; }
.summary { background: #f5f5f5; padding: .5em .8em; border-left: 4px solid #888; }
pre { white-space: pre-wrap; word-break: break-all; font-size: 7.5pt; background: #fafafa; padding: .5em; border: 1px solid #ddd; }
.no-plot { font-style: italic; color: #666; }
@page { size: A4; margin: 15mm; }
@media print {
  body { max-width: none; margin: 0; padding: 0; }
  section { break-before: page; }
  figure, tr, .verdict { break-inside: avoid; }
  h2, h3 { break-after: avoid; }
  pre { font-size: 6.5pt; }
}
"#;

/// The whole page. `input` is the job's resolved input (its cabin is drawn from it).
pub fn report_html(meta: &JobMeta, input: &Value, report: &Report) -> String {
    let mut out = String::with_capacity(256 * 1024);
    let cabin: Option<CabinSpec> = input
        .get("cabin")
        .and_then(|c| CabinSpec::deserialize(c).ok());
    let cabin_name = cabin
        .as_ref()
        .and_then(|c| c.name.clone())
        .unwrap_or_default();
    let title = if cabin_name.is_empty() {
        format!("deckvib report — {}", report.kind.as_str())
    } else {
        format!("deckvib report — {} — {}", report.kind.as_str(), cabin_name)
    };
    let _ = write!(
        out,
        r#"<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1"><title>{}</title><style>{STYLE}</style></head><body>"#,
        esc(&title)
    );
    let _ = write!(out, "<header><h1>{}</h1>", esc(&title));
    meta_table(&mut out, meta, input, report, cabin.is_some(), &cabin_name);
    summary(&mut out, report);
    input_section(&mut out, cabin.as_ref(), input);
    results_section(&mut out, report);
    warnings_section(&mut out, report);
    appendix(&mut out, input, report);
    out.push_str("</body></html>\n");
    out
}

/// The header's job table: ids, kind, input hash, the cabin, vessel and spectra used, reuse
/// and the times.
fn meta_table(
    out: &mut String,
    meta: &JobMeta,
    input: &Value,
    report: &Report,
    has_cabin: bool,
    cabin_name: &str,
) {
    out.push_str(r#"<table class="meta"><caption>Job</caption>"#);
    let mut row = |k: &str, v: String| {
        let _ = write!(out, r#"<tr><th>{k}</th><td>{v}</td></tr>"#);
    };
    row("Job id", format!("<code>{}</code>", esc(&meta.job_id)));
    row("Kind", esc(report.kind.as_str()).to_string());
    row(
        "Input hash (SHA-256)",
        format!(r#"<span class="hash">{}</span>"#, esc(&report.input_hash)),
    );
    if let Some(v) = cabin_cell(meta, has_cabin, cabin_name) {
        row("Cabin", v);
    }
    if let Some(v) = input.get("vessel") {
        let name = v.get("name").and_then(Value::as_str).unwrap_or("unnamed");
        row("Vessel", format!("{} (resolved into the input)", esc(name)));
    }
    if let Some(s) = input.get("spectra").and_then(Value::as_array) {
        let names: Vec<String> = s
            .iter()
            .map(|x| esc(x.get("name").and_then(Value::as_str).unwrap_or("unnamed")).to_string())
            .collect();
        row("Spectra", names.join(", "));
    }
    if let Some(r) = &meta.reused_report_of {
        row(
            "Report",
            format!("reused from job <code>{}</code> (same input hash)", esc(r)),
        );
    }
    if let Some(t) = &meta.created_at {
        row("Created", esc(t).to_string());
    }
    if let Some(t) = &meta.finished_at {
        row("Finished", esc(t).to_string());
    }
    out.push_str("</table>");
}

/// The job table's cabin cell: stored (id, revision) or inline, with its name; none when
/// the input has no cabin and names no stored one.
fn cabin_cell(meta: &JobMeta, has_cabin: bool, cabin_name: &str) -> Option<String> {
    let name = if cabin_name.is_empty() {
        String::new()
    } else {
        format!(" ({})", esc(cabin_name))
    };
    match (&meta.cabin_id, meta.cabin_revision) {
        (Some(id), rev) => Some(format!(
            "stored cabin <code>{}</code>, revision {}{}",
            esc(id),
            rev.map_or("—".to_string(), |r| r.to_string()),
            name
        )),
        (None, _) if has_cabin => Some(format!("inline in the request{name}")),
        _ => None,
    }
}

/// The report's summary, closing the header.
fn summary(out: &mut String, report: &Report) {
    let _ = write!(
        out,
        r#"<p class="summary">{}</p></header>"#,
        esc(&report.summary)
    );
}

/// 1 Input: the cabin's tables and drawing (with its mode shapes), the scalar parameters.
fn input_section(out: &mut String, cabin: Option<&CabinSpec>, input: &Value) {
    out.push_str(r#"<section id="input"><h2>1 Input</h2>"#);
    match cabin {
        Some(spec) => {
            sections::cabin_tables(out, spec);
            // The mode shapes of the drawing come from the cabin itself (every kind that has
            // a cabin has valid modes: validation rejects mechanisms and instabilities).
            let modes = analysis::cabin::Cabin::from_spec(spec, "/cabin")
                .ok()
                .and_then(|c| analysis::modal::analyse(&c).ok())
                .map(|m| m.modes)
                .unwrap_or_default();
            out.push_str("<h3>Drawing</h3>");
            out.push_str(&drawing::input_drawing_html(spec, &modes));
        }
        None => out.push_str("<p>No cabin in this input.</p>"),
    }
    sections::scalar_parameters(out, input);
    out.push_str("</section>");
}

/// 2 Results: the kind's own section.
fn results_section(out: &mut String, report: &Report) {
    out.push_str(r#"<section id="results"><h2>2 Results</h2>"#);
    sections::results(out, report);
    out.push_str("</section>");
}

/// 3 Warnings, or "None.".
fn warnings_section(out: &mut String, report: &Report) {
    out.push_str(r#"<section id="warnings"><h2>3 Warnings</h2>"#);
    if report.warnings.is_empty() {
        out.push_str("<p>None.</p>");
    } else {
        out.push_str("<ul>");
        for w in &report.warnings {
            let _ = write!(out, "<li>{}</li>", esc(w));
        }
        out.push_str("</ul>");
    }
    out.push_str("</section>");
}

/// Appendix: the input exactly as run, so the page alone reproduces the job.
fn appendix(out: &mut String, input: &Value, report: &Report) {
    let pretty = serde_json::to_string_pretty(input).unwrap_or_default();
    let _ = write!(
        out,
        r#"<section id="input-json"><h2>Appendix: input as run</h2><p>The resolved input of the job (stored specs inlined); its input hash is <span class="hash">{}</span>.</p><pre>{}</pre></section>"#,
        esc(&report.input_hash),
        esc(&pretty)
    );
}

use serde::Deserialize;
