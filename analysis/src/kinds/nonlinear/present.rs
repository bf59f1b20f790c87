//! What an engineer reads of a `nonlinear_transmissibility` result: the summary, the
//! warnings and the Vega-Lite plots.

use serde_json::{json, Value};

use super::input::Model;
use super::{
    BifurcationReport, CabinResult, IsolatorResult, JumpKind, Method,
    NonlinearTransmissibilityInput, NonlinearTransmissibilityResult, OutcomeCounts,
};
use crate::cabin::Cabin;
use crate::kinds::Presentation;
use crate::nonlinear::continuation::{BifurcationKind, CurveOutcome};
use crate::nonlinear::model::PointOutcome;
use crate::nonlinear::time_domain::SweepDirection;
use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};

pub(super) fn present(
    job: &NonlinearTransmissibilityInput,
    result: &NonlinearTransmissibilityResult,
) -> Presentation {
    let (summary, warnings, plots) = match result {
        NonlinearTransmissibilityResult::Isolator(r) => isolator_text(r),
        NonlinearTransmissibilityResult::Cabin(r) => {
            let Model::Cabin { cabin, .. } = &job.model else {
                unreachable!("cabin result from a cabin model")
            };
            cabin_text(r, cabin)
        }
    };
    Presentation {
        summary,
        plots,
        warnings,
    }
}

fn sweep_name(d: Option<SweepDirection>) -> &'static str {
    match d {
        Some(SweepDirection::Up) => "up",
        Some(SweepDirection::Down) => "down",
        None => "continuation",
    }
}

fn method_text(m: Method, tol: f64) -> String {
    match m {
        Method::TimeDomain => format!("time-domain steady states (Dormand–Prince 5(4), successive periods agreeing to {tol:.0e})"),
        Method::Continuation => "continuation (harmonic balance, pseudo-arclength, Floquet stability)".into(),
    }
}

fn continuation_warnings(curves: impl Iterator<Item = (f64, Option<CurveOutcome>)>) -> Vec<String> {
    let mut w = Vec::new();
    for (a, o) in curves {
        match o {
            None | Some(CurveOutcome::Completed) => {}
            Some(CurveOutcome::StrokeExceeded { frequency_hz, mount }) => w.push(format!(
                "{}: the continuation curve reached the stroke limit at {frequency_hz:.3} Hz{} and ends there",
                mm(a),
                mount.map(|m| format!(" (mount `{m}`)")).unwrap_or_default()
            )),
            Some(other) => w.push(format!("{}: the continuation curve did not complete: {other:?}", mm(a))),
        }
    }
    w
}

/// Largest transmissibility of `(frequency, transmissibility)` pairs and its frequency;
/// `(0, 0)` when there is none.
fn peak(points: impl Iterator<Item = (f64, Option<f64>)>) -> (f64, f64) {
    points.fold((0.0, 0.0), |b, (f, t)| match t {
        Some(t) if t > b.0 => (t, f),
        _ => b,
    })
}

/// `"10 mm up: peak 2.31 at 1.12 Hz (67 cpm)"`: one curve's peak in the summary.
fn peak_text(base_amplitude_m: f64, sweep: Option<SweepDirection>, (t, f): (f64, f64)) -> String {
    format!(
        "{} {}: peak {t:.2} at {f:.2} Hz ({:.0} cpm)",
        mm(base_amplitude_m),
        sweep_name(sweep),
        60.0 * f
    )
}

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

fn mm(x: f64) -> String {
    format!("{:.0} mm", x * 1e3)
}

/// Whether a point's numbers are quoted as a steady-state peak: a period-1 steady state that
/// Floquet does not mark unstable.
fn quotable(outcome: PointOutcome, stable: Option<bool>) -> bool {
    outcome == PointOutcome::Converged && stable != Some(false)
}

/// `(base amplitude, frequency, sweep, period multiple, transmissibility)` of a subharmonic point.
type SubharmonicPoint = (f64, f64, Option<SweepDirection>, Option<u32>, Option<f64>);

