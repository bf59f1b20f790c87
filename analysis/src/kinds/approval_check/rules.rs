//! The rules of `approval_check` at the nominal stiffness: the cabin's modes and the bands
//! checked, resonance margin, isolation, static deflection and NSM payload, and comfort.

use super::{Finding, Rules, Severity, Use};
use crate::cabin::Cabin;
use crate::dof::DOF_NAMES;
use crate::error::InputError;
use crate::frf::LinearSystem;
use crate::kinds::response::{band_label, ExcitationInput, ResponseResult};
use crate::nsm::{Mechanism, SpringPreloadedNsm};
use crate::spectra::{bands, sea_band, Band};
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

/// Every band checked: the sources' and the wave-motion band.
pub(super) fn all_bands(exc: &ExcitationInput) -> Vec<Band> {
    let mut out = Vec::new();
    if let Some(v) = &exc.vessel {
        out.push(sea_band(
            "wave motion",
            v.wave_motion_max_hz().unwrap_or(WAVE_MAX_HZ),
        ));
        for s in v.sources() {
            out.extend(bands(&s));
        }
    }
    out
}

/// Upper edge of vessel motion in waves when the vessel does not state it (thesis Table 5).
const WAVE_MAX_HZ: f64 = 0.3;

/// Signed distance of `f` from `[lo, hi]` relative to the nearer edge (0 inside) [%].
fn margin_percent(f: f64, b: &Band) -> f64 {
    if f > b.max_hz {
        100.0 * (f / b.max_hz - 1.0)
    } else if f < b.min_hz {
        100.0 * (1.0 - f / b.min_hz)
    } else {
        0.0
    }
}

/// Resonance findings (errors only) of frequencies `f` against `bands`.
pub(super) fn resonance(f: &[f64], dofs: &[String], bands: &[Band], margin: f64) -> Vec<Finding> {
    let mut out = Vec::new();
    for (i, &fi) in f.iter().enumerate() {
        for b in bands {
            let mp = margin_percent(fi, b);
            if mp < 100.0 * margin {
                let where_ = if mp == 0.0 {
                    "inside".to_string()
                } else {
                    format!("{mp:.1} % from")
                };
                let mut x = Finding::new(
                    "resonance_margin",
                    Severity::Error,
                    format!(
                        "mode {} ({}) at {:.2} Hz lies {where_} {} ({:.2}–{:.2} Hz); the margin is ±{:.0} %: the cabin would resonate when that source runs there",
                        i + 1,
                        dofs[i],
                        fi,
                        band_label(b),
                        b.min_hz,
                        b.max_hz,
                        100.0 * margin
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
    }
    out
}

/// Frequencies sampled across a band for the isolation rule (log-spaced, edges included).
const ISOLATION_SAMPLES: usize = 5;

/// Largest same-axis translational transmissibility over `b`: the diagonal `|H_aa|` at the
/// CoG and `|[T_p H]_aa|` at each named point, a = x, y, z. `None` if H is singular there.
fn band_transmissibility(sys: &LinearSystem, cabin: &Cabin, b: &Band) -> Option<(f64, f64)> {
    let mut best = (0.0, b.min_hz);
    let n = if b.max_hz > b.min_hz {
        ISOLATION_SAMPLES
    } else {
        1
    };
    for i in 0..n {
        let f = if n == 1 {
            b.min_hz
        } else {
            b.min_hz * (b.max_hz / b.min_hz).powf(i as f64 / (n - 1) as f64)
        };
        let h = sys.evaluate(f)?.transmissibility;
        for a in 0..3 {
            let mut t = h[(a, a)].norm();
            for p in cabin.points() {
                let row: nalgebra::Complex<f64> =
                    (0..6).map(|j| h[(j, a)] * p.transform[(a, j)]).sum();
                t = t.max(row.norm());
            }
            if t > best.0 {
                best = (t, f);
            }
        }
    }
    Some(best)
}

/// Isolation findings: bands above `ratio × f_max`.
pub(super) fn isolation(
    cabin: &Cabin,
    sys: &LinearSystem,
    f_max: f64,
    bands: &[Band],
    r: &Rules,
) -> Vec<Finding> {
    let mut out = Vec::new();
    for b in bands
        .iter()
        .filter(|b| b.min_hz > r.isolation_ratio * f_max)
    {
        let Some((t, at)) = band_transmissibility(sys, cabin, b) else {
            out.push(Finding::new(
                "isolation",
                Severity::Error,
                format!(
                    "the dynamic stiffness is singular in {}: no transmissibility (add damping)",
                    band_label(b)
                ),
            ));
            continue;
        };
        let sev = if t >= 1.0 {
            Severity::Error
        } else if t >= r.isolation_warning_above {
            Severity::Warning
        } else {
            continue;
        };
        let mut x = Finding::new(
            "isolation",
            sev,
            format!(
                "{} ({:.2}–{:.2} Hz) lies above {:.2} × the highest natural frequency ({:.2} Hz), yet the transmissibility reaches {:.2} at {:.2} Hz{}",
                band_label(b), b.min_hz, b.max_hz, r.isolation_ratio, f_max, t, at,
                if sev == Severity::Error { ": the mounts pass this excitation on undiminished" } else { " (not below the warning level)" }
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
    out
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
        if norm > r.static_deflection_limit_m {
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
        if hi - lo > r.deflection_spread_limit_m {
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
        let mech = Mechanism::SpringPreloaded(SpringPreloadedNsm {
            main_stiffness_n_per_m: n.main_stiffness_n_per_m,
            secondary_stiffness_n_per_m: n.secondary_stiffness_n_per_m,
            bar_length_m: n.bar_length_m,
            preload_compression_m: n.preload_compression_m,
        });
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
                (Some(f1), Some(f0)) => (f1 / f0 - 1.0).abs() > r.resonance_margin,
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

pub(super) fn comfort(resp: &ResponseResult, use_: Use, g: [f64; 2]) -> Vec<Finding> {
    let mut out = Vec::new();
    let assessed = resp
        .points
        .iter()
        .any(|p| p.axes.iter().any(|a| a.iso6954_velocity_mm_per_s.assessed));
    if !assessed {
        out.push(Finding::new("comfort", Severity::Info, format!(
            "no deck level is known for any band in 1–80 Hz, so ISO 6954 comfort is not assessed (a level is never assumed): add the sources' amplitudes or a measured spectrum to check the {} guideline of {}/{} mm/s",
            match use_ { Use::Passenger => "passenger", Use::CrewAccommodation => "crew accommodation", Use::WorkSpace => "work space" }, g[0], g[1])));
        return out;
    }
    for p in &resp.points {
        for a in &p.axes {
            let w = &a.iso6954_velocity_mm_per_s;
            if !w.assessed {
                continue;
            }
            let (sev, lim, word) = if w.value > g[1] {
                (
                    Severity::Error,
                    g[1],
                    "above the upper guideline: adverse comments are probable",
                )
            } else if w.value > g[0] {
                (
                    Severity::Warning,
                    g[0],
                    "above the lower guideline: adverse comments are possible",
                )
            } else {
                (Severity::Info, g[0], "below the lower guideline")
            };
            let mut x = Finding::new(
                "comfort",
                sev,
                format!(
                    "at {} ({}) the ISO 6954 weighted rms velocity is {:.2} mm/s, {word}{}",
                    p.name,
                    a.axis,
                    w.value,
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
