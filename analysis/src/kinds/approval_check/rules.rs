//! The rules of `approval_check` at the nominal stiffness: the cabin's modes and the bands
//! checked, resonance margin, isolation, static deflection and NSM payload, and comfort.

use super::{Finding, Rules, Severity, Use, EDGE_TOLERANCE};
use crate::cabin::Cabin;
use crate::dof::DOF_NAMES;
use crate::error::InputError;
use crate::frf::LinearSystem;
use crate::kinds::response::{band_label, hz_ranges, ExcitationInput, ResponseResult};
use crate::nsm::Mechanism;
use crate::numerics::peak::{maximise, Maximum};
use crate::response::{Assessment, DeckInput};
use crate::spectra::{Band, Origin};
use crate::STANDARD_GRAVITY_M_PER_S2;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// Frequencies and dominant DOFs (by kinetic energy) of the cabin's modes.
pub(super) fn modes(cabin: &Cabin) -> Result<(Vec<f64>, Vec<String>), InputError> {
    let sol = crate::modal::solve_cabin(cabin, "/cabin")?;
    let m = cabin.mass_matrix();
    let f = sol.eigenvalues.iter().map(|l| l.sqrt() / TWO_PI).collect();
    let d = (0..6)
        .map(|r| {
            let e = crate::modal::kinetic_energy_percent(&m, &sol.shapes.column(r).into_owned());
            let dom = (0..6).max_by(|a, b| e[*a].total_cmp(&e[*b])).unwrap_or(0);
            DOF_NAMES[dom].to_string()
        })
        .collect();
    Ok((f, d))
}

/// A band the check judges, and whether its deck level is known.
#[derive(Debug, Clone)]
pub(super) struct CheckBand {
    pub band: Band,
    /// A tonal deck level is known (the source's amplitude, or a measured line).
    pub level: bool,
    /// A band of the vessel's sources or waves (the resonance rule's); a measured line is
    /// judged by its transmissibility only.
    pub vessel: bool,
}

/// Every band checked: the vessel's (`excitation::vessel_bands`, the list the excitation
/// view's windows come from), each marked with whether `inputs` give it a deck level, then
/// the measured lines with a level.
pub(super) fn check_bands(exc: &ExcitationInput, inputs: &[DeckInput]) -> Vec<CheckBand> {
    let with_level = |b: &Band| {
        inputs
            .iter()
            .any(|i| matches!(i, DeckInput::Tonal { band, level: Some(_), .. } if band == b))
    };
    let mut out: Vec<CheckBand> = exc
        .vessel
        .as_ref()
        .map(crate::excitation::vessel_bands)
        .unwrap_or_default()
        .into_iter()
        .map(|band| CheckBand {
            level: with_level(&band),
            band,
            vessel: true,
        })
        .collect();
    for i in inputs {
        if let DeckInput::Tonal {
            band,
            level: Some(_),
            ..
        } = i
        {
            if band.origin == Origin::Measured {
                out.push(CheckBand {
                    band: band.clone(),
                    level: true,
                    vessel: false,
                });
            }
        }
    }
    out
}

/// Signed distance of `f` from `[lo, hi]` relative to the nearer edge (0 inside) [%].
pub(super) fn margin_percent(f: f64, b: &Band) -> f64 {
    if f > b.max_hz {
        100.0 * (f / b.max_hz - 1.0)
    } else if f < b.min_hz {
        100.0 * (1.0 - f / b.min_hz)
    } else {
        0.0
    }
}

/// Whether `value` breaks "at least `limit`" (inclusive within [`EDGE_TOLERANCE`]).
pub(super) fn below(value: f64, limit: f64) -> bool {
    value < limit * (1.0 - EDGE_TOLERANCE)
}

/// Whether `value` breaks "at most `limit`" (inclusive within [`EDGE_TOLERANCE`]).
pub(super) fn above(value: f64, limit: f64) -> bool {
    value > limit * (1.0 + EDGE_TOLERANCE)
}