/// The warnings every nonlinear report shares: stability changes, points on branches marked
/// unstable, subharmonic and non-periodic motion, jumps that need both sweeps.
fn stability_and_motion_warnings(
    bifurcations: &[BifurcationReport],
    unstable: &[(f64, f64, Option<SweepDirection>)],
    subharmonic: &[SubharmonicPoint],
    non_periodic: &[(f64, f64, Option<SweepDirection>, Option<u32>)],
    counts: &OutcomeCounts,
    single_direction: bool,
) -> Vec<String> {
    let mut w = Vec::new();
    for b in bifurcations {
        let what = match b.kind {
            BifurcationKind::NeimarkSacker => "a complex pair of Floquet multipliers leaves the unit circle (Neimark–Sacker): quasi-periodic motion branches off — on a symmetric cabin, rocking",
            BifurcationKind::PeriodDoubling => "a Floquet multiplier passes −1 (period doubling): a period-2 response branches off",
            BifurcationKind::BranchPoint => "a Floquet multiplier passes +1 away from a fold (branch point): on a symmetric cabin, the onset of rocking",
        };
        w.push(format!(
            "{} {}: the period-1 branch {} at {:.3} Hz — {what}",
            mm(b.base_amplitude_m),
            sweep_name(b.sweep),
            if b.becomes_stable {
                "regains stability"
            } else {
                "loses stability"
            },
            b.frequency_hz
        ));
    }
    if !unstable.is_empty() {
        let list: Vec<String> = unstable
            .iter()
            .take(12)
            .map(|(a, f, d)| format!("{f:.3} Hz ({} {})", mm(*a), sweep_name(*d)))
            .collect();
        w.push(format!(
            "{} period-1 point(s) lie on a branch the Floquet multipliers mark unstable (stable = false): a physical cabin leaves that orbit (an exactly symmetric model stays on it only because nothing breaks the symmetry), so their numbers are not quoted as peaks — e.g. {}",
            unstable.len(),
            list.join(", ")
        ));
    }
    if counts.subharmonic > 0 {
        let list: Vec<String> = subharmonic
            .iter()
            .take(12)
            .map(|(a, f, d, n, t)| {
                format!(
                    "{f:.3} Hz ({} {}): period {}T, max |z|/A {:.3} over {} periods",
                    mm(*a),
                    sweep_name(*d),
                    n.unwrap_or(0),
                    t.unwrap_or(0.0),
                    n.unwrap_or(0)
                )
            })
            .collect();
        w.push(format!(
            "{} point(s) settled on a subharmonic (outcome `subharmonic`, period n forcing periods, `period_multiple`): the response is periodic only over n periods and its numbers are the maxima over those n periods, not a period-1 transmissibility — {}",
            counts.subharmonic,
            list.join("; ")
        ));
    }
    if counts.non_periodic > 0 {
        let list: Vec<String> = non_periodic
            .iter()
            .take(12)
            .map(|(a, f, d, win)| {
                format!(
                    "{f:.3} Hz ({} {}, window {} periods)",
                    mm(*a),
                    sweep_name(*d),
                    win.unwrap_or(0)
                )
            })
            .collect();
        w.push(format!(
            "{} point(s) reached no periodic motion of period ≤ {} forcing periods (outcome `non_periodic`: quasi-periodic or chaotic): their numbers are the maxima over the stated window (`window_periods`), not a steady-state amplitude — {}",
            counts.non_periodic,
            crate::nonlinear::time_domain::MAX_PERIOD_MULTIPLE,
            list.join(", ")
        ));
    }
    if single_direction {
        w.push("jumps are located only where the up- and down-sweeps disagree (hysteresis); with one sweep direction none are reported — use `sweep: both`, or the continuation method for the folds".into());
    }
    w
}

