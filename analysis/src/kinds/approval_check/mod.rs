//! The `approval_check` kind: `{cabin, vessel, spectra?, cabin_origin_m?, use, rules?}` →
//! `verdict: pass | fail` with findings an engineer can act on. Rules (each configurable;
//! the result states the rule set with every default):
//!
//! - `resonance_margin`: no natural frequency within ±margin (default 20 %) of an excitation
//!   band — every band of the vessel's sources (shaft orders, blade passing and its harmonics,
//!   ×1…×3 by default) and the wave-motion band;
//! - `isolation`: at every band above √2 × the highest natural frequency the transmissibility
//!   (largest translational diagonal `|H_aa|` and same-axis point transmissibility over the
//!   band) is below 1 — a warning where it is not below 0.5;
//! - `comfort`: the ISO 6954:2000 value at every point below the upper guideline of the use
//!   (a warning above the lower), where deck levels are known;
//! - `static`: the static deflection of each linear mount ≤ 50 mm, their vertical spread ≤
//!   2 mm, and each NSM's equilibrium at ±10 % payload within its stroke;
//! - `robustness`: the resonance, isolation and static rules still hold with every mount
//!   stiffness scaled by a factor drawn uniformly from ±20 % per mount and axis (Monte Carlo,
//!   fixed seed, 1,000 samples); an NSM's varied stiffness is its tuned k(0).

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::response::{
    band_label, compute_response, parse_cabin, parse_excitation, ExcitationInput, InlineSpectrum,
    ResponseResult,
};
use super::{AnalysisKind, Presentation, Reference};
use crate::cabin::Cabin;
use crate::dof::DOF_NAMES;
use crate::error::{Errors, InputError};
use crate::frf::LinearSystem;
use crate::nsm::{Mechanism, SpringPreloadedNsm};
use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};
use crate::spectra::{bands, sea_band, Band, Origin};
use crate::{AnalysisError, Control, STANDARD_GRAVITY_M_PER_S2};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// The `approval_check` analysis kind.
#[derive(Debug, Clone, Copy, Default)]
pub struct ApprovalCheckKind;

/// What the cabin is used for: it sets the ISO 6954:2000 guideline.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Use {
    /// Area A: 2 / 4 mm/s (lower / upper).
    Passenger,
    /// Area B: 3 / 6 mm/s.
    CrewAccommodation,
    /// Area C: 4 / 8 mm/s.
    WorkSpace,
}

impl Use {
    /// ISO 6954:2000 (lower, upper) overall weighted rms velocity [mm/s].
    pub fn guideline_mm_per_s(self) -> (f64, f64) {
        match self {
            Use::Passenger => (2.0, 4.0),
            Use::CrewAccommodation => (3.0, 6.0),
            Use::WorkSpace => (4.0, 8.0),
        }
    }
}

/// How serious a finding is: an error fails the design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    Error,
    Warning,
    Info,
}

/// The rules, each with its default (a request's `rules` overrides any of them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct Rules {
    /// Relative margin between a natural frequency and a band (0.2 = ±20 %).
    pub resonance_margin: f64,
    /// Bands above this multiple of the highest natural frequency must be isolated (√2).
    pub isolation_ratio: f64,
    /// A warning where the transmissibility of such a band is not below this (0.5).
    pub isolation_warning_above: f64,
    /// ISO 6954 (lower, upper) guideline [mm/s]; default from `use`.
    pub comfort_guideline_mm_per_s: Option<[f64; 2]>,
    /// Largest static deflection of a linear mount [m] (0.05).
    pub static_deflection_limit_m: f64,
    /// Largest spread of vertical static deflection between linear mounts [m] (0.002).
    pub deflection_spread_limit_m: f64,
    /// NSM stroke as a share of its bar length L (0.5: |z| ≤ L/2).
    pub nsm_stroke_ratio: f64,
    /// Severity of an NSM whose ±10 % payload case leaves its linear range or stroke, or
    /// moves its isolation frequency by more than the resonance margin (`warning`).
    pub nsm_payload_severity: Severity,
    /// Monte Carlo samples of the robustness rule (1,000; 0 switches it off).
    pub robustness_samples: usize,
    /// Relative stiffness variation of every mount and axis (0.2 = ±20 %, uniform).
    pub stiffness_variation: f64,
    /// Seed of the sample stream (SplitMix64), so a check repeats bit for bit.
    pub seed: u64,
}

