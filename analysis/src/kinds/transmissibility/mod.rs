//! The `transmissibility` kind: `{"cabin": {...}, "frequencies_hz": [...] | {start, stop,
//! points, spacing}}` → H, G and the named points on the grid, with summary, warnings and the
//! line charts. The numbers are `crate::frf`'s.

use serde::Deserialize;
use serde_json::Value;

use super::{AnalysisKind, Presentation, Reference};
use crate::cabin::{Cabin, MountStiffness};
use crate::dof::{AXIS_NAMES, DOF_NAMES};
use crate::error::InputError;
use crate::frf::{self, TransmissibilityOutputs, TransmissibilityResult};
use crate::grid::FrequencyGrid;
use crate::plot::{BodeChart, Curve, LineChart, Plot, Scale};
use crate::stats::min_max;
use crate::{AnalysisError, Control};

/// The `transmissibility` analysis kind.
#[derive(Debug, Clone, Copy, Default)]
pub struct TransmissibilityKind;

/// Input of `transmissibility`: the cabin and the frequencies of the transfer functions.
#[derive(Debug, Clone, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct TransmissibilityRequest {
    #[cfg_attr(feature = "openapi", schema(value_type = crate::cabin::CabinSpec))]
    pub cabin: Value,
    /// Frequencies [Hz]: a list, or `{start, stop, points, spacing}`.
    #[cfg_attr(feature = "openapi", schema(value_type = crate::grid::GridSpec))]
    pub frequencies_hz: Value,
    /// What the report holds beside the 6×6 transmissibility H (always there): by default the
    /// named points and not the compliance G.
    #[serde(default)]
    pub outputs: TransmissibilityOutputs,
}

/// A validated `transmissibility` input.
#[derive(Debug, Clone)]
pub struct TransmissibilityInput {
    /// A cabin whose stiffness restrains all six DOFs.
    pub cabin: Cabin,
    pub grid: FrequencyGrid,
    pub outputs: TransmissibilityOutputs,
}

impl AnalysisKind for TransmissibilityKind {
    type Request = TransmissibilityRequest;
    type Input = TransmissibilityInput;
    type Output = TransmissibilityResult;
    type Result = TransmissibilityResult;
    const REFERENCES: &'static [Reference] = &[Reference::Cabin];

    /// Parses the cabin and the grid (both checked, so every problem is named in one pass).
    fn parse(i: TransmissibilityRequest) -> Result<TransmissibilityInput, InputError> {
        let cabin = Cabin::from_json(&i.cabin, "/cabin");
        let grid = FrequencyGrid::parse(&i.frequencies_hz, "/frequencies_hz");
        match (cabin, grid) {
            (Ok(cabin), Ok(grid)) => {
                // A mechanism has no transfer function at 0 Hz and no static equilibrium:
                // reject it here, naming the free DOFs, rather than reporting singular points.
                crate::modal::solve_cabin(&cabin, "/cabin")?;
                Ok(TransmissibilityInput {
                    cabin,
                    grid,
                    outputs: i.outputs,
                })
            }
            (Err(mut a), Err(b)) => {
                a.errors.extend(b.errors);
                Err(a)
            }
            (Err(e), _) | (_, Err(e)) => Err(e),
        }
    }

    fn compute(
        input: &TransmissibilityInput,
        ctl: &dyn Control,
    ) -> Result<TransmissibilityResult, AnalysisError> {
        frf::analyse(&input.cabin, input.grid.as_slice(), input.outputs, ctl).map(|(r, _)| r)
    }

