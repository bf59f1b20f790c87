//! The `nsm_sizing` kind: input parsing, per-isolator or per-mount sizing, summary and the
//! force/stiffness charts. The mechanism laws and the sizing are `crate::nsm`'s.
//!
//! Input (one isolator):
//! `{mass_kg, target_frequency_hz, main_stiffness_n_per_m | allowable_static_deflection_m,
//!   bar_length_m | max_deflection_ratio, secondary_stiffness_n_per_m, stroke_m, variant?}`.
//! For a cabin, `cabin` replaces `mass_kg`: each mount is sized for its own share of the
//! weight from the modal analysis' statics. Instead of `target_frequency_hz`, an existing
//! mechanism is evaluated from `preload_compression_m` (spring-preloaded) or `preload_n`
//! (constant preload) with `main_stiffness_n_per_m` and `bar_length_m`.
//!
//! Files: the request's parsing in `parse.rs`, the cabin-wide sizing in `cabin.rs`, the
//! design families (thesis §4.1.3) in `families.rs`, the plots in `plots.rs`; here the types,
//! the kind and its summary.

mod cabin;
mod families;
mod parse;
mod plots;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::{AnalysisKind, Presentation, Reference};
use crate::cabin::Cabin;
use crate::error::InputError;
use crate::modal::{self, ModalTrouble};
use crate::nsm::sizing::{self, NsmSizing, SizingRequest, Variant};
use crate::nsm::Mechanism;
use crate::{AnalysisError, Control};
use cabin::cabin_sizing;
pub use families::{
    design_families, family_design, mechanism_of, DesignFamily, DesignVariant, BAR_LENGTH_FACTORS,
    PRELOAD_FACTORS, SECONDARY_STIFFNESS_FACTORS,
};
use parse::parse;
use plots::{curve_plots, family_plots};

/// The `nsm_sizing` analysis kind.
#[derive(Debug, Clone, Copy, Default)]
pub struct NsmSizingKind;

/// Input of the `nsm_sizing` kind (schema; the kind parses it field by field so errors carry
/// the exact JSON pointer). Give `mass_kg` (one isolator) or `cabin` (every mount sized for
/// its own static load); `target_frequency_hz` to size, or the preload to evaluate.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct NsmSizingRequest {
    /// A cabin spec: each mount is sized from its vertical static load.
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<crate::cabin::CabinSpec>))]
    pub cabin: Option<Value>,
    /// Mass carried by the isolator [kg].
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Target isolation frequency [Hz] (sizing).
    #[serde(default)]
    pub target_frequency_hz: Option<f64>,
    /// Main spring k1 [N/m]; or `allowable_static_deflection_m`.
    #[serde(default)]
    pub main_stiffness_n_per_m: Option<f64>,
    /// Allowable static deflection δ [m]: k1 = m g / δ.
    #[serde(default)]
    pub allowable_static_deflection_m: Option<f64>,
    /// Bar length L [m]; or `max_deflection_ratio`.
    #[serde(default)]
    pub bar_length_m: Option<f64>,
    /// Limit of |z|/L over the stroke; L = stroke / limit (default 0.5).
    #[serde(default)]
    pub max_deflection_ratio: Option<f64>,
    /// Secondary (preload) spring k2 per bar [N/m] (spring-preloaded variant).
    #[serde(default)]
    pub secondary_stiffness_n_per_m: Option<f64>,
    /// Evaluate an existing spring-preloaded mechanism with this preload compression Ls [m].
    #[serde(default)]
    pub preload_compression_m: Option<f64>,
    /// Evaluate an existing constant-preload mechanism with this preload P [N].
    #[serde(default)]
    pub preload_n: Option<f64>,
    /// Travel ± from the loaded position the design must allow [m].
    pub stroke_m: f64,
    #[serde(default)]
    pub variant: Variant,
}

/// A validated `nsm_sizing` input: only [`NsmSizingKind::parse`] builds one.
#[derive(Debug, Clone)]
pub struct NsmSizingInput(Task);

/// What the kind does, once parsed.
#[derive(Debug, Clone)]
enum Task {
    /// Size one isolator.
    Size(SizingRequest),
    /// Evaluate a given mechanism.
    Evaluate {
        mech: Mechanism,
        mass_kg: f64,
        stroke_m: f64,
    },
    /// Size every mount of a cabin from its static load.
    Cabin {
        cabin: Box<Cabin>,
        template: SizingRequest,
    },
}

