//! The Vega-Lite plots of a `nonlinear_transmissibility` report: the isolator's
//! transmissibility and relative stroke, the cabin's transmissibility per DOF and per named
//! point, and the period-1 line segments they share.

use serde_json::{json, Value};

use super::present::sweep_name;
use super::{CabinResult, IsolatorResult, JumpKind};
use crate::nonlinear::model::PointOutcome;
use crate::nonlinear::time_domain::SweepDirection;
use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};

/// A 640 px wide Vega-Lite plot of `layers`, titled as it is named in the report.
fn layered_plot(name: &str, title: &str, height: u32, layers: Value) -> Plot {
    Plot {
        name: name.into(),
        title: title.into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            "width": 640, "height": height,
            "layer": layers
        }),
    }
}

/// The rows of the isolator's plots: transmissibility (with the linear reference) and stroke
/// of the period-1 points as line segments, every other point, the points past the stroke, and
/// the legends.
struct IsolatorRows {
    labels: Vec<String>,
    curve_labels: Vec<String>,
    tv: Vec<Value>,
    sv: Vec<Value>,
    ex: Vec<Value>,
    other: Vec<Value>,
}

/// Plots: transmissibility (log-log) with the linear reference, and the relative stroke.
/// Period-1 points are lines (one colour per curve, dashed where Floquet marks the branch
/// unstable, split where stability changes); every other point is a marker of its own
/// layer, never on a line; folds and jumps are marked on top (thesis fig. 4-21).
pub(super) fn isolator_plots(r: &IsolatorResult) -> Vec<Plot> {
    let IsolatorRows {
        labels,
        curve_labels,
        tv,
        sv,
        ex,
        other,
    } = isolator_rows(r);
    let (folds, jumps) = isolator_fold_rows(r);
    let t_plot = isolator_transmissibility_plot(tv, other, ex, folds, jumps, &labels);
    let s_plot = isolator_stroke_plot(r, sv, &curve_labels);
    vec![t_plot, s_plot]
}

/// The isolator's [`IsolatorRows`], curve by curve, then the linear reference.
fn isolator_rows(r: &IsolatorResult) -> IsolatorRows {
    let mut labels = Vec::new();
    let mut tv = Vec::new();
    let mut sv = Vec::new();
    let mut ex = Vec::new();
    let mut other = Vec::new();
    let mut seg_t = 0;
    let mut seg_s = 0;
    for c in &r.curves {
        let series = series_label(c.base_amplitude_m, c.sweep);
        let t = |i: usize| c.points[i].transmissibility.filter(|t| *t > 0.0);
        let period1 = |i: usize| c.points[i].converged();
        for (segment, order, i, branch) in segments(
            c.points.len(),
            |i| period1(i) && t(i).is_some(),
            |i| c.points[i].stable,
            &mut seg_t,
        ) {
            tv.push(
                json!({"frequency_hz": c.points[i].frequency_hz, "transmissibility": t(i),
                           "series": series, "branch": branch, "segment": segment, "order": order}),
            );
        }
        for (segment, order, i, branch) in segments(
            c.points.len(),
            |i| period1(i) && c.points[i].relative_stroke_m.is_some(),
            |i| c.points[i].stable,
            &mut seg_s,
        ) {
            sv.push(json!({"frequency_hz": c.points[i].frequency_hz,
                           "relative_stroke_mm": c.points[i].relative_stroke_m.map(|s| s * 1e3),
                           "series": series, "branch": branch, "segment": segment, "order": order}));
        }
        for p in &c.points {
            if let Some(t) = p.transmissibility.filter(|t| *t > 0.0 && !p.converged()) {
                other.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t, "series": series, "outcome": p.outcome, "period_multiple": p.period_multiple, "window_periods": p.window_periods}));
            }
            if p.outcome == PointOutcome::StrokeExceeded {
                ex.push(json!({"frequency_hz": p.frequency_hz}));
            }
        }
        labels.push(series);
    }
    // The stroke plot has no linear reference: its legend lists the curves only.
    let curve_labels = labels.clone();
    let linear = "linear k(0)".to_string();
    seg_t += 1;
    for p in r
        .linear_reference
        .iter()
        .filter(|p| p.transmissibility > 0.0)
    {
        tv.push(
            json!({"frequency_hz": p.frequency_hz, "transmissibility": p.transmissibility,
                       "series": linear, "branch": "linear", "segment": seg_t, "order": tv.len()}),
        );
    }
    if !r.linear_reference.is_empty() {
        labels.push(linear);
    }
    IsolatorRows {
        labels,
        curve_labels,
        tv,
        sv,
        ex,
        other,
    }
}