/// `value` to the fewest decimals (≥ `min_decimals`) that keep it apart from `limit` when
/// they differ by more than the edge tolerance, so a finding never reads "20.0 % … the
/// margin is 20 %".
pub(super) fn distinct(value: f64, limit: f64, min_decimals: usize) -> (String, String) {
    let mut d = min_decimals;
    while d < 9 && format!("{value:.d$}") == format!("{limit:.d$}") {
        d += 1;
    }
    let lim = if d == min_decimals {
        format!("{}", limit)
    } else {
        format!("{limit:.d$}")
    };
    (format!("{value:.d$}"), lim)
}

/// Resonance findings (errors only) of frequencies `f` against the vessel's bands: a mode
/// closer than `margin` to a band fails; one exactly at the margin passes.
pub(super) fn resonance(
    f: &[f64],
    dofs: &[String],
    bands: &[CheckBand],
    margin: f64,
) -> Vec<Finding> {
    let mut out = Vec::new();
    for (i, &fi) in f.iter().enumerate() {
        for b in bands.iter().filter(|b| b.vessel).map(|b| &b.band) {
            let mp = margin_percent(fi, b);
            if !below(mp, 100.0 * margin) {
                continue;
            }
            let (mps, lim) = distinct(mp, 100.0 * margin, 1);
            let where_ = if mp == 0.0 {
                "inside".to_string()
            } else {
                format!("{mps} % from")
            };
            let mut x = Finding::new(
                "resonance_margin",
                Severity::Error,
                format!(
                    "mode {} ({}) at {:.2} Hz lies {where_} {} ({:.2}–{:.2} Hz); the margin is ±{lim} %: the cabin would resonate when that source runs there",
                    i + 1,
                    dofs[i],
                    fi,
                    band_label(b),
                    b.min_hz,
                    b.max_hz,
                ),
            );
            x.mode = Some(i + 1);
            x.frequency_hz = Some(fi);
            x.band = Some(b.into());
            x.margin_percent = Some(mp);
            x.limit = Some(100.0 * margin);
            out.push(x);
        }
    }
    out
}

/// Frequencies sampled across a band for the isolation rule before its maximum is located
/// (log-spaced, edges included; the natural frequencies inside the band are added).
const ISOLATION_SAMPLES: usize = 5;

/// Largest same-axis translational transmissibility over `b`: the diagonal `|H_aa|` at the
/// CoG and `|[T_p H]_aa|` at each named point, a = x, y, z, located (samples, the natural
/// frequencies `f_n` inside the band, golden section: `numerics::peak`). `None` if H is
/// singular everywhere sampled.
pub(super) fn band_transmissibility(
    sys: &LinearSystem,
    cabin: &Cabin,
    f_n: &[f64],
    b: &Band,
) -> Option<Maximum> {
    let g = |f: f64| {
        // Column a of H: the response to a base translation in a.
        let h = sys.translation_columns(f)?;
        let mut t: f64 = 0.0;
        for (a, col) in h.iter().enumerate() {
            t = t.max(col[a].norm());
            for p in cabin.points() {
                let row: nalgebra::Complex<f64> =
                    (0..6).map(|j| col[j] * p.transform[(a, j)]).sum();
                t = t.max(row.norm());
            }
        }
        Some(t)
    };
    maximise(b.min_hz, b.max_hz, ISOLATION_SAMPLES, f_n, g)
}

/// Which bands the isolation rule judges by their transmissibility: every band with a level,
/// whatever its distance from the modes, and every band from `ratio × f_max` up.
pub(super) fn judged_by_transmissibility(b: &CheckBand, f_max: f64, ratio: f64) -> bool {
    b.level || !below(b.band.min_hz, ratio * f_max)
}