fn isolator_text(r: &IsolatorResult) -> (String, Vec<String>, Vec<Plot>) {
    let lin_peak = peak(
        r.linear_reference
            .iter()
            .map(|p| (p.frequency_hz, Some(p.transmissibility))),
    );
    let mut peaks = Vec::new();
    for c in &r.curves {
        let pk = peak(
            c.points
                .iter()
                .filter(|p| quotable(p.outcome, p.stable))
                .map(|p| (p.frequency_hz, p.transmissibility)),
        );
        let se: Vec<f64> = c
            .points
            .iter()
            .filter(|p| p.outcome == PointOutcome::StrokeExceeded)
            .map(|p| p.frequency_hz)
            .collect();
        let stroke = if se.is_empty() {
            String::new()
        } else {
            format!(
                ", stroke exceeded at {} point(s) ({:.2}–{:.2} Hz)",
                se.len(),
                se[0],
                se[se.len() - 1]
            )
        };
        peaks.push(format!(
            "{}{stroke}",
            peak_text(c.base_amplitude_m, c.sweep, pk)
        ));
    }
    let jumps: Vec<String> = r
        .folds
        .iter()
        .map(|f| match f.next_frequency_hz {
            Some(n) => format!(
                "{} {} between {:.2} and {:.2} Hz",
                mm(f.base_amplitude_m),
                if f.kind == JumpKind::JumpDown {
                    "jumps down"
                } else {
                    "jumps up"
                },
                f.frequency_hz,
                n
            ),
            None => format!(
                "{} fold at {:.3} Hz",
                mm(f.base_amplitude_m),
                f.frequency_hz
            ),
        })
        .collect();
    let summary = format!(
        "NSM isolator {:.3} kg, k(0) = {:.4e} N/m ({:.3} Hz linearised), damping ζ = {:.1} % at k(0); {}. Transmissibility |z|/A (peaks of stable period-1 points only) — {}. The linear isolator with the same k(0) and damping peaks at {:.2} at {:.2} Hz.{} {} of {} points converged to a period-1 steady state, {} did not reach a steady state, {} settled on a subharmonic, {} moved non-periodically, {} ran past the stroke limit ±{:.1} mm.",
        r.isolator.mass_kg,
        r.stiffness_at_zero_n_per_m,
        r.natural_frequency_hz,
        r.damping_ratio * 100.0,
        method_text(r.curves.first().map_or(Method::TimeDomain, |c| c.method), r.steady_tolerance),
        peaks.join("; "),
        lin_peak.0,
        lin_peak.1,
        if jumps.is_empty() { String::new() } else { format!(" Jumps: {}.", jumps.join("; ")) },
        r.outcomes.converged,
        r.outcomes.total(),
        r.outcomes.not_converged,
        r.outcomes.subharmonic,
        r.outcomes.non_periodic,
        r.outcomes.stroke_exceeded,
        r.stroke_limit_m * 1e3
    );
    let mut warnings = continuation_warnings(
        r.curves
            .iter()
            .map(|c| (c.base_amplitude_m, c.continuation_outcome.clone())),
    );
    if r.outcomes.not_converged > 0 {
        let f: Vec<String> = r
            .curves
            .iter()
            .flat_map(|c| {
                c.points
                    .iter()
                    .filter(|p| p.outcome == PointOutcome::NotConverged)
                    .map(move |p| {
                        format!(
                            "{:.3} Hz ({} {})",
                            p.frequency_hz,
                            mm(c.base_amplitude_m),
                            sweep_name(c.sweep)
                        )
                    })
            })
            .take(12)
            .collect();
        warnings.push(format!(
            "{} point(s) were still approaching a steady state when the budget ran out (near a fold the decay is slow): their numbers are the maxima over the last `window_periods` periods and are flagged converged = false — e.g. {}",
            r.outcomes.not_converged,
            f.join(", ")
        ));
    }
    if r.outcomes.stroke_exceeded > 0 {
        warnings.push(format!(
            "at {} point(s) the relative motion |z − z_b| reached the stroke limit {:.1} mm (the mechanism is singular at L = {:.1} mm): no transmissibility is reported there and the sweep restarted the next point from rest relative to the deck; add end stops (`end_stop`) to model the hardware's contact instead",
            r.outcomes.stroke_exceeded,
            r.stroke_limit_m * 1e3,
            r.isolator.bar_length_m * 1e3
        ));
    }
    if r.isolator.end_stop.is_some() {
        warnings.push("end stops are modelled as a linear contact spring beyond the gap, without impact losses".into());
    }
    let mut unstable = Vec::new();
    let mut sub = Vec::new();
    let mut nonp = Vec::new();
    for c in &r.curves {
        for p in &c.points {
            if p.outcome == PointOutcome::Converged
                && p.stable == Some(false)
                && c.method == Method::TimeDomain
            {
                unstable.push((c.base_amplitude_m, p.frequency_hz, c.sweep));
            }
            if p.outcome == PointOutcome::Subharmonic {
                sub.push((
                    c.base_amplitude_m,
                    p.frequency_hz,
                    c.sweep,
                    p.period_multiple,
                    p.transmissibility,
                ));
            }
            if p.outcome == PointOutcome::NonPeriodic {
                nonp.push((
                    c.base_amplitude_m,
                    p.frequency_hz,
                    c.sweep,
                    p.window_periods,
                ));
            }
        }
    }
    let single = single_sweep_direction(&r.curves);
    warnings.extend(stability_and_motion_warnings(
        &r.bifurcations,
        &unstable,
        &sub,
        &nonp,
        &r.outcomes,
        single,
    ));
    // Plots: transmissibility (log-log) with the linear reference, and the relative stroke.
    // Period-1 points are lines (one colour per curve, dashed where Floquet marks the branch
    // unstable, split where stability changes); every other point is a marker of its own
    // layer, never on a line; folds and jumps are marked on top (thesis fig. 4-21).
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
    let color = ordered_color("series", &labels, Some("base amplitude, sweep"));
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
    let t_plot = layered_plot(
        "nonlinear_transmissibility",
        "Nonlinear transmissibility |z|/A (thesis fig. 4-21; ◆ folds and jumps)",
        360,
        Value::Array(layers),
    );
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
    let s_plot = layered_plot(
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
                    "color": ordered_color("series", &curve_labels, Some("base amplitude, sweep")),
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
    );
    (summary, warnings, vec![t_plot, s_plot])
}