    /// The derived serialisation, in three parts on rayon threads: H, G (when asked for) and
    /// the named points are each about a third of the full result's numbers (216,000 for 1,000
    /// frequencies and two points), so a free core takes what the other has not started.
    fn result_json(r: &TransmissibilityResult) -> Vec<u8> {
        use super::put_json as put;
        // ~20 bytes a number: 72 numbers a frequency in H or G, 36 a point.
        let n = r.frequencies_hz.len();
        let (mut json, (g, points)) = rayon::join(
            || {
                let mut a = Vec::with_capacity(64 + n * 72 * 21);
                a.extend_from_slice(b"{\"frequencies_hz\":");
                put(&mut a, &r.frequencies_hz);
                a.extend_from_slice(b",\"transmissibility\":");
                put(&mut a, &r.transmissibility);
                a
            },
            || {
                rayon::join(
                    || {
                        let g_numbers = if r.compliance.is_some() { n * 72 } else { 0 };
                        let mut b = Vec::with_capacity(64 + g_numbers * 21);
                        b.extend_from_slice(b",\"compliance\":");
                        put(&mut b, &r.compliance);
                        b
                    },
                    || {
                        let mut c = Vec::with_capacity(1024 + n * r.points.len() * 36 * 21);
                        c.extend_from_slice(b",\"points\":");
                        put(&mut c, &r.points);
                        c.extend_from_slice(b",\"peaks\":");
                        put(&mut c, &r.peaks);
                        c.extend_from_slice(b",\"singular_frequencies_hz\":");
                        put(&mut c, &r.singular_frequencies_hz);
                        c.extend_from_slice(b",\"method\":");
                        put(&mut c, &r.method);
                        c.push(b'}');
                        c
                    },
                )
            },
        );
        json.reserve_exact(g.len() + points.len());
        json.extend_from_slice(&g);
        json.extend_from_slice(&points);
        json
    }

    fn present(input: &TransmissibilityInput, result: &TransmissibilityResult) -> Presentation {
        let cabin = &input.cabin;
        let mut warnings = cabin.warnings().to_vec();
        // Extrapolation counts where the system was solved (singular rows have no numbers).
        let extrapolated = result
            .frequencies_hz
            .iter()
            .zip(&result.transmissibility.magnitude)
            .any(|(f, m)| m.is_some() && frf::extrapolated_at(cabin, *f));
        if extrapolated {
            warnings.push(
                "some frequencies lie outside a mount's dynamic-stiffness table: the end values were held constant there (extrapolated mount data)"
                    .into(),
            );
        }
        if !result.singular_frequencies_hz.is_empty() {
            warnings.push(format!(
                "the dynamic stiffness matrix is singular at {} frequencies (undamped resonance, e.g. {} Hz): those rows are null — add damping or move the grid point",
                result.singular_frequencies_hz.len(),
                result.singular_frequencies_hz[0]
            ));
        }
        let damped = cabin.damping_matrix().iter().any(|x| *x != 0.0)
            || cabin.modal_damping_ratio().is_some_and(|z| z > 0.0)
            || cabin.mounts().iter().any(|m| {
                m.loss_factor.iter().any(|e| *e > 0.0)
                    || matches!(&m.stiffness, MountStiffness::Table(t) if t.loss_factor.iter().flatten().any(|e| *e > 0.0))
            });
        if !damped {
            warnings.push(
                "no damping given: resonance peaks are limited only by the frequency grid".into(),
            );
        }
        let mut summary = summary(cabin, result);
        if let Some(note) = linearised_nsm_note(cabin, result) {
            summary.push(' ');
            summary.push_str(&note.0);
            warnings.push(note.1);
        }
        Presentation {
            summary,
            plots: plots(result),
            warnings,
        }
    }
}

