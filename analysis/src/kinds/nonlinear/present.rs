//! What an engineer reads of a `nonlinear_transmissibility` result: the summary, the
//! warnings and the Vega-Lite plots.

use serde_json::{json, Value};

use super::input::Model;
use super::{CabinResult, IsolatorResult, Job, JumpKind, Method, NonlinearResult};
use crate::cabin::Cabin;
use crate::kinds::Presentation;
use crate::nonlinear::continuation::CurveOutcome;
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
                .filter(|p| p.converged())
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
        "NSM isolator {:.3} kg, k(0) = {:.4e} N/m ({:.3} Hz linearised), damping ζ = {:.1} % at k(0); {}. Transmissibility |z|/A — {}. The linear isolator with the same k(0) and damping peaks at {:.2} at {:.2} Hz.{} {} of {} points converged, {} did not reach a steady state, {} ran past the stroke limit ±{:.1} mm.",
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
        r.outcomes.converged + r.outcomes.not_converged + r.outcomes.stroke_exceeded,
        r.outcomes.not_converged,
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
            "{} point(s) did not reach a period-1 steady state within the budget (near a fold the decay is slow; after a restart the isolator can settle on a subharmonic or quasi-periodic motion): their numbers are the last period's and are flagged converged = false — e.g. {}",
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
    // Plots: transmissibility (log-log) with the linear reference, and the relative stroke.
    let mut tv = Vec::new();
    let mut sv = Vec::new();
    let mut ex = Vec::new();
    for c in &r.curves {
        let series = format!("{} {}", mm(c.base_amplitude_m), sweep_name(c.sweep));
        for p in &c.points {
            if let Some(t) = p.transmissibility.filter(|t| *t > 0.0) {
                tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t, "series": series, "converged": p.converged()}));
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
            tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": p.transmissibility, "series": "linear k(0)", "converged": true}));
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
                    "color": {"field": "series", "type": "nominal", "title": "base amplitude, sweep"}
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

fn cabin_text(r: &CabinResult, cabin: &Cabin) -> (String, Vec<String>, Vec<Plot>) {
    let dof = r.base_direction.dof();
    let dof_name = crate::dof::DOF_NAMES[dof];
    let mut peaks = Vec::new();
    for c in &r.curves {
        let pk = peak(
            c.points
                .iter()
                .filter(|p| p.converged())
                .map(|p| (p.frequency_hz, p.transmissibility.map(|t| t[dof]))),
        );
        peaks.push(peak_text(c.base_amplitude_m, c.sweep, pk));
    }
    let summary = format!(
        "{}cabin {:.0} kg with NSMs at {} of {} mounts, base excitation in {dof_name}; 6-DOF model, {}. {dof_name} transmissibility — {}. {} points converged, {} did not reach a steady state, {} exceeded a mount's stroke.",
        cabin.name().map(|n| format!("{n}: ")).unwrap_or_default(),
        cabin.mass_kg(),
        r.nsm_mounts.len(),
        cabin.mounts().len(),
        method_text(r.curves.first().map_or(Method::TimeDomain, |c| c.method), r.steady_tolerance),
        peaks.join("; "),
        r.outcomes.converged,
        r.outcomes.not_converged,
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
            "{} point(s) did not reach a period-1 steady state within the budget (slow decay near a fold, or a subharmonic/quasi-periodic motion): flagged converged = false",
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
    let mut tv = Vec::new();
    let mut pv = Vec::new();
    for c in &r.curves {
        let series = format!("{} {}", mm(c.base_amplitude_m), sweep_name(c.sweep));
        for p in &c.points {
            if let Some(t) = &p.transmissibility {
                for (d, name) in crate::dof::DOF_NAMES.iter().enumerate().take(3) {
                    if t[d] > 0.0 {
                        tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t[d], "series": series, "dof": name}));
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
