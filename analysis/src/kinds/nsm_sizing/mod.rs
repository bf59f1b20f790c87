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

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::{AnalysisKind, Presentation, Reference};
use crate::cabin::Cabin;
use crate::error::{Errors, InputError};
use crate::modal::{self, ModalTrouble, DEFLECTION_SPREAD_LIMIT_M};
use crate::nsm::sizing::{self, BarLength, MainSpring, NsmSizing, SizingRequest, Variant};
use crate::nsm::{ConstantPreloadNsm, Mechanism, SpringPreloadedNsm};
use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};
use crate::stats::min_max;
use crate::{AnalysisError, Control, STANDARD_GRAVITY_M_PER_S2};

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

fn parse(i: NsmSizingRequest) -> Result<Task, InputError> {
    let mut errs = Errors::default();
    for (name, v) in [
        ("mass_kg", i.mass_kg),
        ("target_frequency_hz", i.target_frequency_hz),
        ("main_stiffness_n_per_m", i.main_stiffness_n_per_m),
        (
            "allowable_static_deflection_m",
            i.allowable_static_deflection_m,
        ),
        ("bar_length_m", i.bar_length_m),
        ("secondary_stiffness_n_per_m", i.secondary_stiffness_n_per_m),
        ("stroke_m", Some(i.stroke_m)),
    ] {
        if let Some(x) = v {
            errs.positive(&format!("/{name}"), x);
        }
    }
    for (name, v) in [
        ("preload_compression_m", i.preload_compression_m),
        ("preload_n", i.preload_n),
    ] {
        if let Some(x) = v {
            errs.non_negative(&format!("/{name}"), x);
        }
    }
    if let Some(r) = i.max_deflection_ratio {
        if errs.finite("/max_deflection_ratio", r) {
            errs.rule(
                "/max_deflection_ratio",
                r > 0.0 && r < 1.0,
                "|z|/L limit must be in (0, 1): the mechanism is singular at |z| = L",
            );
        }
    }
    match (&i.cabin, i.mass_kg) {
        (Some(_), Some(_)) => errs.push(
            "/mass_kg",
            "give either cabin (sized per mount from its static loads) or mass_kg, not both",
        ),
        (None, None) => errs.push(
            "/mass_kg",
            "required: the mass carried by the isolator (or a cabin, sized per mount)",
        ),
        _ => {}
    }
    match (i.main_stiffness_n_per_m, i.allowable_static_deflection_m) {
        (Some(_), Some(_)) => errs.push(
            "/allowable_static_deflection_m",
            "give either main_stiffness_n_per_m or allowable_static_deflection_m, not both",
        ),
        (None, None) => errs.push(
            "/main_stiffness_n_per_m",
            "required: the main spring k1, or allowable_static_deflection_m to derive it (k1 = m g / δ)",
        ),
        _ => {}
    }
    if i.bar_length_m.is_some() && i.max_deflection_ratio.is_some() {
        errs.push(
            "/max_deflection_ratio",
            "give either bar_length_m or max_deflection_ratio, not both",
        );
    }
    let preload_given = match i.variant {
        Variant::SpringPreloaded => {
            if i.preload_n.is_some() {
                errs.push("/preload_n", "the spring-preloaded variant takes preload_compression_m (P = k2 Ls); preload_n is for variant constant_preload");
            }
            if i.secondary_stiffness_n_per_m.is_none() {
                errs.push("/secondary_stiffness_n_per_m", "required for the spring-preloaded variant: the preload spring rate k2 of each bar");
            }
            i.preload_compression_m.is_some()
        }
        Variant::ConstantPreload => {
            if i.preload_compression_m.is_some() {
                errs.push(
                    "/preload_compression_m",
                    "the constant-preload variant has no preload spring; give preload_n",
                );
            }
            if i.secondary_stiffness_n_per_m.is_some() {
                errs.push(
                    "/secondary_stiffness_n_per_m",
                    "the constant-preload variant has no preload spring",
                );
            }
            i.preload_n.is_some()
        }
    };
    let preload_field = match i.variant {
        Variant::SpringPreloaded => "/preload_compression_m",
        Variant::ConstantPreload => "/preload_n",
    };
    match (i.target_frequency_hz.is_some(), preload_given) {
        (true, true) => errs.push(preload_field, "give either target_frequency_hz (sizing) or the preload (evaluation of an existing mechanism), not both"),
        (false, false) => errs.push("/target_frequency_hz", "required: the target isolation frequency (or the preload, to evaluate an existing mechanism)"),
        (false, true) => {
            if i.cabin.is_some() {
                errs.push(preload_field, "a cabin is sized from a target frequency; to evaluate its NSM mounts use the modal or nonlinear_transmissibility analyses");
            }
            if i.main_stiffness_n_per_m.is_none() {
                errs.push("/main_stiffness_n_per_m", "evaluating a mechanism needs its main spring k1");
            }
            if i.bar_length_m.is_none() {
                errs.push("/bar_length_m", "evaluating a mechanism needs its bar length");
            }
        }
        (true, false) => {}
    }
    // Parse the cabin even when the rest has errors, so every problem is named in one pass.
    let cabin = match &i.cabin {
        Some(v) => match Cabin::from_json(v, "/cabin") {
            Ok(c) => Some(c),
            Err(e) => {
                errs.0.extend(e.errors);
                None
            }
        },
        None => None,
    };
    errs.into_result()?;

    let main_spring = match (i.main_stiffness_n_per_m, i.allowable_static_deflection_m) {
        (Some(k), _) => MainSpring::Stiffness(k),
        (None, Some(d)) => MainSpring::AllowableStaticDeflection(d),
        (None, None) => unreachable!("checked above"),
    };
    let bar_length = match (i.bar_length_m, i.max_deflection_ratio) {
        (Some(l), _) => BarLength::Given(l),
        (None, r) => {
            BarLength::MaxDeflectionRatio(r.unwrap_or(sizing::DEFAULT_MAX_DEFLECTION_RATIO))
        }
    };
    if let Some(f) = i.target_frequency_hz {
        let template = SizingRequest {
            mass_kg: i.mass_kg.unwrap_or(0.0),
            target_frequency_hz: f,
            main_spring,
            bar_length,
            variant: i.variant,
            secondary_stiffness_n_per_m: i.secondary_stiffness_n_per_m,
            stroke_m: i.stroke_m,
        };
        return Ok(match cabin {
            Some(c) => Task::Cabin {
                cabin: Box::new(c),
                template,
            },
            None => {
                sizing::design(&template)
                    .map_err(|e| InputError::new(format!("/{}", e.field), e.detail))?;
                Task::Size(template)
            }
        });
    }
    let (k1, l) = (
        i.main_stiffness_n_per_m.unwrap_or(0.0),
        i.bar_length_m.unwrap_or(0.0),
    );
    let mech = match i.variant {
        Variant::SpringPreloaded => Mechanism::SpringPreloaded(SpringPreloadedNsm {
            main_stiffness_n_per_m: k1,
            secondary_stiffness_n_per_m: i.secondary_stiffness_n_per_m.unwrap_or(0.0),
            bar_length_m: l,
            preload_compression_m: i.preload_compression_m.unwrap_or(0.0),
        }),
        Variant::ConstantPreload => Mechanism::ConstantPreload(ConstantPreloadNsm {
            main_stiffness_n_per_m: k1,
            preload_n: i.preload_n.unwrap_or(0.0),
            bar_length_m: l,
        }),
    };
    Ok(Task::Evaluate {
        mech,
        mass_kg: i.mass_kg.unwrap_or(0.0),
        stroke_m: i.stroke_m,
    })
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

fn cabin_sizing(
    cabin: &Cabin,
    template: &SizingRequest,
) -> Result<(CabinNsmSizing, Vec<String>), InputError> {
    let statics = modal::statics(cabin)?;
    let mut errs = Errors::default();
    let mut mounts = Vec::with_capacity(statics.len());
    let mut warnings = Vec::new();
    for (i, st) in statics.iter().enumerate() {
        let load = st.static_load_n[2];
        if load.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            errs.push(
                format!("/cabin/mounts/{i}"),
                format!("mount `{}` carries no weight ({load:.3} N under gravity): an NSM cannot be sized for it", st.name),
            );
            continue;
        }
        let mass = load / STANDARD_GRAVITY_M_PER_S2;
        let req = SizingRequest {
            mass_kg: mass,
            ..*template
        };
        match sizing::design(&req) {
            Ok(mech) => {
                let (s, w) =
                    sizing::evaluate(&mech, mass, req.stroke_m, Some(req.target_frequency_hz));
                warnings.extend(w.into_iter().map(|w| format!("mount `{}`: {w}", st.name)));
                mounts.push(MountSizing {
                    name: st.name.clone(),
                    static_load_n: load,
                    mass_kg: mass,
                    sizing: s,
                });
            }
            Err(e) => errs.push(
                format!("/{}", e.field),
                format!("mount `{}` ({mass:.3} kg): {}", st.name, e.detail),
            ),
        }
    }
    errs.into_result()?;
    // One k1 for unequal loads sags the mounts unequally: the cabin sits tilted (the modal
    // report's 2 mm practice); an allowable deflection gives every mount the same sag.
    let (lo, hi) = min_max(mounts.iter().map(|m| m.sizing.static_deflection_m));
    if mounts.len() > 1 && hi - lo > DEFLECTION_SPREAD_LIMIT_M {
        warnings.push(format!(
            "with one main spring k1 for all mounts the static deflections range {:.1}–{:.1} mm (more than 2 mm apart): the cabin sits tilted — give allowable_static_deflection_m to size k1 per mount for an equal sag",
            lo * 1e3,
            hi * 1e3
        ));
    }
    Ok((
        CabinNsmSizing {
            cabin_mass_kg: cabin.mass_kg(),
            target_frequency_hz: template.target_frequency_hz,
            mounts,
        },
        warnings,
    ))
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

/// F(z) and k(z) over the stroke (thesis Fig. 4-9: force and stiffness of the spring-preloaded
/// NSM against deflection): per isolator/mount the total (solid) and the mechanism's own part
/// (dashed: F_NSM, and k(z) − k1), with the ±linear range shaded; legend in the mounts' order,
/// axes on the data's domain (a total force of ±kN next to a zero would flatten the curve).
fn curve_plots(series: &[(String, &NsmSizing)]) -> Vec<Plot> {
    let labels: Vec<String> = series.iter().map(|(n, _)| n.clone()).collect();
    let mut force = Vec::new();
    let mut stiffness = Vec::new();
    let mut ranges = Vec::new();
    for (name, s) in series {
        for c in &s.curve {
            let z = c.deflection_m * 1e3;
            force.push(
                json!({"series": name, "deflection_mm": z, "part": "total", "value": c.force_n}),
            );
            force.push(
                json!({"series": name, "deflection_mm": z, "part": "NSM", "value": c.nsm_force_n}),
            );
            stiffness.push(json!({"series": name, "deflection_mm": z, "part": "total", "value": c.stiffness_n_per_m}));
            stiffness.push(json!({"series": name, "deflection_mm": z, "part": "NSM",
                                  "value": c.stiffness_n_per_m - s.main_stiffness_n_per_m}));
        }
        let r = s.linear_range_m.min(s.stroke_m);
        ranges.push(json!({"series": name, "from_mm": -r * 1e3, "to_mm": r * 1e3}));
    }
    let chart = |name: &str, title: &str, values: Vec<Value>, y_title: &str| {
        let x_domain = data_domain(
            values
                .iter()
                .chain(&ranges)
                .flat_map(|v| {
                    [
                        v["deflection_mm"].as_f64(),
                        v["from_mm"].as_f64(),
                        v["to_mm"].as_f64(),
                    ]
                })
                .flatten(),
            Scale::Linear,
        );
        let y_domain = data_domain(
            values.iter().filter_map(|v| v["value"].as_f64()),
            Scale::Linear,
        );
        let x = json!({"field": "deflection_mm", "type": "quantitative",
                       "title": "deflection z from the loaded position [mm] (shaded: linear range ±10 %)",
                       "scale": axis_scale(Scale::Linear, x_domain)});
        let color = ordered_color("series", &labels, None);
        Plot {
            name: name.into(),
            title: title.into(),
            spec: json!({
                "$schema": VEGA_LITE_SCHEMA,
                "title": title,
                "width": 560, "height": 320,
                "layer": [
                    {
                        "data": {"values": ranges},
                        "mark": {"type": "rect", "opacity": 0.12},
                        "encoding": {
                            "x": {"field": "from_mm", "type": "quantitative", "scale": axis_scale(Scale::Linear, x_domain)},
                            "x2": {"field": "to_mm"},
                            "color": color
                        }
                    },
                    {
                        "data": {"values": values},
                        "mark": {"type": "line", "tooltip": true, "clip": true},
                        "encoding": {
                            "x": x,
                            "y": {"field": "value", "type": "quantitative", "title": y_title,
                                  "scale": axis_scale(Scale::Linear, y_domain)},
                            "color": color,
                            "strokeDash": {"field": "part", "type": "nominal", "title": null,
                                           "scale": {"domain": ["total", "NSM"]}}
                        }
                    }
                ]
            }),
        }
    };
    vec![
        chart(
            "nsm_force",
            "NSM: force F(z) = k1 z + F_NSM(z) (thesis eq. 69, Fig. 4-9)",
            force,
            "force [N] (solid: total F, dashed: F_NSM)",
        ),
        chart(
            "nsm_stiffness",
            "NSM: stiffness k(z) = dF/dz (thesis eq. 71, Fig. 4-9)",
            stiffness,
            "stiffness [N/m] (solid: total k, dashed: k − k1)",
        ),
    ]
}

/// One parameter study of thesis §4.1.3 around a design (Figs. 4-10 to 4-12): the design and
/// variants of it, each evaluated by `nsm::sizing::evaluate` over the design's stroke with
/// the mechanism's own laws (eq. 69/71, or eq. 61/62 for a constant preload).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignFamily {
    /// The plot's name: `nsm_bar_length`, `nsm_secondary_stiffness` or `nsm_preload`.
    pub name: &'static str,
    /// What is varied and what is held, with the thesis figure.
    pub title: &'static str,
    /// In ascending order of the varied parameter; the design is one of them.
    pub variants: Vec<DesignVariant>,
}

