//! The `approval_check` kind: `{cabin, vessel, spectra?, cabin_origin_m?, use, rules?}` →
//! `verdict: pass | fail` with findings an engineer can act on. Rules (each configurable;
//! the result states the rule set with every default):
//!
//! - `resonance_margin`: no natural frequency within ±margin (default 20 %) of an excitation
//!   band — every band of the vessel's sources (shaft orders, blade passing and its harmonics,
//!   ×1…×3 by default) and the wave-motion band;
//! - `isolation`: the transmissibility (largest translational diagonal `|H_aa|` and same-axis
//!   point transmissibility, its maximum over the band located, not sampled) of every band
//!   with a known deck level, whatever its distance from the modes, and of every band from
//!   √2 × the highest natural frequency up, is below 1 — a warning where it is not below 0.5.
//!   So no band with a level falls between "resonance" and "isolation"; `band_checks` states
//!   which rules judged each band;
//! - `comfort`: the ISO 6954:2000 value at every point not above the upper guideline of the
//!   use (a warning above the lower), where deck levels are known; a warning where the inputs
//!   cover only part of 1–80 Hz;
//! - `static`: the static deflection of each linear mount ≤ 50 mm, their vertical spread ≤
//!   2 mm, and each NSM's equilibrium at ±10 % payload within its stroke;
//! - `robustness`: the resonance, isolation and static rules still hold with the payload
//!   scaled by a factor drawn uniformly from ±10 % and every mount stiffness by one from ±20 %
//!   per mount and axis (Monte Carlo, fixed seed, 1,000 samples); at each payload an NSM is
//!   re-evaluated (its new equilibrium within the stroke, its tangent stiffness there), and
//!   its varied stiffness is that tangent. The pass fraction comes with its Wilson 95 %
//!   interval and the rule that failed most.
//!
//! Edges: every limit is inclusive at its stated value within a relative [`EDGE_TOLERANCE`]
//! (a mode exactly 20 % from a band keeps a 20 % margin, whatever the last bit of the
//! division says); "amplification ≥ 1" fails at 1.
//!
//! Files: the rules at the nominal stiffness in `rules.rs`, the Monte Carlo robustness in
//! `robustness.rs`, the plots in `plots.rs`; here the types, the verdict and the kind.

mod plots;
mod robustness;
mod rules;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::response::{
    compute_response, deck_inputs, parse_cabin, parse_excitation, ExcitationInput, InlineSpectrum,
    ResponseResult,
};
use super::{AnalysisKind, Presentation, Reference};
use crate::cabin::Cabin;
use crate::error::{Errors, InputError};
use crate::frf::LinearSystem;
use crate::spectra::{Band, Origin};
use crate::{AnalysisError, Control};
use plots::{campbell, overview_with_findings};
use robustness::robustness;
use rules::{check_bands, comfort, isolation, margin_percent, modes, resonance, statics};

/// Relative tolerance of every rule's edge: a value within 1e-9 of a limit counts as on it.
/// Far above the rounding of the computations (1e-15…1e-13), far below any engineering
/// difference (a natural frequency to 1e-9 is 5 nHz at 5 Hz).
pub const EDGE_TOLERANCE: f64 = 1e-9;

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
    /// Relative payload variation (0.1 = ±10 %, uniform): mass and inertia scaled together,
    /// every NSM re-evaluated at the sampled payload.
    pub payload_variation: f64,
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
            payload_variation: 0.1,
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

/// How many robustness samples one rule failed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct RuleFailures {
    pub rule: String,
    pub samples: usize,
}

/// What judged one band, and how it came out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct BandCheck {
    pub band: FindingBand,
    /// Whether a tonal deck level is known for it.
    pub level_known: bool,
    /// `resonance_margin` (every band of the vessel, by frequency) and `isolation` (by its
    /// transmissibility: a band with a level, or from `isolation_ratio` × the highest
    /// natural frequency up). Never empty.
    pub rules: Vec<String>,
    /// The nearest mode (1 = lowest) and its distance from the band, relative to the nearer
    /// edge (0 inside) [%].
    pub nearest_mode: Option<usize>,
    pub margin_percent: Option<f64>,
    /// The located maximum of the transmissibility over the band, where judged by it.
    pub transmissibility_max: Option<f64>,
    pub transmissibility_max_at_hz: Option<f64>,
    /// The worst finding on this band: `error`, `warning`, or none (it passes).
    pub severity: Option<Severity>,
}

