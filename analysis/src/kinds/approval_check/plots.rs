//! The plots of `approval_check`: the spectrum overview with the natural frequencies, and
//! the Campbell-style diagram.

use serde_json::{json, Value};

use super::{ApprovalCheckInput, ApprovalCheckResult};
use crate::kinds::response::band_label;
use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};

/// The vessel's spectrum overview (thesis Fig. 3-13, `crate::excitation`) with the cabin's
/// natural frequencies drawn on it: red where a mode has a resonance finding, black where it
/// is clear.
pub(super) fn overview_with_findings(
    i: &ApprovalCheckInput,
    r: &ApprovalCheckResult,
) -> Option<Plot> {
    let v = i.excitation.vessel.as_ref()?;
    let mut plot = crate::excitation::excitation(v, &[], r.rules.resonance_margin).plot;
    let flagged: Vec<usize> = r
        .findings
        .iter()
        .filter(|f| f.rule == "resonance_margin")
        .filter_map(|f| f.mode)
        .collect();
    let rows = |bad: bool| -> Vec<Value> {
        r.natural_frequencies_hz
            .iter()
            .zip(&r.mode_dofs)
            .enumerate()
            .filter(|(k, _)| flagged.contains(&(k + 1)) == bad)
            .map(|(k, (f, d))| json!({"f_hz": f, "mode": format!("mode {} {d} {f:.2} Hz", k + 1)}))
            .collect()
    };
    let layer = |values: Vec<Value>, colour: &str| {
        json!({"data": {"values": values},
               "mark": {"type": "rule", "color": colour, "strokeWidth": 2, "strokeDash": [4, 2], "tooltip": true},
               "encoding": {"x": {"field": "f_hz", "type": "quantitative", "scale": {"type": "log"}},
                            "y": {"datum": 0}, "y2": {"datum": 1.05},
                            "tooltip": [{"field": "mode"}]}})
    };
    if let Some(l) = plot.spec["layer"].as_array_mut() {
        l.push(layer(rows(true), "#d62728"));
        l.push(layer(rows(false), "black"));
    }
    plot.name = "excitation_overview_with_modes".into();
    plot.title = format!(
        "{} — natural frequencies (red: resonance finding)",
        plot.title
    );
    plot.spec["title"] = json!(plot.title);
    Some(plot)
}

/// Natural frequencies against the excitation bands over the cutter's speed range
/// (Campbell-style): each band as a line `f = order × rpm / 60` over its rpm range, the modes
/// as horizontal rules with their ±margin, log frequency.
pub(super) fn campbell(_i: &ApprovalCheckInput, r: &ApprovalCheckResult) -> Plot {
    let mut lines = Vec::new();
    for b in &r.bands {
        let (Some(lo), Some(hi)) = (b.rpm_min, b.rpm_max) else {
            continue;
        };
        let label = band_label(b);
        lines.push(json!({"rpm": lo, "f": b.min_hz, "band": label}));
        lines.push(json!({"rpm": hi, "f": b.max_hz, "band": label}));
    }
    let modes: Vec<Value> = r.natural_frequencies_hz.iter().zip(&r.mode_dofs).enumerate().map(|(k, (f, d))| json!({
        "f": f, "lo": f / (1.0 + r.rules.resonance_margin), "hi": f / (1.0 - r.rules.resonance_margin).max(1e-9), "mode": format!("mode {} {d}", k + 1)})).collect();
    // Legend in the bands' order; axes on the data's domain (the modes' margins included).
    let mut labels: Vec<String> = Vec::new();
    for l in &lines {
        let b = l["band"].as_str().unwrap_or_default().to_string();
        if !labels.contains(&b) {
            labels.push(b);
        }
    }
    let y = data_domain(
        modes
            .iter()
            .flat_map(|m| [m["lo"].as_f64(), m["hi"].as_f64(), m["f"].as_f64()])
            .chain(lines.iter().map(|l| l["f"].as_f64()))
            .flatten(),
        Scale::Log,
    );
    let x = data_domain(
        lines.iter().filter_map(|l| l["rpm"].as_f64()),
        Scale::Linear,
    );
    let y_scale = axis_scale(Scale::Log, y);
    Plot {
        name: "campbell".into(),
        title: "Natural frequencies against the excitation bands".into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": "Natural frequencies against the excitation bands",
            "width": 640, "height": 400,
            "layer": [
                {"data": {"values": modes}, "mark": {"type": "rect", "opacity": 0.15, "color": "red", "clip": true},
                 "encoding": {"y": {"field": "lo", "type": "quantitative", "scale": y_scale}, "y2": {"field": "hi"}}},
                {"data": {"values": modes}, "mark": {"type": "rule", "color": "red", "clip": true},
                 "encoding": {"y": {"field": "f", "type": "quantitative", "scale": y_scale}, "tooltip": [{"field": "mode"}, {"field": "f", "format": ".2f"}]}},
                {"data": {"values": lines}, "mark": {"type": "line", "point": true, "tooltip": true},
                 "encoding": {"x": {"field": "rpm", "type": "quantitative", "title": "shaft speed [rpm]", "scale": axis_scale(Scale::Linear, x)},
                              "y": {"field": "f", "type": "quantitative", "title": "frequency [Hz]", "scale": y_scale},
                              "color": ordered_color("band", &labels, None)}}
            ]
        }),
    }
}
