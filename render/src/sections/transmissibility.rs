//! The `transmissibility` section of the printable page.

use std::fmt::Write;

use analysis::dof::{AXIS_NAMES, DOF_NAMES};

use super::{figure, table, v3, Section};
use crate::fmt::{esc, opt, sig};
use crate::plots::{self, colour, Axis, Chart, Line, Stroke};
use analysis::frf::TransmissibilityResult;

impl Section for TransmissibilityResult {
    fn section(&self, out: &mut String) {
        transmissibility(out, self)
    }
}

/// The whole section: the peaks, the singular frequencies, then the Bode figures.
fn transmissibility(out: &mut String, r: &TransmissibilityResult) {
    peaks_table(out, r);
    singular_line(out, r);
    diagonal_bode(out, r);
    sway_roll_surge_pitch(out, r);
    heave_rotation(out, r);
    for p in &r.points {
        point_figure(out, r, p);
    }
}

/// One curve over the frequency grid from the value at each grid index (`None`: a gap).
fn series(f: &[f64], get: &dyn Fn(usize) -> Option<f64>) -> Vec<Option<(f64, f64)>> {
    (0..f.len()).map(|k| get(k).map(|y| (f[k], y))).collect()
}

/// The resonance peak of each diagonal term and where isolation starts.
fn peaks_table(out: &mut String, r: &TransmissibilityResult) {
    let rows: Vec<Vec<String>> = r
        .peaks
        .iter()
        .map(|p| {
            vec![
                esc(&p.dof).to_string(),
                sig(p.frequency_hz, 4),
                sig(p.magnitude, 4),
                opt(p.isolation_from_hz, 4),
            ]
        })
        .collect();
    table(
        out,
        "Resonance peaks of the diagonal transmissibility",
        &[
            "DOF",
            "Peak at [Hz]",
            "|H_ii| at peak",
            "Isolation from [Hz]",
        ],
        &rows,
        &[0],
    );
}

/// The singular frequencies left out of the plots (nothing when there is none).
fn singular_line(out: &mut String, r: &TransmissibilityResult) {
    if !r.singular_frequencies_hz.is_empty() {
        let list: Vec<String> = r
            .singular_frequencies_hz
            .iter()
            .map(|f| sig(*f, 4))
            .collect();
        let _ = write!(
            out,
            "<p>Singular (undamped resonance, left out of the plots): {} Hz.</p>",
            list.join(", ")
        );
    }
}

/// Bode magnitude and phase figures of the six diagonal terms.
fn diagonal_bode(out: &mut String, r: &TransmissibilityResult) {
    let f = &r.frequencies_hz;
    let mut mag = Chart::new(
        "Transmissibility |H_ii| (diagonal)",
        Axis::log("frequency [Hz]"),
        Axis::log("|H_ii| [-]"),
    );
    let mut ph = Chart::new(
        "Phase of H_ii (diagonal)",
        Axis::log("frequency [Hz]"),
        Axis::lin("phase [deg]"),
    );
    for (i, d) in DOF_NAMES.iter().enumerate() {
        mag.lines.push(Line {
            name: d.to_string(),
            colour: colour(i),
            stroke: Stroke::Solid,
            points: series(f, &|k| r.transmissibility.magnitude[k].map(|m| m[i][i])),
        });
        ph.lines.push(Line {
            name: d.to_string(),
            colour: colour(i),
            stroke: Stroke::Solid,
            points: series(f, &|k| r.transmissibility.phase_deg[k].map(|m| m[i][i])),
        });
    }
    figure(out, plots::line_chart(&mag), "Bode magnitude of the diagonal terms: response in DOF i per unit base motion in DOF i; isolation where |H| < 1.");
    figure(
        out,
        plots::line_chart(&ph),
        "Bode phase of the diagonal terms (e^{+iΩt}: a lag is negative).",
    );
}