/// The robustness study's outcome.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Robustness {
    pub samples: usize,
    /// Samples whose resonance, isolation or static rules fail.
    pub failed_samples: usize,
    /// Share of samples that pass, and its Wilson score interval at 95 %.
    pub pass_fraction: f64,
    pub pass_fraction_ci95: [f64; 2],
    /// Samples each rule failed (a sample can fail several).
    pub failures_by_rule: Vec<RuleFailures>,
    /// The rule failed in the most samples (`None` when none failed).
    pub most_failed_rule: Option<String>,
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
    /// Per band (in `bands` order): which rules judged it and how it came out.
    pub band_checks: Vec<BandCheck>,
    pub robustness: Option<Robustness>,
    /// The response the comfort rule read.
    pub response: ResponseResult,
}

/// The per-band statement of the result: rules, nearest mode, transmissibility, outcome.
fn band_checks(
    f: &[f64],
    bands: &[rules::CheckBand],
    transmissibility: &[Option<crate::numerics::peak::Maximum>],
    findings: &[Finding],
) -> Vec<BandCheck> {
    bands
        .iter()
        .zip(transmissibility)
        .map(|(cb, t)| {
            let fb = FindingBand::from(&cb.band);
            let mut rules = Vec::new();
            if cb.vessel {
                rules.push("resonance_margin".to_string());
            }
            if t.is_some() {
                rules.push("isolation".to_string());
            }
            let nearest = f
                .iter()
                .enumerate()
                .map(|(i, fi)| (i + 1, margin_percent(*fi, &cb.band)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let severity = findings
                .iter()
                .filter(|x| x.band.as_ref() == Some(&fb))
                .map(|x| x.severity)
                .filter(|s| *s != Severity::Info)
                .min();
            BandCheck {
                band: fb,
                level_known: cb.level,
                rules,
                nearest_mode: nearest.map(|n| n.0),
                margin_percent: nearest.map(|n| n.1),
                transmissibility_max: t.map(|m| m.value),
                transmissibility_max_at_hz: t.map(|m| m.at_hz),
                severity,
            }
        })
        .collect()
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
        errs.rule(
            &p("payload_variation"),
            (0.0..1.0).contains(&r.payload_variation),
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
        let (inputs, _) = deck_inputs(&i.cabin, &i.excitation);
        let bands = check_bands(&i.excitation, &inputs);
        let mut findings = resonance(&f, &dofs, &bands, r.resonance_margin);
        let sys = LinearSystem::new(&i.cabin)?;
        let (iso, transmissibility) = isolation(&i.cabin, &sys, &f, &bands, r);
        findings.extend(iso);
        let band_checks = band_checks(&f, &bands, &transmissibility, &findings);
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
            let [lo, hi] = rb.pass_fraction_ci95;
            let mut x = Finding::new("robustness", sev, match (&rb.first_failure, &rb.most_failed_rule) {
                (Some((_, k)), Some(most)) => format!(
                    "with the payload varied by ±{:.0} % and every mount stiffness by ±{:.0} %, {} of {} samples fail (pass fraction {:.1} %, 95 % interval {:.1}–{:.1} %; most failed rule: {most}, first failure: sample {k}): the design does not hold within the tolerances of its payload and mounts",
                    100.0 * r.payload_variation, 100.0 * r.stiffness_variation, rb.failed_samples, rb.samples, 100.0 * rb.pass_fraction, 100.0 * lo, 100.0 * hi),
                _ => format!(
                    "with the payload varied by ±{:.0} % and every mount stiffness by ±{:.0} % ({} samples, seed {}), the resonance, isolation and static rules hold in every sample (pass fraction 95 % interval {:.1}–{:.1} %)",
                    100.0 * r.payload_variation, 100.0 * r.stiffness_variation, rb.samples, r.seed, 100.0 * lo, 100.0 * hi),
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
            bands: bands.into_iter().map(|b| b.band).collect(),
            band_checks,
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