impl Default for Rules {
    fn default() -> Self {
        Rules {
            resonance_margin: 0.2,
            isolation_ratio: std::f64::consts::SQRT_2,
            isolation_warning_above: 0.5,
            comfort_guideline_mm_per_s: None,
            static_deflection_limit_m: 0.05,
            deflection_spread_limit_m: 0.002,
            nsm_stroke_ratio: 0.5,
            nsm_payload_severity: Severity::Warning,
            robustness_samples: 1000,
            stiffness_variation: 0.2,
            seed: 1,
        }
    }
}

/// Input of `approval_check`: the response's input plus the cabin's use and the rules.
#[derive(Debug, Clone, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct ApprovalCheckRequest {
    #[cfg_attr(feature = "openapi", schema(value_type = crate::cabin::CabinSpec))]
    pub cabin: Value,
    /// The vessel (inline, or `vessel_id`): required.
    #[cfg_attr(feature = "openapi", schema(value_type = crate::vessel::VesselSpec))]
    pub vessel: Value,
    #[serde(default)]
    pub spectra: Vec<InlineSpectrum>,
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub cabin_origin_m: Option<[f64; 3]>,
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<crate::grid::GridSpec>))]
    pub frequencies_hz: Option<Value>,
    #[serde(rename = "use")]
    pub use_: Use,
    #[serde(default)]
    pub rules: Rules,
}

/// A validated `approval_check` input.
#[derive(Debug, Clone)]
pub struct ApprovalCheckInput {
    pub cabin: Cabin,
    pub excitation: ExcitationInput,
    pub use_: Use,
    pub rules: Rules,
}

/// A band as a finding names it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FindingBand {
    pub source: String,
    pub origin: Origin,
    pub min_hz: f64,
    pub max_hz: f64,
}

impl From<&Band> for FindingBand {
    fn from(b: &Band) -> Self {
        FindingBand {
            source: b.source.clone(),
            origin: b.origin,
            min_hz: b.min_hz,
            max_hz: b.max_hz,
        }
    }
}

/// One finding.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Finding {
    /// `resonance_margin`, `isolation`, `comfort`, `static` or `robustness`.
    pub rule: String,
    pub severity: Severity,
    /// Mode number (1 = lowest).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mode: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frequency_hz: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub band: Option<FindingBand>,
    /// Distance of the natural frequency from the band, relative to the nearer edge [%].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub margin_percent: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit: Option<f64>,
    pub message: String,
}

impl Finding {
    fn new(rule: &str, severity: Severity, message: String) -> Finding {
        Finding {
            rule: rule.into(),
            severity,
            mode: None,
            frequency_hz: None,
            band: None,
            margin_percent: None,
            value: None,
            limit: None,
            message,
        }
    }
}

/// Pass or fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Pass,
    Fail,
}

/// The robustness study's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Robustness {
    pub samples: usize,
    /// Samples whose resonance, isolation or static rules fail.
    pub failed_samples: usize,
    /// The rule that failed in the first failing sample, and that sample's number (1-based).
    pub first_failure: Option<(String, usize)>,
    /// Range of each mode's natural frequency over the samples [Hz].
    pub frequency_range_hz: Vec<[f64; 2]>,
}

/// The `approval_check` kind's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ApprovalCheckResult {
    pub verdict: Verdict,
    #[serde(rename = "use")]
    pub use_: Use,
    /// Errors first, then warnings, then information.
    pub findings: Vec<Finding>,
    /// The rule set used, every default stated.
    pub rules: Rules,
    /// ISO 6954 guideline used (lower, upper) [mm/s].
    pub comfort_guideline_mm_per_s: [f64; 2],
    /// Natural frequencies [Hz] with each mode's dominant DOF.
    pub natural_frequencies_hz: Vec<f64>,
    pub mode_dofs: Vec<String>,
    /// The bands checked.
    pub bands: Vec<Band>,
    pub robustness: Option<Robustness>,
    /// The response the comfort rule read.
    pub response: ResponseResult,
}

