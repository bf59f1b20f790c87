//! What an engineer reads of a `nonlinear_transmissibility` result: the summary, the
//! warnings and the Vega-Lite plots.

use serde_json::{json, Value};

use super::input::Model;
use super::{
    BifurcationReport, CabinResult, IsolatorResult, Job, JumpKind, Method, NonlinearResult,
    OutcomeCounts,
};
use crate::cabin::Cabin;
use crate::kinds::Presentation;
use crate::nonlinear::continuation::{BifurcationKind, CurveOutcome};
use crate::nonlinear::model::PointOutcome;
use crate::nonlinear::time_domain::SweepDirection;
use crate::plot::{Plot, VEGA_LITE_SCHEMA};

pub(super) fn present(job: &Job, result: &NonlinearResult) -> Presentation {
    let (summary, warnings, plots) = match result {
        NonlinearResult::Isolator(r) => isolator_text(r),
        NonlinearResult::Cabin(r) => {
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
    let mut tv = Vec::new();
    let mut sv = Vec::new();
    let mut ex = Vec::new();
    let mut other = Vec::new();
    for c in &r.curves {
        let series = format!("{} {}", mm(c.base_amplitude_m), sweep_name(c.sweep));
        for p in &c.points {
            if let Some(t) = p.transmissibility.filter(|t| *t > 0.0) {
                if p.converged() {
                    tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t, "series": series, "converged": true, "branch": branch_name(p.stable)}));
                } else {
                    other.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t, "series": series, "outcome": p.outcome, "period_multiple": p.period_multiple, "window_periods": p.window_periods}));
                }
            }
            if let Some(s) = p.relative_stroke_m {
                sv.push(json!({"frequency_hz": p.frequency_hz, "relative_stroke_mm": s * 1e3, "series": series}));
            }
            if p.outcome == PointOutcome::StrokeExceeded {
                ex.push(json!({"frequency_hz": p.frequency_hz, "series": series}));
            }
        }
    }
    for p in &r.linear_reference {
        if p.transmissibility > 0.0 {
            tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": p.transmissibility, "series": "linear k(0)", "converged": true, "branch": "linear"}));
        }
    }
    let t_plot = layered_plot(
        "nonlinear_transmissibility",
        "Nonlinear transmissibility |z|/A (thesis fig. 4-21)",
        360,
        json!([
            {
                "data": {"values": tv},
                "mark": {"type": "line", "point": true, "tooltip": true},
                "encoding": {
                    "x": {"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]", "scale": {"type": "log"}},
                    "y": {"field": "transmissibility", "type": "quantitative", "title": "|z| / A", "scale": {"type": "log"}},
                    "color": {"field": "series", "type": "nominal", "title": "base amplitude, sweep"},
                    "strokeDash": {"field": "branch", "type": "nominal", "title": "period-1 branch (Floquet)"}
                }
            },
            {
                "data": {"values": other},
                "mark": {"type": "point", "filled": false, "size": 60, "tooltip": true},
                "encoding": {
                    "x": {"field": "frequency_hz", "type": "quantitative", "scale": {"type": "log"}},
                    "y": {"field": "transmissibility", "type": "quantitative", "scale": {"type": "log"}},
                    "color": {"field": "series", "type": "nominal"},
                    "shape": {"field": "outcome", "type": "nominal", "title": "not period-1 (max over window)"}
                }
            },
            {
                "data": {"values": ex},
                "mark": {"type": "rule", "opacity": 0.25, "color": "firebrick"},
                "encoding": {"x": {"field": "frequency_hz", "type": "quantitative"}}
            }
        ]),
    );
    let s_plot = layered_plot(
        "nonlinear_relative_stroke",
        "Relative stroke |z − z_b| and the stroke limit",
        300,
        json!([
            {
                "data": {"values": sv},
                "mark": {"type": "line", "tooltip": true},
                "encoding": {
                    "x": {"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]", "scale": {"type": "log"}},
                    "y": {"field": "relative_stroke_mm", "type": "quantitative", "title": "peak |z − z_b| [mm]"},
                    "color": {"field": "series", "type": "nominal", "title": "base amplitude, sweep"}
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
    let mut tv = Vec::new();
    let mut pv = Vec::new();
    for c in &r.curves {
        let series = format!("{} {}", mm(c.base_amplitude_m), sweep_name(c.sweep));
        for p in &c.points {
            // Period-1 points by branch (dashed where Floquet marks them unstable); other
            // motion in a series of its own, so no line joins it to a steady-state curve.
            let series = if p.converged() {
                format!("{series} {}", branch_name(p.stable))
            } else {
                format!("{series} {:?} (max over window)", p.outcome).to_lowercase()
            };
            if let Some(t) = &p.transmissibility {
                for (d, name) in crate::dof::DOF_NAMES.iter().enumerate().take(3) {
                    if t[d] > 0.0 {
                        tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t[d], "series": series, "dof": name, "outcome": p.outcome, "stable": p.stable}));
                    }
                }
            }
            if let Some(pa) = &p.point_amplitude_m {
                for (k, name) in r.points.iter().enumerate() {
                    let v = pa[k][dof] / c.base_amplitude_m;
                    if v > 0.0 {
                        pv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": v, "series": series, "point": name}));
                    }
                }
            }
        }
    }
    let plot = |name: &str, title: &str, values: Vec<Value>, facet: &str| Plot {
        name: name.into(),
        title: title.into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            "data": {"values": values},
            "facet": {"field": facet, "type": "nominal"},
            "columns": 3,
            "spec": {
                "width": 300, "height": 220,
                "mark": {"type": "line", "tooltip": true},
                "encoding": {
                    "x": {"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]", "scale": {"type": "log"}},
                    "y": {"field": "transmissibility", "type": "quantitative", "title": "|q| / A", "scale": {"type": "log"}},
                    "color": {"field": "series", "type": "nominal", "title": "base amplitude, sweep"}
                }
            }
        }),
    };
    let mut plots = vec![plot(
        "nonlinear_transmissibility_cog",
        &format!(
            "Nonlinear transmissibility at the CoG, base in {dof_name} (thesis fig. 4-37–4-39)"
        ),
        tv,
        "dof",
    )];
    if !r.points.is_empty() {
        plots.push(plot(
            "nonlinear_transmissibility_points",
            &format!("Nonlinear transmissibility at the named points, {dof_name} direction"),
            pv,
            "point",
        ));
    }
    (summary, warnings, plots)
}

/// Whether a time-domain job swept one way only (then no hysteresis, so no jumps, can be
/// told; the warnings say so).
fn single_sweep_direction<P>(curves: &[super::Curve<P>]) -> bool {
    curves.iter().any(|c| c.method == Method::TimeDomain)
        && !(curves.iter().any(|c| c.sweep == Some(SweepDirection::Up))
            && curves.iter().any(|c| c.sweep == Some(SweepDirection::Down)))
}