/// The isolator's folds and jumps as plot rows.
fn isolator_fold_rows(r: &IsolatorResult) -> (Vec<Value>, Vec<Value>) {
    // Folds (continuation) and jumps (time domain: last point before, first after).
    let mut folds = Vec::new();
    let mut jumps = Vec::new();
    for f in &r.folds {
        let t = f.response_amplitude_m / f.base_amplitude_m;
        let kind = jump_name(f.kind);
        if t > 0.0 {
            folds.push(
                json!({"frequency_hz": f.frequency_hz, "transmissibility": t,
                              "series": series_label(f.base_amplitude_m, f.sweep), "kind": kind}),
            );
        }
        if let (Some(nf), Some(nz)) = (f.next_frequency_hz, f.next_response_amplitude_m) {
            let nt = nz / f.base_amplitude_m;
            if t > 0.0 && nt > 0.0 {
                jumps.push(json!({"frequency_hz": f.frequency_hz, "transmissibility": t,
                                  "next_frequency_hz": nf, "next_transmissibility": nt, "kind": kind}));
            }
        }
    }
    (folds, jumps)
}

/// The isolator's transmissibility plot (log-log): period-1 lines, other points, points past
/// the stroke, jumps and folds.
fn isolator_transmissibility_plot(
    tv: Vec<Value>,
    other: Vec<Value>,
    ex: Vec<Value>,
    folds: Vec<Value>,
    jumps: Vec<Value>,
    labels: &[String],
) -> Plot {
    let xd = data_domain(
        tv.iter()
            .chain(&other)
            .chain(&folds)
            .chain(&ex)
            .chain(&jumps)
            .flat_map(|r| [r["frequency_hz"].as_f64(), r["next_frequency_hz"].as_f64()])
            .flatten(),
        Scale::Log,
    );
    let yd = data_domain(
        tv.iter()
            .chain(&other)
            .chain(&folds)
            .chain(&jumps)
            .flat_map(|r| {
                [
                    r["transmissibility"].as_f64(),
                    r["next_transmissibility"].as_f64(),
                ]
            })
            .flatten(),
        Scale::Log,
    );
    let (x, y) = log_xy(xd, yd, "|z| / A");
    let color = ordered_color("series", labels, Some("base amplitude, sweep"));
    let mut layers = vec![
        json!({
            "data": {"values": tv},
            "mark": {"type": "line", "point": true, "tooltip": true, "clip": true},
            "encoding": {
                "x": x, "y": y, "color": color,
                "strokeDash": {"field": "branch", "type": "nominal", "title": "period-1 branch (Floquet)",
                               "scale": {"domain": ["stable", "unstable", "unknown", "linear"]}},
                "detail": {"field": "segment", "type": "nominal"},
                "order": {"field": "order", "type": "quantitative"}
            }
        }),
        json!({
            "data": {"values": other},
            "mark": {"type": "point", "filled": false, "size": 60, "tooltip": true, "clip": true},
            "encoding": {
                "x": x, "y": y, "color": color,
                "shape": {"field": "outcome", "type": "nominal", "title": "not period-1 (max over window)"}
            }
        }),
        json!({
            "data": {"values": ex},
            "mark": {"type": "rule", "opacity": 0.25, "color": "firebrick"},
            "encoding": {"x": x}
        }),
    ];
    if !jumps.is_empty() {
        layers.push(json!({
            "data": {"values": jumps},
            "mark": {"type": "rule", "strokeDash": [2, 2], "color": "black", "clip": true},
            "encoding": {"x": x, "y": y, "x2": {"field": "next_frequency_hz"}, "y2": {"field": "next_transmissibility"}}
        }));
    }
    if !folds.is_empty() {
        layers.push(json!({
            "data": {"values": folds},
            "mark": {"type": "point", "shape": "diamond", "filled": true, "size": 90, "color": "black", "tooltip": true, "clip": true},
            "encoding": {"x": x, "y": y,
                         "tooltip": [{"field": "kind", "type": "nominal"}, {"field": "series", "type": "nominal"},
                                     {"field": "frequency_hz", "type": "quantitative", "format": ".4g"},
                                     {"field": "transmissibility", "type": "quantitative", "format": ".4g"}]}
        }));
    }
    layered_plot(
        "nonlinear_transmissibility",
        "Nonlinear transmissibility |z|/A (thesis fig. 4-21; ◆ folds and jumps)",
        360,
        Value::Array(layers),
    )
}