/// One curve of a [`DesignFamily`].
#[derive(Debug, Clone, PartialEq)]
pub struct DesignVariant {
    /// Legend label, e.g. `L = 150.0 mm (design)`.
    pub label: String,
    /// The design itself (the main F(z), k(z) curves), not a variant of it.
    pub is_design: bool,
    pub mechanism: Mechanism,
    /// The evaluation over the design's stroke: `curve`, `stiffness_at_zero_n_per_m`,
    /// `linear_range_m`, … of this variant.
    pub evaluation: NsmSizing,
}

/// Factors on the bar length L of Fig. 4-10. The preload scales with L (`P/L` held), so
/// `k(0) = k1 − 2P/L` stays the required stiffness: "since the stiffness is known the preload
/// and the length are dependent on each other" (thesis §4.1.3). With k2 held the compression
/// scales too (`Ls = P/k2`).
pub const BAR_LENGTH_FACTORS: [f64; 4] = [0.75, 1.0, 1.5, 2.0];
/// Factors on k2 of Fig. 4-11, at the same preload (`Ls = P/k2`, so Ls is divided by them).
pub const SECONDARY_STIFFNESS_FACTORS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
/// Factors on the preload P of Fig. 4-12, at the same L and k2 (Ls scales with P). A variant
/// whose k(0) would not be positive (a mechanism that snaps through) is left out.
pub const PRELOAD_FACTORS: [f64; 4] = [0.5, 0.75, 1.0, 1.25];