/// Isolation findings and each judged band's transmissibility (`None`: not judged).
pub(super) fn isolation(
    cabin: &Cabin,
    sys: &LinearSystem,
    f_n: &[f64],
    bands: &[CheckBand],
    r: &Rules,
) -> (Vec<Finding>, Vec<Option<Maximum>>) {
    let f_max = f_n.iter().copied().fold(0.0, f64::max);
    let mut out = Vec::new();
    let mut t_all = Vec::with_capacity(bands.len());
    for cb in bands {
        if !judged_by_transmissibility(cb, f_max, r.isolation_ratio) {
            t_all.push(None);
            continue;
        }
        let b = &cb.band;
        let Some(m) = band_transmissibility(sys, cabin, f_n, b) else {
            out.push(Finding::new(
                "isolation",
                Severity::Error,
                format!(
                    "the dynamic stiffness is singular in {}: no transmissibility (add damping)",
                    band_label(b)
                ),
            ));
            t_all.push(None);
            continue;
        };
        t_all.push(Some(m));
        let (t, at) = (m.value, m.at_hz);
        // "Amplification ≥ 1 is an error": 1 − tolerance counts as 1.
        let sev = if !below(t, 1.0) {
            Severity::Error
        } else if !below(t, r.isolation_warning_above) {
            Severity::Warning
        } else {
            continue;
        };
        let why = if cb.level {
            "its deck level is known".to_string()
        } else {
            format!(
                "it lies above {:.2} × the highest natural frequency ({:.2} Hz)",
                r.isolation_ratio, f_max
            )
        };
        let mut x = Finding::new(
            "isolation",
            sev,
            format!(
                "{} ({:.2}–{:.2} Hz): {why}, and the transmissibility reaches {:.2} at {:.2} Hz{}",
                band_label(b),
                b.min_hz,
                b.max_hz,
                t,
                at,
                if sev == Severity::Error {
                    ": the mounts pass this excitation on undiminished or amplified"
                } else {
                    " (not below the warning level)"
                }
            ),
        );
        x.frequency_hz = Some(at);
        x.band = Some(b.into());
        x.value = Some(t);
        x.limit = Some(if sev == Severity::Error {
            1.0
        } else {
            r.isolation_warning_above
        });
        out.push(x);
    }
    (out, t_all)
}

/// Static findings of the linear mounts (deflection, spread) and the NSM payload cases.
pub(super) fn statics(
    cabin: &Cabin,
    r: &Rules,
    with_info: bool,
) -> Result<Vec<Finding>, InputError> {
    let ms = crate::modal::statics(cabin)?;
    let mut out = Vec::new();
    let mut z = Vec::new();
    for (m, s) in cabin.mounts().iter().zip(&ms) {
        let d = s.static_deflection_m;
        if m.nsm.is_some() {
            continue;
        }
        let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        z.push(d[2]);
        if above(norm, r.static_deflection_limit_m) {
            let mut x = Finding::new("static", Severity::Error, format!(
                "mount {} deflects {:.1} mm under the cabin's weight, more than the {:.0} mm limit: it is too soft to carry the load",
                m.name, 1e3 * norm, 1e3 * r.static_deflection_limit_m));
            x.value = Some(norm);
            x.limit = Some(r.static_deflection_limit_m);
            out.push(x);
        }
    }
    if z.len() >= 2 {
        let (lo, hi) = crate::stats::min_max(z.iter().copied());
        if above(hi - lo, r.deflection_spread_limit_m) {
            let mut x = Finding::new("static", Severity::Error, format!(
                "the static deflections of the mounts differ by {:.2} mm (limit {:.1} mm): the cabin sits askew and the mounts share the load unevenly — move the mounts or choose stiffnesses that follow the load",
                1e3 * (hi - lo), 1e3 * r.deflection_spread_limit_m));
            x.value = Some(hi - lo);
            x.limit = Some(r.deflection_spread_limit_m);
            out.push(x);
        }
    }
    if !with_info {
        return Ok(out);
    }
    for (m, s) in cabin.mounts().iter().zip(&ms) {
        let Some(n) = m.nsm else { continue };
        let mech = Mechanism::from(&n);
        let mass = s.static_load_n[2] / STANDARD_GRAVITY_M_PER_S2;
        let stroke = r.nsm_stroke_ratio * n.bar_length_m;
        let (sz, _) = crate::nsm::sizing::evaluate(&mech, mass, stroke, None);
        let f0 = sz.isolation_frequency_hz;
        for c in &sz.payload_sensitivity {
            let shift = c.equilibrium_shift_m;
            if !c.within_stroke || shift.is_none() {
                let mut x = Finding::new("static", Severity::Error, format!(
                    "NSM mount {} at {:.0} % payload has its equilibrium {} the ±{:.0} mm stroke: it would sit on its end stop",
                    m.name, 100.0 * c.payload_factor,
                    match shift { Some(z) => format!("at {:.1} mm, outside", 1e3 * z), None => "nowhere inside".into() },
                    1e3 * stroke));
                x.value = shift;
                x.limit = Some(stroke);
                out.push(x);
                continue;
            }
            let moved = match (c.isolation_frequency_hz, f0) {
                (Some(f1), Some(f0)) => above((f1 / f0 - 1.0).abs(), r.resonance_margin),
                _ => true,
            };
            let sev = if !c.within_linear_range || moved {
                r.nsm_payload_severity
            } else {
                Severity::Info
            };
            let mut x = Finding::new("static", sev, format!(
                "NSM mount {} at {:.0} % payload: the equilibrium moves {:.1} mm{} and the mount's isolation frequency becomes {} (design {}): the preload must be re-set when the payload changes{}",
                m.name, 100.0 * c.payload_factor, 1e3 * shift.unwrap_or(0.0),
                if c.within_linear_range { "" } else { ", outside the linear range" },
                c.isolation_frequency_hz.map_or("undefined (k ≤ 0)".into(), |f| format!("{f:.2} Hz")),
                f0.map_or("undefined".into(), |f| format!("{f:.2} Hz")),
                if sev == Severity::Info { "" } else { " — the payload sensitivity exceeds what the design tolerates" }));
            x.value = shift;
            x.limit = Some(stroke);
            out.push(x);
        }
    }
    Ok(out)
}

