//! The `nonlinear` section of the printable page.

use std::fmt::Write;

use analysis::dof::DOF_NAMES;

use super::{figure, table, Section};
use crate::fmt::{esc, opt, sig};
use crate::plots::{self, colour, Axis, Chart, Line, Stroke};
use analysis::kinds::nonlinear::{CabinResult, IsolatorResult, NonlinearTransmissibilityResult};
use analysis::nonlinear::model::PointOutcome;

impl Section for NonlinearTransmissibilityResult {
    fn section(&self, out: &mut String) {
        match self {
            NonlinearTransmissibilityResult::Isolator(r) => nonlinear_isolator(out, r),
            NonlinearTransmissibilityResult::Cabin(r) => nonlinear_cabin(out, r),
        }
    }
}

/// A nonlinear curve's legend name: its base amplitude and how it was computed.
fn curve_label(
    base_amplitude_m: f64,
    sweep: Option<analysis::nonlinear::time_domain::SweepDirection>,
) -> String {
    format!(
        "A {} mm {}",
        sig(base_amplitude_m * 1e3, 3),
        sweep_label(sweep)
    )
}

fn sweep_label(s: Option<analysis::nonlinear::time_domain::SweepDirection>) -> &'static str {
    use analysis::nonlinear::time_domain::SweepDirection;
    match s {
        Some(SweepDirection::Up) => "up",
        Some(SweepDirection::Down) => "down",
        None => "continuation",
    }
}

/// Splits one curve into the branches the thesis draws apart (Fig. 4-21): stable period-1
/// points (solid), unstable ones (dashed), and points that are not period-1 steady states
/// (crosses, never joined into the curve). `y` reads a point's value, `state` its
/// `(outcome, stable)`.
fn branches<P>(
    name: &str,
    col: plotters::style::RGBColor,
    pts: &[P],
    f: impl Fn(&P) -> f64,
    y: impl Fn(&P) -> Option<f64>,
    state: impl Fn(&P) -> (PointOutcome, Option<bool>),
) -> Vec<Line> {
    let mut stable = Vec::with_capacity(pts.len());
    let mut unstable = Vec::with_capacity(pts.len());
    let mut other = Vec::new();
    for p in pts {
        let v = y(p).map(|v| (f(p), v));
        match state(p) {
            (PointOutcome::Converged, Some(false)) => {
                stable.push(None);
                unstable.push(v);
            }
            (PointOutcome::Converged, _) => {
                stable.push(v);
                unstable.push(None);
            }
            _ => {
                stable.push(None);
                unstable.push(None);
                other.push(v);
            }
        }
    }
    let mut lines = vec![Line {
        name: name.to_string(),
        colour: col,
        stroke: Stroke::Solid,
        points: stable,
    }];
    if unstable.iter().any(Option::is_some) {
        lines.push(Line {
            name: format!("{name}, unstable"),
            colour: col,
            stroke: Stroke::Dashed,
            points: unstable,
        });
    }
    if other.iter().any(Option::is_some) {
        lines.push(Line {
            name: format!("{name}, not period-1"),
            colour: col,
            stroke: Stroke::Crosses,
            points: other,
        });
    }
    lines
}

fn outcomes_table(out: &mut String, o: &analysis::kinds::nonlinear::OutcomeCounts) {
    table(
        out,
        "Point outcomes",
        &[
            "Converged",
            "Not converged",
            "Stroke exceeded",
            "Subharmonic",
            "Non-periodic",
            "Total",
        ],
        &[vec![
            o.converged.to_string(),
            o.not_converged.to_string(),
            o.stroke_exceeded.to_string(),
            o.subharmonic.to_string(),
            o.non_periodic.to_string(),
            o.total().to_string(),
        ]],
        &[],
    );
}