/// For a cabin with NSM mounts: the linear transfer functions take each NSM at its k(0)
/// (docs/design.md, Negative stiffness mechanism), which holds only while the mounts stay in
/// the mechanism's linear range — |k(z) − k(0)| ≤ 10 % k(0), the sizing's linear range. The
/// deck heave amplitude up to which that holds is estimated from the largest relative
/// vertical deflection of any NSM mount per unit heave, `max_f |t_z (H(f) − I) e_heave|`.
/// Returns the summary sentence and the warning.
fn linearised_nsm_note(cabin: &Cabin, r: &TransmissibilityResult) -> Option<(String, String)> {
    use crate::nsm::SpringPreloadedNsm;
    let mut z_lin = f64::INFINITY;
    let mut any = false;
    for m in cabin.mounts() {
        let Some(p) = &m.nsm else { continue };
        any = true;
        let nsm = SpringPreloadedNsm {
            main_stiffness_n_per_m: p.main_stiffness_n_per_m,
            secondary_stiffness_n_per_m: p.secondary_stiffness_n_per_m,
            bar_length_m: p.bar_length_m,
            preload_compression_m: p.preload_compression_m,
        };
        let k0 = nsm.stiffness_at_zero_n_per_m();
        let out = |z: f64| {
            nsm.total_stiffness_n_per_m(z)
                .is_none_or(|k| (k - k0).abs() > 0.1 * k0.abs())
        };
        // First |z| leaving the band: scan, then bisect.
        let l = p.bar_length_m;
        let n = 1000;
        let mut edge = l;
        for i in 1..=n {
            let z = l * i as f64 / n as f64 * (1.0 - 1e-12);
            if out(z) {
                let (mut lo, mut hi) = (l * (i - 1) as f64 / n as f64, z);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if out(mid) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                edge = lo;
                break;
            }
        }
        z_lin = z_lin.min(edge);
    }
    if !any {
        return None;
    }
    // Largest relative vertical deflection of an NSM mount per unit deck heave.
    let mut rel_max = 0.0f64;
    for (mag, ph) in r
        .transmissibility
        .magnitude
        .iter()
        .zip(&r.transmissibility.phase_deg)
    {
        let (Some(mag), Some(ph)) = (mag, ph) else {
            continue;
        };
        for m in cabin.mounts().iter().filter(|m| m.nsm.is_some()) {
            let mut u = nalgebra::Complex::new(0.0, 0.0);
            for i in 0..6 {
                let h = nalgebra::Complex::from_polar(mag[i][2], ph[i][2].to_radians());
                let rel = if i == 2 { h - 1.0 } else { h };
                u += rel * m.transform[(2, i)];
            }
            rel_max = rel_max.max(u.norm());
        }
    }
    let a_max = (rel_max > 0.0).then(|| z_lin / rel_max);
    let holds = match a_max {
        Some(a) => format!(
            "up to a deck heave of about ±{:.1} mm on this grid (largest relative NSM deflection {:.2} × the heave)",
            a * 1e3,
            rel_max
        ),
        None => "for small motion".into(),
    };
    Some((
        format!(
            "NSM mounts are linearised at k(0): these curves hold while the mounts stay within their linear range ±{:.1} mm, i.e. {holds}; isolation above that is not confirmed here — run `nonlinear_transmissibility` for the deck motion expected.",
            z_lin * 1e3
        ),
        format!(
            "the NSM mounts enter at their small-deflection stiffness k(0) (thesis eq. 72): the transfer functions are valid only while every NSM deflects less than its linear range ±{:.1} mm (|k(z) − k(0)| ≤ 10 %), {holds}; larger motion stiffens the mechanism, moves the resonance up and can jump between branches — only the nonlinear analysis (`nonlinear_transmissibility`) confirms isolation there",
            z_lin * 1e3
        ),
    ))
}

fn summary(cabin: &Cabin, r: &TransmissibilityResult) -> String {
    let f = &r.frequencies_hz;
    let (lo, hi) = min_max(f.iter().copied());
    let peaks: Vec<String> = r
        .peaks
        .iter()
        .take(3)
        .map(|p| format!("{} {:.2} at {:.2} Hz", p.dof, p.magnitude, p.frequency_hz))
        .collect();
    let iso: Vec<String> = r
        .peaks
        .iter()
        .take(3)
        .map(|p| match p.isolation_from_hz {
            Some(x) => format!("{} above {:.2} Hz", p.dof, x),
            None => format!("{} not within the grid", p.dof),
        })
        .collect();
    let mut s = format!(
        "Transmissibility of {} on {} mounts at {} frequencies, {:.3}–{:.3} Hz. Largest translational amplification (diagonal |H|): {}. Isolation (|H| < 1): {}.",
        cabin.name().unwrap_or("the cabin"),
        cabin.mounts().len(),
        f.len(),
        lo,
        hi,
        peaks.join(", "),
        iso.join(", ")
    );
    for p in &r.points {
        // Vertical response of the point to vertical deck motion: what the dredge master feels.
        let best = p
            .magnitude
            .iter()
            .enumerate()
            .filter_map(|(k, m)| m.map(|m| (k, m[2][2])))
            .fold(None, |b: Option<(usize, f64)>, (k, v)| {
                if b.is_none_or(|(_, bv)| v > bv) {
                    Some((k, v))
                } else {
                    b
                }
            });
        if let Some((k, v)) = best {
            s.push_str(&format!(
                " At `{}` the vertical response to heave peaks at {:.2} ({:.2} Hz).",
                p.name, v, f[k]
            ));
        }
    }
    s
}

/// The cross terms drawn: the rocking couplings surge ↔ pitch and sway ↔ roll, `(response,
/// base)` DOF indices. Mounts below (or above) the CoG couple a horizontal translation with
/// the rotation about the other horizontal axis (docs/design.md, Conventions), and these are
/// the couplings that shift and split the horizontal resonances (thesis §2.1).
const CROSS_TERMS: [(usize, usize); 4] = [(0, 4), (4, 0), (1, 3), (3, 1)];

