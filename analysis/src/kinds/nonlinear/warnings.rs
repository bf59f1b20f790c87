//! The warnings of a `nonlinear_transmissibility` report: unfinished continuation curves,
//! points short of a steady state or past the stroke, stability changes and motion that is
//! not period-1.

use super::present::{mm, sweep_name};
use super::{BifurcationReport, CabinResult, IsolatorResult, Method, OutcomeCounts};
use crate::cabin::Cabin;
use crate::nonlinear::continuation::{BifurcationKind, CurveOutcome};
use crate::nonlinear::model::PointOutcome;
use crate::nonlinear::time_domain::SweepDirection;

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

/// The isolator's warnings: unfinished continuation curves, points that did not converge or
/// ran past the stroke, end stops, then stability and motion.
pub(super) fn isolator_warnings(r: &IsolatorResult) -> Vec<String> {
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
    warnings.extend(isolator_motion_warnings(r));
    warnings
}

/// [`stability_and_motion_warnings`] of the isolator's curves.
fn isolator_motion_warnings(r: &IsolatorResult) -> Vec<String> {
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
    stability_and_motion_warnings(&r.bifurcations, &unstable, &sub, &nonp, &r.outcomes, single)
}

/// The cabin's warnings: the cabin's own, unfinished continuation curves, points that did not
/// converge or exceeded a mount's stroke, then stability and motion.
pub(super) fn cabin_warnings(r: &CabinResult, cabin: &Cabin) -> Vec<String> {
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
    warnings.extend(cabin_motion_warnings(r));
    warnings
}

/// [`stability_and_motion_warnings`] of the cabin's curves (subharmonics in the excited DOF).
fn cabin_motion_warnings(r: &CabinResult) -> Vec<String> {
    let dof = r.base_direction.dof();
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
    stability_and_motion_warnings(&r.bifurcations, &unstable, &sub, &nonp, &r.outcomes, single)
}

/// Whether a time-domain job swept one way only (then no hysteresis, so no jumps, can be
/// told; the warnings say so).
fn single_sweep_direction<P>(curves: &[super::Curve<P>]) -> bool {
    curves.iter().any(|c| c.method == Method::TimeDomain)
        && !(curves.iter().any(|c| c.sweep == Some(SweepDirection::Up))
            && curves.iter().any(|c| c.sweep == Some(SweepDirection::Down)))
}