/// The mechanism a sizing result describes (its k1, L and preload, k2 and Ls).
pub fn mechanism_of(s: &NsmSizing) -> Mechanism {
    match (s.secondary_stiffness_n_per_m, s.preload_compression_m) {
        (Some(k2), Some(ls)) => Mechanism::SpringPreloaded(SpringPreloadedNsm {
            main_stiffness_n_per_m: s.main_stiffness_n_per_m,
            secondary_stiffness_n_per_m: k2,
            bar_length_m: s.bar_length_m,
            preload_compression_m: ls,
        }),
        _ => Mechanism::ConstantPreload(ConstantPreloadNsm {
            main_stiffness_n_per_m: s.main_stiffness_n_per_m,
            preload_n: s.preload_n,
            bar_length_m: s.bar_length_m,
        }),
    }
}

/// The three studies of thesis Figs. 4-10 to 4-12 around the design `s`: other bar lengths
/// at the same k(0), other secondary springs at the same preload (spring-preloaded variant
/// only: a constant preload has no k2), other preloads at the same bar length. A factor of 1
/// is the design itself, evaluated exactly as the main curves were.
pub fn design_families(s: &NsmSizing) -> Vec<DesignFamily> {
    let design = mechanism_of(s);
    let evaluate =
        |m: &Mechanism| sizing::evaluate(m, s.mass_kg, s.stroke_m, s.target_frequency_hz).0;
    let variant = |m: Mechanism, label: String, is_design: bool| DesignVariant {
        label: if is_design {
            format!("{label} (design)")
        } else {
            label
        },
        is_design,
        mechanism: m,
        evaluation: evaluate(&m),
    };
    let mut out = Vec::new();

    let bar = BAR_LENGTH_FACTORS
        .iter()
        // A bar shorter than the stroke needs (|z| → L) would draw only the singularity.
        .filter(|&&f| f == 1.0 || s.stroke_m < sizing::SINGULAR_STROKE_RATIO * f * s.bar_length_m)
        .map(|&f| {
            let m = match design {
                Mechanism::SpringPreloaded(n) => Mechanism::SpringPreloaded(SpringPreloadedNsm {
                    bar_length_m: n.bar_length_m * f,
                    preload_compression_m: n.preload_compression_m * f,
                    ..n
                }),
                Mechanism::ConstantPreload(c) => Mechanism::ConstantPreload(ConstantPreloadNsm {
                    bar_length_m: c.bar_length_m * f,
                    preload_n: c.preload_n * f,
                    ..c
                }),
            };
            variant(m, format!("L = {:.1} mm", m.bar_length_m() * 1e3), f == 1.0)
        })
        .collect();
    out.push(DesignFamily {
        name: "nsm_bar_length",
        title: "NSM: bar length L at the same k(0), the preload P ∝ L (thesis Fig. 4-10)",
        variants: bar,
    });

    if let Mechanism::SpringPreloaded(n) = design {
        let k2 = SECONDARY_STIFFNESS_FACTORS
            .iter()
            .map(|&f| {
                let m = SpringPreloadedNsm {
                    secondary_stiffness_n_per_m: n.secondary_stiffness_n_per_m * f,
                    preload_compression_m: n.preload_compression_m / f,
                    ..n
                };
                variant(
                    Mechanism::SpringPreloaded(m),
                    format!("k2 = {:.3e} N/m", m.secondary_stiffness_n_per_m),
                    f == 1.0,
                )
            })
            .collect();
        out.push(DesignFamily {
            name: "nsm_secondary_stiffness",
            title: "NSM: secondary spring k2 at the same preload P = k2 Ls (thesis Fig. 4-11)",
            variants: k2,
        });
    }

    let preload = PRELOAD_FACTORS
        .iter()
        .filter_map(|&f| {
            let m = match design {
                Mechanism::SpringPreloaded(n) => Mechanism::SpringPreloaded(SpringPreloadedNsm {
                    preload_compression_m: n.preload_compression_m * f,
                    ..n
                }),
                Mechanism::ConstantPreload(c) => Mechanism::ConstantPreload(ConstantPreloadNsm {
                    preload_n: c.preload_n * f,
                    ..c
                }),
            };
            (f == 1.0 || m.stiffness_at_zero_n_per_m() > 0.0)
                .then(|| variant(m, format!("P = {:.3e} N", m.preload_n()), f == 1.0))
        })
        .collect();
    out.push(DesignFamily {
        name: "nsm_preload",
        title: "NSM: preload P at the same bar length, k(0) = k1 − 2P/L (thesis Fig. 4-12)",
        variants: preload,
    });
    out
}