/// One mount of a cabin-wide sizing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MountSizing {
    pub name: String,
    /// Vertical static load of the mount from the modal analysis' statics [N].
    pub static_load_n: f64,
    /// Mass this mount carries, load / g [kg].
    pub mass_kg: f64,
    pub sizing: NsmSizing,
}

/// Result of a cabin-wide sizing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct CabinNsmSizing {
    pub cabin_mass_kg: f64,
    pub target_frequency_hz: f64,
    pub mounts: Vec<MountSizing>,
}

/// The `nsm_sizing` kind's result: one isolator, or every mount of a cabin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(untagged)]
pub enum NsmSizingResult {
    Isolator(Box<NsmSizing>),
    Cabin(CabinNsmSizing),
}

/// What [`NsmSizingKind::compute`] gives: the report's `result` and the sizing's warnings
/// (they come out of the same scans as the numbers).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct NsmSizingOutput {
    pub result: NsmSizingResult,
    #[serde(skip)]
    pub warnings: Vec<String>,
}

impl From<NsmSizingOutput> for NsmSizingResult {
    fn from(o: NsmSizingOutput) -> Self {
        o.result
    }
}

impl AnalysisKind for NsmSizingKind {
    type Request = NsmSizingRequest;
    type Input = NsmSizingInput;
    type Output = NsmSizingOutput;
    type Result = NsmSizingResult;
    const REFERENCES: &'static [Reference] = &[Reference::Cabin];

    /// Parses and checks the input. For a cabin the statics are solved and every mount sized
    /// too, since a mechanism or a mount in tension cannot be sized.
    fn parse(request: NsmSizingRequest) -> Result<NsmSizingInput, InputError> {
        let task = parse(request)?;
        if let Task::Cabin { cabin, template } = &task {
            // Only a mechanism is refused: statics and sizing use k1, so an NSM mount whose
            // k(0) is not positive does not stop a cabin from being sized.
            if let Err(ModalTrouble::Mechanism(_)) =
                modal::solve(&cabin.mass_matrix(), &cabin.stiffness_matrix())
            {
                modal::solve_cabin(cabin, "/cabin")?;
            }
            cabin_sizing(cabin, template)?;
        }
        Ok(NsmSizingInput(task))
    }

    fn compute(plan: &NsmSizingInput, ctl: &dyn Control) -> Result<NsmSizingOutput, AnalysisError> {
        if ctl.is_cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        let (result, warnings) = match &plan.0 {
            Task::Size(req) => {
                let mech = sizing::design(req)
                    .map_err(|e| InputError::new(format!("/{}", e.field), e.detail))?;
                let (s, w) = sizing::evaluate(
                    &mech,
                    req.mass_kg,
                    req.stroke_m,
                    Some(req.target_frequency_hz),
                );
                (NsmSizingResult::Isolator(Box::new(s)), w)
            }
            Task::Evaluate {
                mech,
                mass_kg,
                stroke_m,
            } => {
                let (s, w) = sizing::evaluate(mech, *mass_kg, *stroke_m, None);
                (NsmSizingResult::Isolator(Box::new(s)), w)
            }
            Task::Cabin { cabin, template } => {
                let (r, w) = cabin_sizing(cabin, template)?;
                (NsmSizingResult::Cabin(r), w)
            }
        };
        ctl.progress(1.0);
        Ok(NsmSizingOutput { result, warnings })
    }