/// A cross term whose largest magnitude is below this (SI: 1 nm per rad, 1 nrad per m) is an
/// exact zero of a decoupled cabin up to round-off: not drawn.
const CROSS_TERM_FLOOR: f64 = 1e-9;

/// The heave–rotation cross terms drawn where they are real, `(response, base)` pairs: heave
/// ↔ pitch, coupled by a CoG off the mounts' elastic centre in x, and heave ↔ roll, by an
/// offset in y (the heave stiffness then acts through a lever arm about the CoG: `K_heave,pitch
/// = −Σ k_z (x_i − x_cog)`; docs/design.md, Conventions).
pub const HEAVE_ROTATION_TERMS: [[(usize, usize); 2]; 2] = [[(2, 4), (4, 2)], [(2, 3), (3, 2)]];

/// A heave–rotation pair is drawn when its coupling ratio `max_f √(|H_ij H_ji| / |H_ii H_jj|)`
/// exceeds this. The ratio is dimensionless (`H_ij` in m/rad times `H_ji` in rad/m) and
/// relative to the diagonal; a cabin whose CoG sits on the elastic centre gives exactly 0 or
/// round-off (< 1e-12, tests/plots.rs), while a real offset gives a ratio of the order of the
/// offset over the mounts' half-spread (0.68 measured for 0.3 m over 1.5 m): the threshold sits
/// far above round-off and below any coupling an engineer would read.
pub const HEAVE_ROTATION_COUPLING_MIN: f64 = 1e-6;

/// The coupling ratio of the pair `(i, j)`/`(j, i)` over the grid (see
/// [`HEAVE_ROTATION_COUPLING_MIN`]); 0 where nothing is known (singular rows are skipped).
pub fn coupling_ratio(h: &frf::MatrixSeries, (i, j): (usize, usize)) -> f64 {
    h.magnitude
        .iter()
        .flatten()
        .filter_map(|m| {
            let diag = m[i][i] * m[j][j];
            (diag > 0.0).then(|| (m[i][j] * m[j][i] / diag).sqrt())
        })
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max)
}

/// The heave–rotation cross terms of `r` worth drawing, `(response, base)`, in the order of
/// [`HEAVE_ROTATION_TERMS`]: both terms of every pair whose coupling is real.
pub fn heave_rotation_terms(r: &TransmissibilityResult) -> Vec<(usize, usize)> {
    HEAVE_ROTATION_TERMS
        .iter()
        .filter(|pair| coupling_ratio(&r.transmissibility, pair[0]) > HEAVE_ROTATION_COUPLING_MIN)
        .flatten()
        .copied()
        .collect()
}

/// Magnitudes below this fraction of their curve's largest are round-off of an exact zero
/// (e.g. a coupling that vanishes at one frequency); on a log axis they would stretch the
/// domain over decades of noise, so they are not drawn (the numbers stay in `result`).
const ROUND_OFF_FRACTION: f64 = 1e-12;

/// Magnitude and phase curves of one entry `(i, j)` of a 6×6 series.
fn entry_curves<const R: usize>(
    label: String,
    magnitude: &[Option<[[f64; 6]; R]>],
    phase_deg: &[Option<[[f64; 6]; R]>],
    (i, j): (usize, usize),
) -> (Curve, Curve) {
    let peak = magnitude
        .iter()
        .flatten()
        .map(|m| m[i][j])
        .fold(0.0, f64::max);
    let m: Vec<Option<f64>> = magnitude
        .iter()
        .map(|m| {
            m.map(|m| m[i][j])
                .filter(|v| *v >= ROUND_OFF_FRACTION * peak)
        })
        .collect();
    let p: Vec<Option<f64>> = phase_deg.iter().map(|p| p.map(|p| p[i][j])).collect();
    (
        Curve {
            label: label.clone(),
            values: m,
        },
        Curve { label, values: p },
    )
}

