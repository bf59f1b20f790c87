//! What an engineer reads of a `nonlinear_transmissibility` result: the summary, the
//! warnings and the Vega-Lite plots. The summary prose is here, the warnings in
//! `warnings.rs`, the plots in `plots.rs`.

use super::input::Model;
use super::plots::{cabin_plots, isolator_plots};
use super::warnings::{cabin_warnings, isolator_warnings};
use super::{
    CabinResult, IsolatorResult, JumpKind, Method, NonlinearTransmissibilityInput,
    NonlinearTransmissibilityResult,
};
use crate::cabin::Cabin;
use crate::kinds::Presentation;
use crate::nonlinear::model::PointOutcome;
use crate::nonlinear::time_domain::SweepDirection;
use crate::plot::Plot;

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

pub(super) fn sweep_name(d: Option<SweepDirection>) -> &'static str {
    match d {
        Some(SweepDirection::Up) => "up",
        Some(SweepDirection::Down) => "down",
        None => "continuation",
    }
}

pub(super) fn method_text(m: Method, tol: f64) -> String {
    match m {
        Method::TimeDomain => format!("time-domain steady states (Dormand–Prince 5(4), successive periods agreeing to {tol:.0e})"),
        Method::Continuation => "continuation (harmonic balance, pseudo-arclength, Floquet stability)".into(),
    }
}

/// Largest transmissibility of `(frequency, transmissibility)` pairs and its frequency;
/// `(0, 0)` when there is none.
pub(super) fn peak(points: impl Iterator<Item = (f64, Option<f64>)>) -> (f64, f64) {
    points.fold((0.0, 0.0), |b, (f, t)| match t {
        Some(t) if t > b.0 => (t, f),
        _ => b,
    })
}

/// `"10 mm up: peak 2.31 at 1.12 Hz (67 cpm)"`: one curve's peak in the summary.
pub(super) fn peak_text(
    base_amplitude_m: f64,
    sweep: Option<SweepDirection>,
    (t, f): (f64, f64),
) -> String {
    format!(
        "{} {}: peak {t:.2} at {f:.2} Hz ({:.0} cpm)",
        mm(base_amplitude_m),
        sweep_name(sweep),
        60.0 * f
    )
}

pub(super) fn mm(x: f64) -> String {
    format!("{:.0} mm", x * 1e3)
}

/// Whether a point's numbers are quoted as a steady-state peak: a period-1 steady state that
/// Floquet does not mark unstable.
pub(super) fn quotable(outcome: PointOutcome, stable: Option<bool>) -> bool {
    outcome == PointOutcome::Converged && stable != Some(false)
}

fn isolator_text(r: &IsolatorResult) -> (String, Vec<String>, Vec<Plot>) {
    (isolator_summary(r), isolator_warnings(r), isolator_plots(r))
}

/// The isolator's summary paragraph: the model and method, each curve's peak, the linear
/// reference's peak, the jumps and the outcome counts.
fn isolator_summary(r: &IsolatorResult) -> String {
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
    format!(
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
    )
}

fn cabin_text(r: &CabinResult, cabin: &Cabin) -> (String, Vec<String>, Vec<Plot>) {
    (
        cabin_summary(r, cabin),
        cabin_warnings(r, cabin),
        cabin_plots(r),
    )
}

/// The cabin's summary paragraph: the model and method, each curve's peak in the excited DOF
/// and the outcome counts.
fn cabin_summary(r: &CabinResult, cabin: &Cabin) -> String {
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
    format!(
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
    )
}
