//! The printable report of every kind, from reports computed here: the stored JSON reads
//! back into the typed result unchanged, the page carries the table values, draws its plots
//! as inline SVG, names no URL and runs no script, and escapes user strings.

use analysis::{Kind, NoControl, Report};
use serde_json::{json, Value};

fn cabin(name: &str) -> Value {
    let mount = |n: &str, x: f64, y: f64| json!({"name": n, "position_m": [x, y, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05});
    json!({"name": name, "mass_kg": 3000.0, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("fl", 1.2, 1.0), mount("fr", 1.2, -1.0), mount("al", -1.2, 1.0), mount("ar", -1.2, -1.0)],
        "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]})
}

fn design() -> Value {
    serde_json::from_str(include_str!(
        "../../../examples/shanti-sagar-xvi/design-rubber.json"
    ))
    .unwrap()
}

/// One input per kind (and both shapes of the kinds that have two), small enough for a
/// debug test run.
fn inputs() -> Vec<(Kind, Value)> {
    let d = design();
    let mut approval = d.clone();
    approval["rules"] = json!({"robustness_samples": 20});
    // Every kind of the registry from its example, then the shapes the examples do not show.
    let mut all: Vec<(Kind, Value)> = Kind::ALL.into_iter().map(|k| (k, example(k))).collect();
    all.extend([
        (Kind::Modal, json!({"cabin": cabin("modal cabin")})),
        (
            Kind::Transmissibility,
            json!({"cabin": cabin("t cabin"), "frequencies_hz": {"start": 0.5, "stop": 50.0, "points": 60, "spacing": "log"}}),
        ),
        (
            Kind::NsmSizing,
            serde_json::from_str(include_str!(
                "../../../examples/shanti-sagar-xvi/nsm-sizing.json"
            ))
            .unwrap(),
        ),
        (
            Kind::NonlinearTransmissibility,
            json!({"isolator": {"mass_kg": 1000.0, "main_stiffness_n_per_m": 78956.8, "secondary_stiffness_n_per_m": 59217.6,
                    "bar_length_m": 0.3, "preload_compression_m": 0.1, "damping_ratio": 0.03},
                   "base_amplitudes_m": [0.01], "frequencies_hz": {"start": 0.3, "stop": 3.0, "points": 12, "spacing": "log"},
                   "sweep": "both", "method": "time_domain"}),
        ),
        (
            Kind::Response,
            json!({"cabin": d["cabin"], "vessel": d["vessel"]}),
        ),
        (Kind::ApprovalCheck, approval),
    ]);
    all
}

/// `examples/<kind>.json`.
fn example(kind: Kind) -> Value {
    let path = format!(
        "{}/../examples/{}.json",
        env!("CARGO_MANIFEST_DIR"),
        kind.as_str()
    );
    serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn page(input: &Value, r: &Report) -> String {
    let meta = render::JobMeta {
        job_id: "job-1".into(),
        ..Default::default()
    };
    render::report_html(&meta, input, r)
}

/// Every `<…>` tag of the page, to check attributes without tripping over plain text.
fn tags(html: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find('<') {
        let j = rest[i..].find('>').map_or(rest.len(), |j| i + j + 1);
        out.push(&rest[i..j]);
        rest = &rest[j..];
    }
    out
}

#[test]
fn every_kind_reads_back_typed_and_renders_a_self_contained_page() {
    for (kind, input) in inputs() {
        let report =
            analysis::run(kind, &input, &NoControl).unwrap_or_else(|e| panic!("{kind:?}: {e:?}"));
        let stored = serde_json::to_value(&report).unwrap();
        let back = render::report_from_json(&stored).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        // The server's path, from the text, reads the same report.
        let text = serde_json::to_string(&report).unwrap();
        let from_text = render::report_from_str(&text).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        assert_eq!(from_text, back, "{kind:?}");
        // The typed result serialises to exactly the stored JSON again: nothing was lost
        // or misread on the way back.
        assert_eq!(back.result.to_value(), stored["result"], "{kind:?}");
        assert_eq!(back.input_hash, report.input_hash);
        assert_eq!(back.warnings, report.warnings);

        let html = page(&input, &back);
        assert!(html.starts_with("<!DOCTYPE html>"), "{kind:?}");
        assert!(html.contains("<svg"), "{kind:?}: no inline SVG");
        assert!(html.contains(&report.input_hash), "{kind:?}");
        assert!(html.contains("@page") && html.contains("break-before: page"));
        for t in tags(&html) {
            let lower = t.to_ascii_lowercase();
            assert!(!lower.starts_with("<script"), "{kind:?}: {t}");
            assert!(
                !lower.contains("http:") && !lower.contains("https:") && !lower.contains("url("),
                "{kind:?}: external reference in {t}"
            );
            assert!(
                !lower.starts_with("<img") && !lower.starts_with("<link"),
                "{kind:?}: {t}"
            );
        }
        assert!(!html.contains("NaN"), "{kind:?}");
    }
}

#[test]
fn the_modal_table_prints_the_frequencies_of_the_report() {
    let input = json!({"cabin": cabin("c")});
    let report = analysis::run(Kind::Modal, &input, &NoControl).unwrap();
    let html = page(&input, &report);
    let v = serde_json::to_value(&report).unwrap();
    for m in v["result"]["modes"].as_array().unwrap() {
        let f = m["frequency_hz"].as_f64().unwrap();
        // Four significant digits, as the table prints them (e.g. 2.904).
        let printed = render::fmt::sig(f, 4);
        assert!(
            html.contains(&format!("<td>{printed}</td>")),
            "{printed} Hz not in the mode table"
        );
    }
    // One mode-shape figure per mode, each with a displaced and an undisplaced outline.
    assert_eq!(html.matches(r#"class="displaced""#).count(), 12);
    assert_eq!(html.matches(r#"class="undisplaced""#).count(), 12);
}

#[test]
fn user_strings_are_escaped() {
    let mut c = cabin("<script>alert('cabin')</script>");
    c["mounts"][0]["name"] = json!("<img src=x onerror=alert(1)>");
    c["points"][0]["name"] = json!("chair & \"desk\"");
    let input = json!({"cabin": c, "frequencies_hz": [1.0, 2.0, 5.0]});
    let report = analysis::run(Kind::Transmissibility, &input, &NoControl).unwrap();
    let html = page(&input, &report);
    assert!(!html.contains("<script"), "unescaped cabin name");
    assert!(!html.contains("<img"), "unescaped mount name");
    assert!(html.contains("&lt;script&gt;alert(&#39;cabin&#39;)&lt;/script&gt;"));
    assert!(html.contains("&lt;img src=x onerror=alert(1)&gt;"));
    assert!(html.contains("chair &amp; &quot;desk&quot;"));
}