fn plots(r: &TransmissibilityResult) -> Vec<Plot> {
    let f = &r.frequencies_hz;
    let x_scale = frequency_scale(f);
    let h = &r.transmissibility;
    let diagonal = (0..6)
        .map(|i| entry_curves(DOF_NAMES[i].into(), &h.magnitude, &h.phase_deg, (i, i)))
        .collect();
    let mut out = vec![bode_plot(
        f,
        x_scale,
        "transmissibility_diagonal",
        "Transmissibility H_ii (base DOF → same cabin DOF): magnitude and phase",
        "|H_ii| [-]",
        diagonal,
    )];
    let cross: Vec<(Curve, Curve)> = CROSS_TERMS
        .iter()
        .map(|&ij| cross_term_curves(h, ij))
        .filter(|(m, _)| m.values.iter().flatten().any(|v| *v > CROSS_TERM_FLOOR))
        .collect();
    if !cross.is_empty() {
        out.push(bode_plot(
            f,
            x_scale,
            "transmissibility_cross",
            "Transmissibility cross terms H_ij, rocking couplings (surge ↔ pitch, sway ↔ roll)",
            "|H_ij| [m/rad, rad/m]",
            cross,
        ));
    }
    let heave_rotation: Vec<(Curve, Curve)> = heave_rotation_terms(r)
        .into_iter()
        .map(|ij| cross_term_curves(h, ij))
        .collect();
    if !heave_rotation.is_empty() {
        out.push(bode_plot(
            f,
            x_scale,
            "transmissibility_heave_rotation",
            "Transmissibility cross terms H_ij, heave ↔ rotation (CoG off the mounts' elastic centre: x offset heave ↔ pitch, y offset heave ↔ roll)",
            "|H_ij| [m/rad, rad/m]",
            heave_rotation,
        ));
    }
    if let Some(g) = &r.compliance {
        out.push(compliance_plot(&r.frequencies_hz, g, x_scale));
    }
    if !r.points.is_empty() {
        out.push(points_plot(r, x_scale));
    }
    out
}

/// Log frequency axis unless the grid holds 0 Hz (or below), which a log axis cannot place.
fn frequency_scale(f: &[f64]) -> Scale {
    if f.iter().all(|x| *x > 0.0) {
        Scale::Log
    } else {
        Scale::Linear
    }
}

/// A magnitude-and-phase chart over the frequencies `f` of the `(magnitude, phase)` pairs.
fn bode_plot(
    f: &[f64],
    x_scale: Scale,
    name: &str,
    title: &str,
    magnitude_title: &str,
    entries: Vec<(Curve, Curve)>,
) -> Plot {
    let (m, p): (Vec<Curve>, Vec<Curve>) = entries.into_iter().unzip();
    BodeChart {
        name,
        title,
        x_title: "frequency [Hz]",
        magnitude_title,
        x_scale,
    }
    .build(f, &m, &p)
}

/// The curves of the cross term `H_ij`, labelled response ← base.
fn cross_term_curves(h: &frf::MatrixSeries, (i, j): (usize, usize)) -> (Curve, Curve) {
    entry_curves(
        format!("{} ← base {}", DOF_NAMES[i], DOF_NAMES[j]),
        &h.magnitude,
        &h.phase_deg,
        (i, j),
    )
}

/// |G_ii| of the three translations (the rotations' compliances are not drawn).
fn compliance_plot(f: &[f64], g: &frf::MatrixSeries, x_scale: Scale) -> Plot {
    let compliance: Vec<Curve> = (0..3)
        .map(|i| entry_curves(DOF_NAMES[i].into(), &g.magnitude, &g.phase_deg, (i, i)).0)
        .collect();
    LineChart {
        name: "compliance_translational",
        title: "Compliance |G_ii|, translations",
        x_title: "frequency [Hz]",
        y_title: "|G_ii| [m/N]",
        x_scale,
        y_scale: Scale::Log,
    }
    .build(f, &compliance)
}

/// Each named point's translation per unit base translation on the same axis.
fn points_plot(r: &TransmissibilityResult, x_scale: Scale) -> Plot {
    let entries = r
        .points
        .iter()
        .flat_map(|p| {
            (0..3).map(move |axis| {
                entry_curves(
                    format!("{} {} / base {}", p.name, AXIS_NAMES[axis], DOF_NAMES[axis]),
                    &p.magnitude,
                    &p.phase_deg,
                    (axis, axis),
                )
            })
        })
        .collect();
    bode_plot(
        &r.frequencies_hz,
        x_scale,
        "points_transmissibility",
        "Named points: translation per unit base translation (same axis), magnitude and phase",
        "|u / q_b| [-]",
        entries,
    )
}