/// The classic couplings of a cabin on mounts below its CoG, sway–roll and surge–pitch: a
/// figure, or a line saying they are zero.
fn sway_roll_surge_pitch(out: &mut String, r: &TransmissibilityResult) {
    let f = &r.frequencies_hz;
    let mut cross = Chart::new(
        "Cross terms |H_ij|",
        Axis::log("frequency [Hz]"),
        Axis::log("|H_ij| [rad/m]"),
    );
    for (n, (i, j)) in [(3usize, 1usize), (4, 0)].into_iter().enumerate() {
        cross.lines.push(Line {
            name: format!("{} per {}", DOF_NAMES[i], DOF_NAMES[j]),
            colour: colour(n + 3),
            stroke: Stroke::Solid,
            points: series(f, &|k| r.transmissibility.magnitude[k].map(|m| m[i][j])),
        });
    }
    if cross
        .lines
        .iter()
        .flat_map(|l| &l.points)
        .any(|p| p.is_some_and(|(_, y)| y != 0.0))
    {
        figure(
            out,
            plots::line_chart(&cross),
            "Rotation per unit base translation: the sway–roll and surge–pitch couplings.",
        );
    } else {
        out.push_str("<p>Cross terms roll per sway and pitch per surge are zero at every frequency: those motions are decoupled in this cabin.</p>");
    }
}

/// Heave ↔ pitch and heave ↔ roll figures (magnitude, phase), where an off-centre CoG
/// couples them: the terms and the threshold are the Vega-Lite plots'
/// (`heave_rotation_terms`).
fn heave_rotation(out: &mut String, r: &TransmissibilityResult) {
    let f = &r.frequencies_hz;
    let terms = analysis::kinds::transmissibility::heave_rotation_terms(r);
    if !terms.is_empty() {
        let mut mag = Chart::new(
            "Heave–rotation cross terms |H_ij|",
            Axis::log("frequency [Hz]"),
            Axis::log("|H_ij| [m/rad, rad/m]"),
        );
        let mut ph = Chart::new(
            "Phase of the heave–rotation cross terms",
            Axis::log("frequency [Hz]"),
            Axis::lin("phase [deg]"),
        );
        for (n, &(i, j)) in terms.iter().enumerate() {
            let name = format!("{} per base {}", DOF_NAMES[i], DOF_NAMES[j]);
            mag.lines.push(Line {
                name: name.clone(),
                colour: colour(n),
                stroke: Stroke::Solid,
                points: series(f, &|k| r.transmissibility.magnitude[k].map(|m| m[i][j])),
            });
            ph.lines.push(Line {
                name,
                colour: colour(n),
                stroke: Stroke::Solid,
                points: series(f, &|k| r.transmissibility.phase_deg[k].map(|m| m[i][j])),
            });
        }
        figure(
            out,
            plots::line_chart(&mag),
            &format!("Bode magnitude of the heave–rotation couplings of a CoG off the mounts' elastic centre (x offset: heave–pitch, y offset: heave–roll); drawn where the coupling ratio √(|H_ij H_ji| / |H_ii H_jj|) exceeds {:e} somewhere on the grid.", analysis::kinds::transmissibility::HEAVE_ROTATION_COUPLING_MIN),
        );
        figure(
            out,
            plots::line_chart(&ph),
            "Bode phase of the heave–rotation cross terms (e^{+iΩt}: a lag is negative).",
        );
    }
}

/// One named point's figure: the transmissibility of each axis for base motion along it.
fn point_figure(out: &mut String, r: &TransmissibilityResult, p: &analysis::frf::PointSeries) {
    let f = &r.frequencies_hz;
    let mut c = Chart::new(
        &format!("Point {}: translation per unit base translation", p.name),
        Axis::log("frequency [Hz]"),
        Axis::log("|u_a| per unit base motion in a [-]"),
    );
    for (a, ax) in AXIS_NAMES.iter().enumerate() {
        c.lines.push(Line {
            name: format!("{ax} per base {}", DOF_NAMES[a]),
            colour: colour(a),
            stroke: Stroke::Solid,
            points: series(f, &|k| p.magnitude[k].map(|m| m[a][a])),
        });
    }
    figure(
        out,
        plots::line_chart(&c),
        &format!(
            "Named point {} at ({}) m: transmissibility of each axis for base motion along that axis.",
            p.name,
            v3(&p.position_m, 3)
        ),
    );
}