/// The isolator's relative stroke against frequency, with the stroke limit.
fn isolator_stroke_plot(r: &IsolatorResult, sv: Vec<Value>, curve_labels: &[String]) -> Plot {
    let sxd = data_domain(
        sv.iter().filter_map(|r| r["frequency_hz"].as_f64()),
        Scale::Log,
    );
    let syd = data_domain(
        sv.iter()
            .filter_map(|r| r["relative_stroke_mm"].as_f64())
            .chain([r.stroke_limit_m * 1e3]),
        Scale::Linear,
    );
    let sx = json!({"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]", "scale": axis_scale(Scale::Log, sxd)});
    layered_plot(
        "nonlinear_relative_stroke",
        "Relative stroke |z − z_b| and the stroke limit",
        300,
        json!([
            {
                "data": {"values": sv},
                "mark": {"type": "line", "tooltip": true, "clip": true},
                "encoding": {
                    "x": sx,
                    "y": {"field": "relative_stroke_mm", "type": "quantitative", "title": "peak |z − z_b| [mm]",
                          "scale": axis_scale(Scale::Linear, syd)},
                    "color": ordered_color("series", curve_labels, Some("base amplitude, sweep")),
                    "strokeDash": {"field": "branch", "type": "nominal", "title": "period-1 branch (Floquet)",
                                   "scale": {"domain": ["stable", "unstable", "unknown"]}},
                    "detail": {"field": "segment", "type": "nominal"},
                    "order": {"field": "order", "type": "quantitative"}
                }
            },
            {
                "data": {"values": [{"limit_mm": r.stroke_limit_m * 1e3}]},
                "mark": {"type": "rule", "strokeDash": [6, 4], "color": "firebrick"},
                "encoding": {"y": {"field": "limit_mm", "type": "quantitative"}}
            }
        ]),
    )
}

/// `"stable"`, `"unstable"` or `"unknown"`: the line style of a period-1 point.
fn branch_name(stable: Option<bool>) -> &'static str {
    match stable {
        Some(true) => "stable",
        Some(false) => "unstable",
        None => "unknown",
    }
}

/// The cabin's plots, at the CoG and at the named points. Per panel (DOF or named point) the
/// period-1 points as lines by curve (split where stability changes, dashed where unstable, in
/// the curve's order) and every other point as a marker of its own layer.
pub(super) fn cabin_plots(r: &CabinResult) -> Vec<Plot> {
    let dof = r.base_direction.dof();
    let dof_name = crate::dof::DOF_NAMES[dof];
    let dofs = &crate::dof::DOF_NAMES[..3];
    let (labels, mut tv, pv) = cabin_rows(r);
    push_cabin_fold_rows(&mut tv, r);
    let dof_panels: Vec<String> = dofs.iter().map(|d| d.to_string()).collect();
    let mut plots = vec![faceted_plot(
        "nonlinear_transmissibility_cog",
        &format!(
            "Nonlinear transmissibility at the CoG, base in {dof_name} (thesis fig. 4-37–4-39)"
        ),
        tv,
        &dof_panels,
        "cabin DOF",
        &labels,
    )];
    if !r.points.is_empty() {
        plots.push(faceted_plot(
            "nonlinear_transmissibility_points",
            &format!("Nonlinear transmissibility at the named points, {dof_name} direction"),
            pv,
            &r.points,
            "named point",
            &labels,
        ));
    }
    plots
}