/// Comfort findings: each point and axis against the ISO 6954 guideline `g` (a value at a
/// guideline passes it), and a warning where the inputs cover only part of 1–80 Hz.
pub(super) fn comfort(resp: &ResponseResult, use_: Use, g: [f64; 2]) -> Vec<Finding> {
    let mut out = Vec::new();
    let cov = &resp.comfort_coverage.iso6954;
    let reached = resp.points.iter().any(|p| {
        p.axes
            .iter()
            .any(|a| a.iso6954_velocity_mm_per_s.assessment != Assessment::NotAssessed)
    });
    let use_name = match use_ {
        Use::Passenger => "passenger",
        Use::CrewAccommodation => "crew accommodation",
        Use::WorkSpace => "work space",
    };
    if !reached {
        out.push(Finding::new("comfort", Severity::Info, format!(
            "no deck level is known for any band in 1–80 Hz, so ISO 6954 comfort is not assessed (a level is never assumed): add the sources' amplitudes or a measured spectrum to check the {use_name} guideline of {}/{} mm/s",
            g[0], g[1])));
        return out;
    }
    if cov.assessment == Assessment::PartiallyAssessed {
        out.push(Finding::new("comfort", Severity::Warning, format!(
            "ISO 6954 is partially assessed: the inputs with a known deck level cover {} of 1–80 Hz, and nothing is known in {}; the values below are lower bounds of the {use_name} comfort",
            hz_ranges(&cov.covered_hz), hz_ranges(&cov.uncovered_hz))));
    }
    for p in &resp.points {
        for a in &p.axes {
            let w = &a.iso6954_velocity_mm_per_s;
            if w.assessment == Assessment::NotAssessed {
                continue;
            }
            let (sev, lim, word) = if above(w.value, g[1]) {
                (
                    Severity::Error,
                    g[1],
                    "above the upper guideline: adverse comments are probable",
                )
            } else if above(w.value, g[0]) {
                (
                    Severity::Warning,
                    g[0],
                    "above the lower guideline: adverse comments are possible",
                )
            } else {
                (Severity::Info, g[0], "not above the lower guideline")
            };
            let (v, _) = distinct(w.value, lim, 2);
            let mut x = Finding::new(
                "comfort",
                sev,
                format!(
                    "at {} ({}) the ISO 6954 weighted rms velocity is {v} mm/s, {word}{}",
                    p.name,
                    a.axis,
                    if w.bands_without_level > 0 {
                        format!(
                            "; {} bands in 1–80 Hz have no known deck level and are not included",
                            w.bands_without_level
                        )
                    } else {
                        String::new()
                    }
                ),
            );
            x.value = Some(w.value);
            x.limit = Some(lim);
            out.push(x);
        }
    }
    out
}