/// `"stable"`, `"unstable"` or `"unknown"`: the line style of a period-1 point.
fn branch_name(stable: Option<bool>) -> &'static str {
    match stable {
        Some(true) => "stable",
        Some(false) => "unstable",
        None => "unknown",
    }
}

fn cabin_text(r: &CabinResult, cabin: &Cabin) -> (String, Vec<String>, Vec<Plot>) {
    let dof = r.base_direction.dof();
    let dof_name = crate::dof::DOF_NAMES[dof];
    let mut peaks = Vec::new();
    for c in &r.curves {
        let pk = peak(
            c.points
                .iter()
                .filter(|p| quotable(p.outcome, p.stable))
                .map(|p| (p.frequency_hz, p.transmissibility.map(|t| t[dof]))),
        );
        peaks.push(peak_text(c.base_amplitude_m, c.sweep, pk));
    }
    let summary = format!(
        "{}cabin {:.0} kg with NSMs at {} of {} mounts, base excitation in {dof_name}; 6-DOF model, {}. {dof_name} transmissibility (peaks of stable period-1 points only) — {}. {} points converged to a period-1 steady state, {} did not reach a steady state, {} settled on a subharmonic, {} moved non-periodically, {} exceeded a mount's stroke.",
        cabin.name().map(|n| format!("{n}: ")).unwrap_or_default(),
        cabin.mass_kg(),
        r.nsm_mounts.len(),
        cabin.mounts().len(),
        method_text(r.curves.first().map_or(Method::TimeDomain, |c| c.method), r.steady_tolerance),
        peaks.join("; "),
        r.outcomes.converged,
        r.outcomes.not_converged,
        r.outcomes.subharmonic,
        r.outcomes.non_periodic,
        r.outcomes.stroke_exceeded
    );
    let mut warnings = cabin.warnings().to_vec();
    warnings.extend(continuation_warnings(
        r.curves
            .iter()
            .map(|c| (c.base_amplitude_m, c.continuation_outcome.clone())),
    ));
    if r.outcomes.not_converged > 0 {
        warnings.push(format!(
            "{} point(s) were still approaching a steady state when the budget ran out (slow decay near a fold): their numbers are the maxima over the last `window_periods` periods, flagged converged = false",
            r.outcomes.not_converged
        ));
    }
    if !r.stroke_exceedances.is_empty() {
        let list: Vec<String> = r
            .stroke_exceedances
            .iter()
            .take(12)
            .map(|s| {
                format!(
                    "mount `{}` at {:.3} Hz ({} {})",
                    s.mount,
                    s.frequency_hz,
                    mm(s.base_amplitude_m),
                    sweep_name(s.sweep)
                )
            })
            .collect();
        warnings.push(format!(
            "the NSM stroke limit was reached at {} point(s) (no transmissibility there; the sweep restarted from rest): {}",
            r.stroke_exceedances.len(),
            list.join(", ")
        ));
    }
    let mut unstable = Vec::new();
    let mut sub = Vec::new();
    let mut nonp = Vec::new();
    for c in &r.curves {
        for p in &c.points {
            if p.outcome == PointOutcome::Converged
                && p.stable == Some(false)
                && c.method == Method::TimeDomain
            {
                unstable.push((c.base_amplitude_m, p.frequency_hz, c.sweep));
            }
            if p.outcome == PointOutcome::Subharmonic {
                sub.push((
                    c.base_amplitude_m,
                    p.frequency_hz,
                    c.sweep,
                    p.period_multiple,
                    p.transmissibility.map(|t| t[dof]),
                ));
            }
            if p.outcome == PointOutcome::NonPeriodic {
                nonp.push((
                    c.base_amplitude_m,
                    p.frequency_hz,
                    c.sweep,
                    p.window_periods,
                ));
            }
        }
    }
    let single = single_sweep_direction(&r.curves);
    warnings.extend(stability_and_motion_warnings(
        &r.bifurcations,
        &unstable,
        &sub,
        &nonp,
        &r.outcomes,
        single,
    ));
    // Per panel (DOF or named point) the period-1 points as lines by curve (split where
    // stability changes, dashed where unstable, in the curve's order) and every other point as
    // a marker of its own layer.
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
    // Folds (continuation) and jumps (time domain) in the panel of the excited DOF, where the
    // result states their amplitude (`FoldReport::response_amplitude_m` is the excited DOF's),
    // as the 1-DOF plot marks them; the other panels and the named points have no amplitude
    // at the fold, so nothing is marked there.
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
    let color_of = || ordered_color("series", &labels, Some("base amplitude, sweep"));
    let plot = |name: &str,
                title: &str,
                values: Vec<Value>,
                panels: &[String],
                panel_title: &str| {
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
    };
    let dof_panels: Vec<String> = dofs.iter().map(|d| d.to_string()).collect();
    let mut plots = vec![plot(
        "nonlinear_transmissibility_cog",
        &format!(
            "Nonlinear transmissibility at the CoG, base in {dof_name} (thesis fig. 4-37–4-39)"
        ),
        tv,
        &dof_panels,
        "cabin DOF",
    )];
    if !r.points.is_empty() {
        plots.push(plot(
            "nonlinear_transmissibility_points",
            &format!("Nonlinear transmissibility at the named points, {dof_name} direction"),
            pv,
            &r.points,
            "named point",
        ));
    }
    (summary, warnings, plots)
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

/// Whether a time-domain job swept one way only (then no hysteresis, so no jumps, can be
/// told; the warnings say so).
fn single_sweep_direction<P>(curves: &[super::Curve<P>]) -> bool {
    curves.iter().any(|c| c.method == Method::TimeDomain)
        && !(curves.iter().any(|c| c.sweep == Some(SweepDirection::Up))
            && curves.iter().any(|c| c.sweep == Some(SweepDirection::Down)))
}