/// The rows of the cabin's plots: at the CoG (`tv`, panels x, y, z) and at the named points
/// (`pv`), with the legend.
fn cabin_rows(r: &CabinResult) -> (Vec<String>, Vec<Value>, Vec<Value>) {
    let dof = r.base_direction.dof();
    let mut labels = Vec::new();
    let mut tv = Vec::new();
    let mut pv = Vec::new();
    let mut seg = 0;
    let dofs = &crate::dof::DOF_NAMES[..3];
    for c in &r.curves {
        let series = series_label(c.base_amplitude_m, c.sweep);
        let mut push =
            |rows: &mut Vec<Value>, panel: &str, value: &dyn Fn(usize) -> Option<f64>| {
                for (segment, order, i, branch) in segments(
                    c.points.len(),
                    |i| c.points[i].converged() && value(i).is_some(),
                    |i| c.points[i].stable,
                    &mut seg,
                ) {
                    rows.push(
                    json!({"frequency_hz": c.points[i].frequency_hz, "transmissibility": value(i),
                                 "panel": panel, "series": series, "period1": true,
                                 "branch": branch, "segment": segment, "order": order}),
                );
                }
                for (i, p) in c.points.iter().enumerate() {
                    if let Some(t) = value(i).filter(|_| !p.converged()) {
                        rows.push(
                            json!({"frequency_hz": p.frequency_hz, "transmissibility": t,
                                     "panel": panel, "series": series, "period1": false,
                                     "outcome": p.outcome}),
                        );
                    }
                }
            };
        for (d, name) in dofs.iter().enumerate() {
            push(&mut tv, name, &|i| {
                c.points[i]
                    .transmissibility
                    .map(|t| t[d])
                    .filter(|t| *t > 0.0)
            });
        }
        for (k, name) in r.points.iter().enumerate() {
            push(&mut pv, name, &|i| {
                c.points[i]
                    .point_amplitude_m
                    .as_ref()
                    .map(|pa| pa[k][dof] / c.base_amplitude_m)
                    .filter(|v| *v > 0.0)
            });
        }
        labels.push(series);
    }
    (labels, tv, pv)
}

/// Folds (continuation) and jumps (time domain) in the panel of the excited DOF, where the
/// result states their amplitude (`FoldReport::response_amplitude_m` is the excited DOF's),
/// as the 1-DOF plot marks them; the other panels and the named points have no amplitude
/// at the fold, so nothing is marked there.
fn push_cabin_fold_rows(tv: &mut Vec<Value>, r: &CabinResult) {
    let dof = r.base_direction.dof();
    let dof_name = crate::dof::DOF_NAMES[dof];
    for f in &r.folds {
        let t = f.response_amplitude_m / f.base_amplitude_m;
        if t > 0.0 {
            tv.push(
                json!({"frequency_hz": f.frequency_hz, "transmissibility": t,
                           "panel": dof_name, "series": series_label(f.base_amplitude_m, f.sweep),
                           "fold": true, "kind": jump_name(f.kind)}),
            );
        }
        if let (Some(nf), Some(nz)) = (f.next_frequency_hz, f.next_response_amplitude_m) {
            let nt = nz / f.base_amplitude_m;
            if t > 0.0 && nt > 0.0 {
                tv.push(
                    json!({"frequency_hz": f.frequency_hz, "transmissibility": t,
                               "next_frequency_hz": nf, "next_transmissibility": nt,
                               "panel": dof_name, "jump": true, "kind": jump_name(f.kind)}),
                );
            }
        }
    }
}

/// One faceted plot of the cabin: a panel per DOF or named point (in `panels`' order), the
/// period-1 lines, the other points, the jumps and the folds; legend in `labels`' order.
fn faceted_plot(
    name: &str,
    title: &str,
    values: Vec<Value>,
    panels: &[String],
    panel_title: &str,
    labels: &[String],
) -> Plot {
    let color_of = || ordered_color("series", labels, Some("base amplitude, sweep"));
    let (x, y) = log_xy(
        rows_domain(&values, &["frequency_hz", "next_frequency_hz"]),
        rows_domain(&values, &["transmissibility", "next_transmissibility"]),
        "|q| / A",
    );
    let mut layers = vec![
        json!({
            "transform": [{"filter": "datum.period1 === true"}],
            "mark": {"type": "line", "tooltip": true, "clip": true},
            "encoding": {
                "x": x, "y": y, "color": color_of(),
                "strokeDash": {"field": "branch", "type": "nominal", "title": "period-1 branch (Floquet)",
                               "scale": {"domain": ["stable", "unstable", "unknown"]}},
                "detail": {"field": "segment", "type": "nominal"},
                "order": {"field": "order", "type": "quantitative"}
            }
        }),
        json!({
            "transform": [{"filter": "datum.period1 === false"}],
            "mark": {"type": "point", "filled": false, "size": 60, "tooltip": true, "clip": true},
            "encoding": {
                "x": x, "y": y, "color": color_of(),
                "shape": {"field": "outcome", "type": "nominal", "title": "not period-1 (max over window)"}
            }
        }),
    ];
    if values.iter().any(|v| v["jump"] == true) {
        layers.push(json!({
            "transform": [{"filter": "datum.jump === true"}],
            "mark": {"type": "rule", "strokeDash": [2, 2], "color": "black", "clip": true},
            "encoding": {"x": x, "y": y, "x2": {"field": "next_frequency_hz"}, "y2": {"field": "next_transmissibility"}}
        }));
    }
    if values.iter().any(|v| v["fold"] == true) {
        layers.push(json!({
            "transform": [{"filter": "datum.fold === true"}],
            "mark": {"type": "point", "shape": "diamond", "filled": true, "size": 90, "color": "black", "tooltip": true, "clip": true},
            "encoding": {"x": x, "y": y,
                         "tooltip": [{"field": "kind", "type": "nominal"}, {"field": "series", "type": "nominal"},
                                     {"field": "frequency_hz", "type": "quantitative", "format": ".4g"},
                                     {"field": "transmissibility", "type": "quantitative", "format": ".4g"}]}
        }));
    }
    Plot {
        name: name.into(),
        title: title.into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            "data": {"values": values},
            "facet": {"field": "panel", "type": "nominal", "title": panel_title, "sort": panels},
            "columns": 3,
            "spec": {
                "width": 300, "height": 220,
                "layer": layers
            }
        }),
    }
}