    fn present(plan: &NsmSizingInput, output: &NsmSizingOutput) -> Presentation {
        let (summary, plots, mut warnings) = match (&plan.0, &output.result) {
            (Task::Cabin { cabin, template }, NsmSizingResult::Cabin(r)) => {
                let mut summary = format!(
                    "{}NSM sizing of {} mounts for {:.2} Hz from the cabin's static loads ({:.0} kg in total).",
                    cabin.name().map(|n| format!("{n}: ")).unwrap_or_default(),
                    r.mounts.len(),
                    template.target_frequency_hz,
                    cabin.mass_kg()
                );
                for m in &r.mounts {
                    summary.push(' ');
                    summary.push_str(&isolator_summary(&m.sizing, Some(&m.name)));
                }
                let series: Vec<(String, &NsmSizing)> = r
                    .mounts
                    .iter()
                    .map(|m| (m.name.clone(), &m.sizing))
                    .collect();
                let mut warnings = cabin.warnings().to_vec();
                warnings.extend(output.warnings.iter().cloned());
                (summary, curve_plots(&series), warnings)
            }
            (_, NsmSizingResult::Isolator(s)) => (
                isolator_summary(s, None),
                curve_plots(&[("isolator".to_string(), s)]),
                output.warnings.clone(),
            ),
            (_, NsmSizingResult::Cabin(_)) => unreachable!("a cabin result comes from a cabin"),
        };
        // The model statement of the variant sized (a constant-preload report never speaks
        // of preload springs).
        let model = match &output.result {
            NsmSizingResult::Isolator(s) => Some(s.preload_spring_model.clone()),
            NsmSizingResult::Cabin(r) => r
                .mounts
                .first()
                .map(|m| m.sizing.preload_spring_model.clone()),
        };
        if let Some(model) = model {
            let prefix = if model == sizing::PRELOAD_SPRING_MODEL {
                "preload springs "
            } else {
                ""
            };
            warnings.push(format!("model assumption — {prefix}{model}"));
        }
        let mut plots = plots;
        plots.extend(family_plots(&output.result));
        Presentation {
            summary,
            plots,
            warnings,
        }
    }
}

fn mm(x: f64) -> String {
    format!("{:.1} mm", x * 1e3)
}

fn isolator_summary(s: &NsmSizing, mount: Option<&str>) -> String {
    let who = mount
        .map(|m| format!("Mount `{m}` ({:.1} kg)", s.mass_kg))
        .unwrap_or_else(|| format!("{:.3} kg", s.mass_kg));
    let target = match s.target_frequency_hz {
        Some(f) => format!(
            "sized for {f:.3} Hz: k_req = {:.4e} N/m",
            s.required_stiffness_n_per_m
        ),
        None => format!("evaluated: k(0) = {:.4e} N/m", s.stiffness_at_zero_n_per_m),
    };
    let preload = match (s.preload_compression_m, s.secondary_stiffness_n_per_m) {
        (Some(ls), Some(k2)) => format!(
            "preload P = {:.4e} N from k2 = {k2:.4e} N/m compressed Ls = {}",
            s.preload_n,
            mm(ls)
        ),
        _ => format!("constant preload P = {:.4e} N", s.preload_n),
    };
    let iso = s
        .isolation_frequency_hz
        .map(|f| format!("{f:.3} Hz"))
        .unwrap_or_else(|| "none (k(0) ≤ 0, unstable)".into());
    let lin = s
        .linear_spring_static_deflection_m
        .map(|d| {
            format!(
                "; a linear spring of the same frequency would sag {}",
                mm(d)
            )
        })
        .unwrap_or_default();
    let doubled = s
        .doubled_stiffness_deflection_m
        .map(|d| format!(", the stiffness doubles at ±{}", mm(d)))
        .unwrap_or_default();
    let payload: Vec<String> = s
        .payload_sensitivity
        .iter()
        .map(
            |p| match (p.equilibrium_shift_m, p.isolation_frequency_hz) {
                (Some(z), Some(f)) => format!(
                    "{:.0} % payload moves it {:+.1} mm to {f:.3} Hz",
                    p.payload_factor * 100.0,
                    z * 1e3
                ),
                _ => format!(
                    "{:.0} % payload has no stable equilibrium",
                    p.payload_factor * 100.0
                ),
            },
        )
        .collect();
    format!(
        "{who} {target}; main spring k1 = {:.4e} N/m ({:.3} Hz alone, static deflection {}{lin}); NSM k_NSM = {:.4e} N/m with bars L = {}, {preload}; isolation frequency {iso}. Linear (±10 %) within ±{}{doubled}; {}.",
        s.main_stiffness_n_per_m,
        s.main_spring_frequency_hz,
        mm(s.static_deflection_m),
        s.nsm_stiffness_n_per_m,
        mm(s.bar_length_m),
        mm(s.linear_range_m),
        payload.join(", ")
    )
}