fn folds_table(out: &mut String, folds: &[analysis::kinds::nonlinear::FoldReport]) {
    if folds.is_empty() {
        out.push_str("<p>No jumps or folds.</p>");
        return;
    }
    let rows: Vec<Vec<String>> = folds
        .iter()
        .map(|j| {
            let kind = serde_json::to_value(j.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            vec![
                sig(j.base_amplitude_m * 1e3, 3),
                sweep_label(j.sweep).into(),
                esc(&kind).to_string(),
                sig(j.frequency_hz, 4),
                sig(j.response_amplitude_m * 1e3, 4),
                opt(j.next_frequency_hz, 4),
                opt(j.next_response_amplitude_m.map(|x| x * 1e3), 4),
            ]
        })
        .collect();
    table(
        out,
        "Jumps and folds",
        &[
            "A [mm]",
            "Sweep",
            "Kind",
            "f [Hz]",
            "Response [mm]",
            "Next f [Hz]",
            "Next response [mm]",
        ],
        &rows,
        &[1, 2],
    );
}

/// The folds and jumps as black dots on a transmissibility chart (amplitude over base
/// amplitude, the excited DOF's).
fn fold_marks(c: &mut Chart, folds: &[analysis::kinds::nonlinear::FoldReport]) {
    let points: Vec<_> = folds
        .iter()
        .map(|j| Some((j.frequency_hz, j.response_amplitude_m / j.base_amplitude_m)))
        .collect();
    if !points.is_empty() {
        c.lines.push(Line {
            name: "jump / fold".into(),
            colour: plotters::style::RGBColor(0, 0, 0),
            stroke: Stroke::Dots,
            points,
        });
    }
}

fn nonlinear_isolator(out: &mut String, r: &IsolatorResult) {
    table(
        out,
        "Isolator",
        &["Quantity", "Value"],
        &[
            vec!["k(0) [N/m]".into(), sig(r.stiffness_at_zero_n_per_m, 4)],
            vec![
                "Linearised natural frequency [Hz]".into(),
                sig(r.natural_frequency_hz, 4),
            ],
            vec!["Damping [N·s/m]".into(), sig(r.damping_n_s_per_m, 4)],
            vec!["Damping ratio".into(), sig(r.damping_ratio, 3)],
            vec!["Stroke limit [m]".into(), sig(r.stroke_limit_m, 4)],
            vec!["Steady-state tolerance".into(), sig(r.steady_tolerance, 2)],
        ],
        &[0],
    );
    outcomes_table(out, &r.outcomes);
    folds_table(out, &r.folds);
    let mut c = Chart::new(
        "Nonlinear transmissibility per base amplitude (thesis Fig. 4-21)",
        Axis::log("frequency [Hz]"),
        Axis::log("transmissibility |z|/A [-]"),
    );
    for (i, cv) in r.curves.iter().enumerate() {
        let name = curve_label(cv.base_amplitude_m, cv.sweep);
        c.lines.extend(branches(
            &name,
            colour(i),
            &cv.points,
            |p| p.frequency_hz,
            |p| p.transmissibility,
            |p| (p.outcome, p.stable),
        ));
    }
    c.lines.push(Line {
        name: "linear, k(0)".into(),
        colour: plotters::style::RGBColor(120, 120, 120),
        stroke: Stroke::Dashed,
        points: r
            .linear_reference
            .iter()
            .map(|p| Some((p.frequency_hz, p.transmissibility)))
            .collect(),
    });
    fold_marks(&mut c, &r.folds);
    figure(out, plots::line_chart(&c), "Stable branches solid, unstable dashed, points that are not period-1 steady states as crosses (never joined into a curve); jumps and folds as black dots; the linear isolator with k(0) for reference.");
}

fn nonlinear_cabin(out: &mut String, r: &CabinResult) {
    let dir = r.base_direction.dof();
    let _ = write!(
        out,
        "<p>Base excitation in {}; NSM mounts: {}.</p>",
        DOF_NAMES[dir],
        r.nsm_mounts
            .iter()
            .zip(&r.stroke_limits_m)
            .map(|(n, s)| format!("{} (stroke ±{} m)", esc(n), sig(*s, 3)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    outcomes_table(out, &r.outcomes);
    folds_table(out, &r.folds);
    if !r.stroke_exceedances.is_empty() {
        let rows: Vec<Vec<String>> = r
            .stroke_exceedances
            .iter()
            .map(|s| {
                vec![
                    sig(s.base_amplitude_m * 1e3, 3),
                    sweep_label(s.sweep).into(),
                    sig(s.frequency_hz, 4),
                    esc(&s.mount).to_string(),
                ]
            })
            .collect();
        table(
            out,
            "Stroke exceeded",
            &["A [mm]", "Sweep", "f [Hz]", "Mount"],
            &rows,
            &[1, 3],
        );
    }
    let mut c = Chart::new(
        &format!(
            "Nonlinear transmissibility in {} per base amplitude",
            DOF_NAMES[dir]
        ),
        Axis::log("frequency [Hz]"),
        Axis::log(&format!("|{}| / A [-]", DOF_NAMES[dir])),
    );
    for (i, cv) in r.curves.iter().enumerate() {
        let name = curve_label(cv.base_amplitude_m, cv.sweep);
        c.lines.extend(branches(
            &name,
            colour(i),
            &cv.points,
            |p| p.frequency_hz,
            |p| p.transmissibility.map(|t| t[dir]),
            |p| (p.outcome, p.stable),
        ));
    }
    // The folds' and jumps' amplitudes are the excited DOF's: marked on this chart only.
    fold_marks(&mut c, &r.folds);
    figure(out, plots::line_chart(&c), "Stable branches solid, unstable dashed, points that are not period-1 steady states as crosses (never joined into a curve); jumps and folds of the excited DOF as black dots.");
    for (pi, name) in r.points.iter().enumerate() {
        let mut c = Chart::new(
            &format!("Point {name}: vertical amplitude"),
            Axis::log("frequency [Hz]"),
            Axis::log("|z| [mm]"),
        );
        for (i, cv) in r.curves.iter().enumerate() {
            let label = curve_label(cv.base_amplitude_m, cv.sweep);
            c.lines.extend(branches(
                &label,
                colour(i),
                &cv.points,
                |p| p.frequency_hz,
                |p| {
                    p.point_amplitude_m
                        .as_ref()
                        .and_then(|a| a.get(pi))
                        .map(|a| a[2] * 1e3)
                },
                |p| (p.outcome, p.stable),
            ));
        }
        figure(
            out,
            plots::line_chart(&c),
            &format!("Peak vertical motion of named point {name}."),
        );
    }
}