/// `"10 mm up"`, `"0.5 mm continuation"`: a curve's legend label. Finer than the summary's
/// whole millimetres, so two amplitudes never share a label (and so a colour).
fn series_label(base_amplitude_m: f64, sweep: Option<SweepDirection>) -> String {
    format!(
        "{} mm {}",
        (base_amplitude_m * 1e6).round() / 1e3,
        sweep_name(sweep)
    )
}

/// One drawn point of a period-1 line: `(segment, order, point index, branch)`.
type SegmentPoint = (usize, usize, usize, &'static str);

/// Splits a curve's period-1 points into line segments. A segment ends where a point is not
/// drawn (no value, or not a period-1 steady state: those points are drawn apart) and where the
/// Floquet stability changes; at a stability change the new segment starts at the last point
/// of the old one, so the branch stays one continuous curve whose dash changes. `order` keeps
/// the curve's own order (arclength for continuation), so a folded branch is drawn as it
/// turns, not sorted by frequency. Segment ids continue from `next`.
fn segments(
    n: usize,
    drawn: impl Fn(usize) -> bool,
    stable: impl Fn(usize) -> Option<bool>,
    next: &mut usize,
) -> Vec<SegmentPoint> {
    let mut out: Vec<SegmentPoint> = Vec::with_capacity(n + 4);
    let mut prev: Option<(usize, &'static str)> = None; // (index, branch) of the last drawn
    for i in 0..n {
        if !drawn(i) {
            prev = None;
            continue;
        }
        let branch = branch_name(stable(i));
        match prev {
            Some((_, b)) if b == branch => {}
            Some((j, _)) => {
                *next += 1;
                out.push((*next, j, j, branch));
            }
            None => *next += 1,
        }
        out.push((*next, i, i, branch));
        prev = Some((i, branch));
    }
    out
}

/// The `x`/`y` encodings every layer of a nonlinear plot shares: frequency and
/// transmissibility on log axes over the data's domain.
fn log_xy(x_domain: Option<[f64; 2]>, y_domain: Option<[f64; 2]>, y_title: &str) -> (Value, Value) {
    (
        json!({"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]",
               "scale": axis_scale(Scale::Log, x_domain)}),
        json!({"field": "transmissibility", "type": "quantitative", "title": y_title,
               "scale": axis_scale(Scale::Log, y_domain)}),
    )
}

/// Domain of the values of `rows` in any of `fields` on a log axis.
fn rows_domain<'a>(rows: impl IntoIterator<Item = &'a Value>, fields: &[&str]) -> Option<[f64; 2]> {
    data_domain(
        rows.into_iter()
            .flat_map(|r| fields.iter().filter_map(|f| r[*f].as_f64())),
        Scale::Log,
    )
}

/// A fold's or a jump's name in the plots' tooltips.
fn jump_name(k: JumpKind) -> &'static str {
    match k {
        JumpKind::Fold => "fold",
        JumpKind::JumpDown => "jump down",
        JumpKind::JumpUp => "jump up",
    }
}