/// Frequencies and dominant DOFs (by kinetic energy) of the cabin's modes.
fn modes(cabin: &Cabin) -> Result<(Vec<f64>, Vec<String>), InputError> {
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
fn all_bands(exc: &ExcitationInput) -> Vec<Band> {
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
fn resonance(f: &[f64], dofs: &[String], bands: &[Band], margin: f64) -> Vec<Finding> {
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
fn isolation(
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
fn statics(cabin: &Cabin, r: &Rules, with_info: bool) -> Result<Vec<Finding>, InputError> {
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

/// SplitMix64 (Steele, Lea & Flood 2014): a documented generator whose stream never changes
/// with a crate version, so a robustness study repeats bit for bit from its seed.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The rules a robustness sample re-checks, first failure first.
fn sample_fails(cabin: &Cabin, bands: &[Band], r: &Rules) -> (Option<&'static str>, Vec<f64>) {
    let Ok((f, dofs)) = modes(cabin) else {
        return (Some("static"), vec![]);
    };
    if !resonance(&f, &dofs, bands, r.resonance_margin).is_empty() {
        return (Some("resonance_margin"), f);
    }
    let f_max = f.iter().copied().fold(0.0, f64::max);
    let iso_fail = LinearSystem::new(cabin).map_or(true, |sys| {
        isolation(cabin, &sys, f_max, bands, r)
            .iter()
            .any(|x| x.severity == Severity::Error)
    });
    if iso_fail {
        return (Some("isolation"), f);
    }
    if statics(cabin, r, false).map_or(true, |s| s.iter().any(|x| x.severity == Severity::Error)) {
        return (Some("static"), f);
    }
    (None, f)
}

fn robustness(
    cabin: &Cabin,
    bands: &[Band],
    r: &Rules,
    ctl: &dyn Control,
) -> Result<Robustness, AnalysisError> {
    let mut rng = SplitMix64(r.seed);
    let n = cabin.mounts().len();
    let v = r.stiffness_variation;
    let mut failed = 0;
    let mut first = None;
    let mut range = vec![[f64::INFINITY, f64::NEG_INFINITY]; 6];
    for s in 0..r.robustness_samples {
        if ctl.is_cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        let factors: Vec<[f64; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| 1.0 + v * (2.0 * rng.next_f64() - 1.0)))
            .collect();
        let c = cabin.with_stiffness_factors(&factors);
        let (fail, f) = sample_fails(&c, bands, r);
        for (rg, fi) in range.iter_mut().zip(&f) {
            rg[0] = rg[0].min(*fi);
            rg[1] = rg[1].max(*fi);
        }
        if let Some(rule) = fail {
            failed += 1;
            first.get_or_insert((rule.to_string(), s + 1));
        }
        if s % 50 == 0 {
            ctl.progress(0.2 + 0.8 * s as f64 / r.robustness_samples as f64);
        }
    }
    Ok(Robustness {
        samples: r.robustness_samples,
        failed_samples: failed,
        first_failure: first,
        frequency_range_hz: range,
    })
}

fn comfort(resp: &ResponseResult, use_: Use, g: [f64; 2]) -> Vec<Finding> {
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

impl AnalysisKind for ApprovalCheckKind {
    type Request = ApprovalCheckRequest;
    type Input = ApprovalCheckInput;
    type Output = ApprovalCheckResult;
    type Result = ApprovalCheckResult;
    const REFERENCES: &'static [Reference] =
        &[Reference::Cabin, Reference::Vessel, Reference::Spectra];

    fn parse(raw: ApprovalCheckRequest) -> Result<ApprovalCheckInput, InputError> {
        let mut errs = Errors::default();
        let cabin = parse_cabin(&raw.cabin, &mut errs);
        let exc = parse_excitation(
            Some(&raw.vessel),
            &raw.spectra,
            raw.cabin_origin_m,
            raw.frequencies_hz.as_ref(),
            &mut errs,
        );
        let r = &raw.rules;
        let p = |f: &str| format!("/rules/{f}");
        errs.rule(
            &p("resonance_margin"),
            (0.0..1.0).contains(&r.resonance_margin),
            "must be in [0, 1)",
        );
        errs.rule(
            &p("isolation_ratio"),
            r.isolation_ratio.is_finite() && r.isolation_ratio >= 1.0,
            "must be ≥ 1",
        );
        errs.rule(
            &p("isolation_warning_above"),
            (0.0..=1.0).contains(&r.isolation_warning_above),
            "must be in [0, 1]",
        );
        if let Some([lo, hi]) = r.comfort_guideline_mm_per_s {
            errs.rule(
                &p("comfort_guideline_mm_per_s"),
                lo > 0.0 && hi >= lo && hi.is_finite(),
                "must be [lower, upper] with 0 < lower ≤ upper",
            );
        }
        errs.positive(&p("static_deflection_limit_m"), r.static_deflection_limit_m);
        errs.positive(&p("deflection_spread_limit_m"), r.deflection_spread_limit_m);
        errs.rule(
            &p("nsm_stroke_ratio"),
            r.nsm_stroke_ratio > 0.0 && r.nsm_stroke_ratio < 1.0,
            "must be in (0, 1)",
        );
        errs.rule(
            &p("robustness_samples"),
            r.robustness_samples <= 100_000,
            "must be at most 100000",
        );
        errs.rule(
            &p("stiffness_variation"),
            (0.0..1.0).contains(&r.stiffness_variation),
            "must be in [0, 1)",
        );
        errs.into_result()?;
        match (cabin, exc) {
            (Some(cabin), Some(excitation)) => Ok(ApprovalCheckInput {
                cabin,
                excitation,
                use_: raw.use_,
                rules: raw.rules,
            }),
            _ => Err(InputError::new("", "invalid input")),
        }
    }

    fn compute(
        i: &ApprovalCheckInput,
        ctl: &dyn Control,
    ) -> Result<ApprovalCheckResult, AnalysisError> {
        let r = &i.rules;
        let (f, dofs) = modes(&i.cabin)?;
        let bands = all_bands(&i.excitation);
        let mut findings = resonance(&f, &dofs, &bands, r.resonance_margin);
        let f_max = f.iter().copied().fold(0.0, f64::max);
        let sys = LinearSystem::new(&i.cabin)?;
        findings.extend(isolation(&i.cabin, &sys, f_max, &bands, r));
        let g = r.comfort_guideline_mm_per_s.unwrap_or_else(|| {
            let (lo, hi) = i.use_.guideline_mm_per_s();
            [lo, hi]
        });
        let response = compute_response(&i.cabin, &i.excitation, ctl)?;
        findings.extend(comfort(&response, i.use_, g));
        findings.extend(statics(&i.cabin, r, true)?);
        ctl.progress(0.2);
        let rob = if r.robustness_samples > 0 {
            let rb = robustness(&i.cabin, &bands, r, ctl)?;
            let sev = if rb.failed_samples > 0 {
                Severity::Error
            } else {
                Severity::Info
            };
            let mut x = Finding::new("robustness", sev, match &rb.first_failure {
                Some((rule, k)) => format!(
                    "with every mount stiffness varied by ±{:.0} %, {} of {} samples fail (first: sample {k}, rule {rule}): the design does not hold within the stiffness tolerance of its mounts",
                    100.0 * r.stiffness_variation, rb.failed_samples, rb.samples),
                None => format!(
                    "with every mount stiffness varied by ±{:.0} % ({} samples, seed {}), the resonance, isolation and static rules hold in every sample",
                    100.0 * r.stiffness_variation, rb.samples, r.seed),
            });
            x.value = Some(rb.failed_samples as f64);
            x.limit = Some(0.0);
            findings.push(x);
            Some(rb)
        } else {
            None
        };
        findings.sort_by_key(|x| x.severity);
        let verdict = if findings.iter().any(|x| x.severity == Severity::Error) {
            Verdict::Fail
        } else {
            Verdict::Pass
        };
        ctl.progress(1.0);
        Ok(ApprovalCheckResult {
            verdict,
            use_: i.use_,
            findings,
            rules: r.clone(),
            comfort_guideline_mm_per_s: g,
            natural_frequencies_hz: f,
            mode_dofs: dofs,
            bands,
            robustness: rob,
            response,
        })
    }

    fn present(i: &ApprovalCheckInput, r: &ApprovalCheckResult) -> Presentation {
        let errors: Vec<&Finding> = r
            .findings
            .iter()
            .filter(|x| x.severity == Severity::Error)
            .collect();
        let warnings = r
            .findings
            .iter()
            .filter(|x| x.severity == Severity::Warning)
            .count();
        let summary = match r.verdict {
            Verdict::Pass => format!(
                "PASS: {} meets every rule ({} warnings). Natural frequencies {} Hz.",
                i.cabin.name().unwrap_or("the cabin"),
                warnings,
                r.natural_frequencies_hz
                    .iter()
                    .map(|f| format!("{f:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Verdict::Fail => format!(
                "FAIL: {} breaks {} rule checks ({} warnings). First: {}",
                i.cabin.name().unwrap_or("the cabin"),
                errors.len(),
                warnings,
                errors.first().map_or(String::new(), |x| x.message.clone())
            ),
        };
        let mut w = super::response::response_warnings(&r.response);
        w.push("robustness re-checks the resonance, isolation and static rules; comfort is checked at the nominal stiffness".into());
        let mut plots = vec![campbell(i, r)];
        plots.extend(overview_with_findings(i, r));
        Presentation {
            summary,
            plots,
            warnings: w,
        }
    }
}

/// The vessel's spectrum overview (thesis Fig. 3-13, `crate::excitation`) with the cabin's
/// natural frequencies drawn on it: red where a mode has a resonance finding, black where it
/// is clear.
fn overview_with_findings(i: &ApprovalCheckInput, r: &ApprovalCheckResult) -> Option<Plot> {
    let v = i.excitation.vessel.as_ref()?;
    let mut plot = crate::excitation::excitation(v, &[], r.rules.resonance_margin).plot;
    let flagged: Vec<usize> = r
        .findings
        .iter()
        .filter(|f| f.rule == "resonance_margin")
        .filter_map(|f| f.mode)
        .collect();
    let rows = |bad: bool| -> Vec<Value> {
        r.natural_frequencies_hz
            .iter()
            .zip(&r.mode_dofs)
            .enumerate()
            .filter(|(k, _)| flagged.contains(&(k + 1)) == bad)
            .map(|(k, (f, d))| json!({"f_hz": f, "mode": format!("mode {} {d} {f:.2} Hz", k + 1)}))
            .collect()
    };
    let layer = |values: Vec<Value>, colour: &str| {
        json!({"data": {"values": values},
               "mark": {"type": "rule", "color": colour, "strokeWidth": 2, "strokeDash": [4, 2], "tooltip": true},
               "encoding": {"x": {"field": "f_hz", "type": "quantitative", "scale": {"type": "log"}},
                            "y": {"datum": 0}, "y2": {"datum": 1.05},
                            "tooltip": [{"field": "mode"}]}})
    };
    if let Some(l) = plot.spec["layer"].as_array_mut() {
        l.push(layer(rows(true), "#d62728"));
        l.push(layer(rows(false), "black"));
    }
    plot.name = "excitation_overview_with_modes".into();
    plot.title = format!(
        "{} — natural frequencies (red: resonance finding)",
        plot.title
    );
    plot.spec["title"] = json!(plot.title);
    Some(plot)
}

/// Natural frequencies against the excitation bands over the cutter's speed range
/// (Campbell-style): each band as a line `f = order × rpm / 60` over its rpm range, the modes
/// as horizontal rules with their ±margin, log frequency.
fn campbell(_i: &ApprovalCheckInput, r: &ApprovalCheckResult) -> Plot {
    let mut lines = Vec::new();
    for b in &r.bands {
        let (Some(lo), Some(hi)) = (b.rpm_min, b.rpm_max) else {
            continue;
        };
        let label = band_label(b);
        lines.push(json!({"rpm": lo, "f": b.min_hz, "band": label}));
        lines.push(json!({"rpm": hi, "f": b.max_hz, "band": label}));
    }
    let modes: Vec<Value> = r.natural_frequencies_hz.iter().zip(&r.mode_dofs).enumerate().map(|(k, (f, d))| json!({
        "f": f, "lo": f / (1.0 + r.rules.resonance_margin), "hi": f / (1.0 - r.rules.resonance_margin).max(1e-9), "mode": format!("mode {} {d}", k + 1)})).collect();
    // Legend in the bands' order; axes on the data's domain (the modes' margins included).
    let mut labels: Vec<String> = Vec::new();
    for l in &lines {
        let b = l["band"].as_str().unwrap_or_default().to_string();
        if !labels.contains(&b) {
            labels.push(b);
        }
    }
    let y = data_domain(
        modes
            .iter()
            .flat_map(|m| [m["lo"].as_f64(), m["hi"].as_f64(), m["f"].as_f64()])
            .chain(lines.iter().map(|l| l["f"].as_f64()))
            .flatten(),
        Scale::Log,
    );
    let x = data_domain(
        lines.iter().filter_map(|l| l["rpm"].as_f64()),
        Scale::Linear,
    );
    let y_scale = axis_scale(Scale::Log, y);
    Plot {
        name: "campbell".into(),
        title: "Natural frequencies against the excitation bands".into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": "Natural frequencies against the excitation bands",
            "width": 640, "height": 400,
            "layer": [
                {"data": {"values": modes}, "mark": {"type": "rect", "opacity": 0.15, "color": "red", "clip": true},
                 "encoding": {"y": {"field": "lo", "type": "quantitative", "scale": y_scale}, "y2": {"field": "hi"}}},
                {"data": {"values": modes}, "mark": {"type": "rule", "color": "red", "clip": true},
                 "encoding": {"y": {"field": "f", "type": "quantitative", "scale": y_scale}, "tooltip": [{"field": "mode"}, {"field": "f", "format": ".2f"}]}},
                {"data": {"values": lines}, "mark": {"type": "line", "point": true, "tooltip": true},
                 "encoding": {"x": {"field": "rpm", "type": "quantitative", "title": "shaft speed [rpm]", "scale": axis_scale(Scale::Linear, x)},
                              "y": {"field": "f", "type": "quantitative", "title": "frequency [Hz]", "scale": y_scale},
                              "color": ordered_color("band", &labels, None)}}
            ]
        }),
    }
}