/// The design whose families a report shows: the isolator, or for a cabin the mount carrying
/// the largest static load (the first of equals), with its name.
pub fn family_design(r: &NsmSizingResult) -> Option<(Option<&str>, &NsmSizing)> {
    match r {
        NsmSizingResult::Isolator(s) => Some((None, s)),
        NsmSizingResult::Cabin(c) => c
            .mounts
            .iter()
            .fold(None, |best: Option<&MountSizing>, m| match best {
                Some(b) if b.static_load_n >= m.static_load_n => Some(b),
                _ => Some(m),
            })
            .map(|m| (Some(m.name.as_str()), &m.sizing)),
    }
}

/// A family as a Vega-Lite plot: F(z) above k(z), one colour per variant in the family's
/// order, axes on the data's domain.
fn family_plot(f: &DesignFamily, mount: Option<&str>) -> Plot {
    let labels: Vec<String> = f.variants.iter().map(|v| v.label.clone()).collect();
    let rows: Vec<Value> = f
        .variants
        .iter()
        .flat_map(|v| {
            v.evaluation.curve.iter().map(|c| {
                json!({"series": v.label, "deflection_mm": c.deflection_m * 1e3,
                       "force_n": c.force_n, "stiffness_n_per_m": c.stiffness_n_per_m})
            })
        })
        .collect();
    let domain =
        |field: &str| data_domain(rows.iter().filter_map(|r| r[field].as_f64()), Scale::Linear);
    let x = json!({"field": "deflection_mm", "type": "quantitative",
                   "title": "deflection z from the loaded position [mm]",
                   "scale": axis_scale(Scale::Linear, domain("deflection_mm"))});
    let color = ordered_color("series", &labels, None);
    let panel = |field: &str, y_title: &str| {
        json!({
            "width": 560, "height": 240,
            "mark": {"type": "line", "tooltip": true, "clip": true},
            "encoding": {
                "x": x, "color": color,
                "y": {"field": field, "type": "quantitative", "title": y_title,
                      "scale": axis_scale(Scale::Linear, domain(field))}
            }
        })
    };
    let title = match mount {
        Some(m) => format!("{}, mount `{m}` (the largest static load)", f.title),
        None => f.title.to_string(),
    };
    Plot {
        name: f.name.into(),
        title: title.clone(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            "data": {"values": rows},
            "vconcat": [
                panel("force_n", "force F(z) [N] (eq. 69)"),
                panel("stiffness_n_per_m", "stiffness k(z) [N/m] (eq. 71)")
            ]
        }),
    }
}

/// The family plots of a result (see [`family_design`], [`design_families`]).
fn family_plots(r: &NsmSizingResult) -> Vec<Plot> {
    family_design(r)
        .map(|(mount, s)| {
            design_families(s)
                .iter()
                .map(|f| family_plot(f, mount))
                .collect()
        })
        .unwrap_or_default()
}
