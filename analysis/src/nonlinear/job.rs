//! The `nonlinear_transmissibility` job: input parsing, parallel sweeps, result, report.
//!
//! Input: `{isolator: {...}}` (1 DOF) or `{cabin: {...}, base_direction}` (6 DOF), plus
//! `base_amplitudes_m` (default 5, 10, 25 mm as in the thesis), `frequencies_hz` (a list or
//! `{start, stop, points, spacing}`), `sweep: up | down | both` (default both),
//! `method: time_domain | continuation` (default time_domain), optional `time_domain`
//! tolerances.

use std::sync::{Arc, Mutex};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::continuation::{self, ContinuationOptions, CurveOutcome};
use super::model::{CurvePoint, CurvePoint6, EndStop, Fold, Oscillator1, PointOutcome};
use super::time_domain::{self, SweepDirection, TimeDomainOptions};
use super::Cabin6;
use crate::cabin::Cabin;
use crate::error::{from_value, Errors, InputError};
use crate::nsm::SpringPreloadedNsm;
use crate::plot::VEGA_LITE_SCHEMA;
use crate::report::{Plot, Report};
use crate::{AnalysisError, Control};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Thesis eq. 79: 3 % of critical at k(0) unless given.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.03;
/// Thesis §4.2.3 / §4.3.5 base amplitudes.
pub const DEFAULT_BASE_AMPLITUDES_M: [f64; 3] = [0.005, 0.010, 0.025];
/// Default stroke limit as a fraction of the bar length (issue 4).
pub const DEFAULT_STROKE_LIMIT_RATIO: f64 = 0.95;
/// Neighbouring converged points whose amplitudes differ by more than this factor mark a jump.
/// The flank of a linear 3 %-damped peak changes by ≤ 1.4× per 2 % frequency step; a jump
/// between the branches of a hardening isolator is several times that.
pub const JUMP_FACTOR: f64 = 2.0;

/// Sweep directions requested.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum SweepSpec {
    Up,
    Down,
    #[default]
    Both,
}

/// Solution method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Method {
    #[default]
    TimeDomain,
    Continuation,
}

/// Base excitation direction of the 6-DOF analysis (thesis §4.3.5: no base rotations).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum BaseDirection {
    Surge,
    Sway,
    #[default]
    Heave,
}

impl BaseDirection {
    pub fn dof(self) -> usize {
        match self {
            BaseDirection::Surge => 0,
            BaseDirection::Sway => 1,
            BaseDirection::Heave => 2,
        }
    }
}

/// End stops: a stiff contact spring engaging at ±gap (the hardware's travel).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct EndStopSpec {
    /// Relative travel at which the stop engages [m] (default: the stroke limit).
    #[serde(default)]
    pub gap_m: Option<f64>,
    pub contact_stiffness_n_per_m: f64,
}

/// The 1-DOF NSM isolator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct IsolatorSpec {
    pub mass_kg: f64,
    pub main_stiffness_n_per_m: f64,
    pub secondary_stiffness_n_per_m: f64,
    pub bar_length_m: f64,
    pub preload_compression_m: f64,
    /// Damping ratio at k(0): `c = 2ζ√(m k(0))` (default 0.03, thesis eq. 79).
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// Viscous damping on the relative velocity [N·s/m] instead of a ratio.
    #[serde(default)]
    pub damping_n_s_per_m: Option<f64>,
    /// |z − z_b| at which a point is `stroke_exceeded` [m] (default 0.95 L).
    #[serde(default)]
    pub stroke_limit_m: Option<f64>,
    /// Optional end stops; they replace the stroke cut-off.
    #[serde(default)]
    pub end_stop: Option<EndStopSpec>,
}

/// Time-domain tolerances (all optional).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct TimeDomainSpec {
    #[serde(default)]
    pub steady_tolerance: Option<f64>,
    #[serde(default)]
    pub max_periods: Option<usize>,
    #[serde(default)]
    pub rtol: Option<f64>,
    #[serde(default)]
    pub samples_per_period: Option<usize>,
    /// Poincaré-map extrapolation to accelerate the transient's decay (default true).
    #[serde(default)]
    pub extrapolate: Option<bool>,
}

/// Input of the `nonlinear_transmissibility` kind (schema; the job parses it field by field
/// so errors carry the exact JSON pointer). Give `isolator` (1 DOF) or `cabin` (6 DOF).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct NonlinearInput {
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<IsolatorSpec>))]
    pub isolator: Option<Value>,
    /// A cabin spec whose mounts carry `nsm` elements.
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<crate::cabin::CabinSpec>))]
    pub cabin: Option<Value>,
    /// 6 DOF: base excitation direction (default heave).
    #[serde(default)]
    pub base_direction: Option<BaseDirection>,
    /// Base amplitudes A [m] (default 0.005, 0.010, 0.025).
    #[serde(default)]
    pub base_amplitudes_m: Option<Vec<f64>>,
    /// Frequencies [Hz]: a list or `{start, stop, points, spacing}`.
    #[cfg_attr(feature = "openapi", schema(value_type = crate::grid::GridSpec))]
    pub frequencies_hz: Value,
    #[serde(default)]
    pub sweep: SweepSpec,
    #[serde(default)]
    pub method: Method,
    /// 6 DOF: stroke limit as a fraction of each NSM's bar length (default 0.95).
    #[serde(default)]
    pub stroke_limit_ratio: Option<f64>,
    /// 6 DOF: end stops at every NSM mount.
    #[serde(default)]
    pub end_stop: Option<EndStopSpec>,
    #[serde(default)]
    pub time_domain: Option<TimeDomainSpec>,
    /// Options of the continuation method (all optional).
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<ContinuationOptions>))]
    pub continuation: Option<Value>,
}

/// The parsed job.
#[derive(Debug, Clone)]
pub(crate) struct Job {
    model: Model,
    amplitudes_m: Vec<f64>,
    frequencies_hz: Vec<f64>,
    directions: Vec<SweepDirection>,
    method: Method,
    opts: TimeDomainOptions,
    copts: ContinuationOptions,
}

#[derive(Debug, Clone)]
enum Model {
    Isolator {
        osc: Oscillator1,
        spec: IsolatorSpec,
        damping_ratio: f64,
    },
    Cabin {
        cabin6: Box<Cabin6>,
        cabin: Box<Cabin>,
        direction: BaseDirection,
    },
}

fn parse_end_stop(
    errs: &mut Errors,
    p: &str,
    es: &EndStopSpec,
    stroke_limit_m: f64,
    bar_length_m: f64,
) -> Option<EndStop> {
    let gap = es.gap_m.unwrap_or(stroke_limit_m);
    let mut ok = true;
    if let Some(g) = es.gap_m {
        let q = format!("{p}/gap_m");
        if !errs.finite(&q, g) || g <= 0.0 || g >= bar_length_m {
            errs.push(q, format!("the stop must engage inside the mechanism's domain: 0 < gap < L = {bar_length_m} m"));
            ok = false;
        }
    }
    let q = format!("{p}/contact_stiffness_n_per_m");
    if !errs.finite(&q, es.contact_stiffness_n_per_m) || es.contact_stiffness_n_per_m <= 0.0 {
        errs.push(q, "must be > 0");
        ok = false;
    }
    ok.then_some(EndStop {
        gap_m: gap,
        contact_stiffness_n_per_m: es.contact_stiffness_n_per_m,
    })
}

pub(crate) fn parse(input: &Value) -> Result<Job, InputError> {
    let i: NonlinearInput = from_value(input, "")?;
    let mut errs = Errors::default();
    let amplitudes_m = i
        .base_amplitudes_m
        .clone()
        .unwrap_or_else(|| DEFAULT_BASE_AMPLITUDES_M.to_vec());
    if amplitudes_m.is_empty() {
        errs.push(
            "/base_amplitudes_m",
            "at least one base amplitude is required",
        );
    }
    for (k, a) in amplitudes_m.iter().enumerate() {
        let p = format!("/base_amplitudes_m/{k}");
        if errs.finite(&p, *a) && *a <= 0.0 {
            errs.push(p, "base amplitude must be > 0 m");
        }
    }
    let frequencies_hz = match crate::grid::parse(&i.frequencies_hz, "/frequencies_hz") {
        Ok(f) => f,
        Err(e) => {
            errs.0.extend(e.errors);
            Vec::new()
        }
    };
    let copts = match &i.continuation {
        Some(v) => match from_value::<ContinuationOptions>(v, "/continuation") {
            Ok(o) => o,
            Err(e) => {
                errs.0.extend(e.errors);
                ContinuationOptions::default()
            }
        },
        None => ContinuationOptions::default(),
    };
    if i.method == Method::Continuation {
        if i.time_domain.is_some() {
            errs.push(
                "/time_domain",
                "time-domain options apply to method time_domain only",
            );
        }
        let (lo, hi) = frequency_range(&frequencies_hz);
        if !frequencies_hz.is_empty() && hi <= lo {
            errs.push("/frequencies_hz", "continuation follows the curve over a range: give at least two distinct frequencies > 0 Hz");
        }
    } else if i.continuation.is_some() {
        errs.push(
            "/continuation",
            "continuation options apply to method continuation only",
        );
    }
    let mut opts = TimeDomainOptions::default();
    if let Some(td) = &i.time_domain {
        if let Some(v) = td.steady_tolerance {
            if errs.finite("/time_domain/steady_tolerance", v) && !(v > 0.0 && v < 0.1) {
                errs.push("/time_domain/steady_tolerance", "must be in (0, 0.1)");
            }
            opts.steady_tolerance = v;
        }
        if let Some(v) = td.rtol {
            if errs.finite("/time_domain/rtol", v) && !(1e-13..=1e-4).contains(&v) {
                errs.push("/time_domain/rtol", "must be in [1e-13, 1e-4]");
            }
            opts.rtol = v;
        }
        if let Some(v) = td.max_periods {
            if !(10..=1_000_000).contains(&v) {
                errs.push("/time_domain/max_periods", "must be in 10..=1000000");
            }
            opts.max_periods = v;
        }
        if let Some(v) = td.samples_per_period {
            if !(16..=4096).contains(&v) {
                errs.push("/time_domain/samples_per_period", "must be in 16..=4096");
            }
            opts.samples_per_period = v;
        }
        if let Some(v) = td.extrapolate {
            opts.extrapolate = v;
        }
    }
    let model = match (&i.isolator, &i.cabin) {
        (Some(_), Some(_)) => {
            errs.push(
                "/cabin",
                "give either isolator (1 DOF) or cabin (6 DOF), not both",
            );
            None
        }
        (None, None) => {
            errs.push(
                "/isolator",
                "required: the 1-DOF isolator (or a cabin with NSM mounts)",
            );
            None
        }
        (Some(v), None) => {
            for (f, present) in [
                ("/base_direction", i.base_direction.is_some()),
                ("/stroke_limit_ratio", i.stroke_limit_ratio.is_some()),
                ("/end_stop", i.end_stop.is_some()),
            ] {
                if present {
                    errs.push(f, "applies to a cabin only; the isolator takes stroke_limit_m and end_stop itself");
                }
            }
            match from_value::<IsolatorSpec>(v, "/isolator") {
                Ok(spec) => parse_isolator(&mut errs, spec),
                Err(e) => {
                    errs.0.extend(e.errors);
                    None
                }
            }
        }
        (None, Some(v)) => {
            let ratio = i.stroke_limit_ratio.unwrap_or(DEFAULT_STROKE_LIMIT_RATIO);
            if errs.finite("/stroke_limit_ratio", ratio) && !(ratio > 0.0 && ratio < 1.0) {
                errs.push(
                    "/stroke_limit_ratio",
                    "must be in (0, 1): the mechanism is singular at |z| = L",
                );
            }
            match Cabin::from_json(v, "/cabin") {
                Ok(cabin) => parse_cabin(
                    &mut errs,
                    cabin,
                    i.base_direction.unwrap_or_default(),
                    ratio,
                    i.end_stop.as_ref(),
                ),
                Err(e) => {
                    errs.0.extend(e.errors);
                    None
                }
            }
        }
    };
    errs.into_result()?;
    let model = model.expect("no errors means a model");
    if i.method == Method::TimeDomain {
        // A steady state is detected by the transient dying out: without damping it never does.
        match &model {
            Model::Isolator { osc, .. } if osc.damping_n_s_per_m <= 0.0 => {
                let field = if i
                    .isolator
                    .as_ref()
                    .is_some_and(|v| v.get("damping_n_s_per_m").is_some())
                {
                    "/isolator/damping_n_s_per_m"
                } else {
                    "/isolator/damping_ratio"
                };
                return Err(InputError::new(
                    field,
                    "must be > 0 for method time_domain: an undamped isolator never settles to a steady state (use method continuation for the undamped curve)",
                ));
            }
            Model::Cabin { cabin6, .. } if time_domain::slowest_decay_rate_per_s(cabin6) <= 0.0 => {
                return Err(InputError::new(
                    "/cabin/mounts",
                    "a mode of the cabin has no damping: the time-domain method needs the transients of every mode to decay — give the mounts damping_ratio or damping_n_s_per_m, or the cabin a modal_damping_ratio",
                ));
            }
            _ => {}
        }
    }
    let directions = match i.sweep {
        SweepSpec::Up => vec![SweepDirection::Up],
        SweepSpec::Down => vec![SweepDirection::Down],
        SweepSpec::Both => vec![SweepDirection::Up, SweepDirection::Down],
    };
    Ok(Job {
        model,
        amplitudes_m,
        frequencies_hz,
        directions,
        method: i.method,
        opts,
        copts,
    })
}

fn parse_isolator(errs: &mut Errors, spec: IsolatorSpec) -> Option<Model> {
    let before = errs.0.len();
    let p = |f: &str| format!("/isolator/{f}");
    for (f, v, strict) in [
        ("mass_kg", spec.mass_kg, true),
        ("main_stiffness_n_per_m", spec.main_stiffness_n_per_m, true),
        (
            "secondary_stiffness_n_per_m",
            spec.secondary_stiffness_n_per_m,
            false,
        ),
        ("bar_length_m", spec.bar_length_m, true),
        ("preload_compression_m", spec.preload_compression_m, false),
    ] {
        if errs.finite(&p(f), v) && (v < 0.0 || (strict && v == 0.0)) {
            errs.push(
                p(f),
                if strict {
                    "must be > 0"
                } else {
                    "must be ≥ 0"
                },
            );
        }
    }
    if errs.0.len() != before {
        return None;
    }
    let nsm = SpringPreloadedNsm {
        main_stiffness_n_per_m: spec.main_stiffness_n_per_m,
        secondary_stiffness_n_per_m: spec.secondary_stiffness_n_per_m,
        bar_length_m: spec.bar_length_m,
        preload_compression_m: spec.preload_compression_m,
    };
    let k0 = nsm.stiffness_at_zero_n_per_m();
    if k0 <= 0.0 {
        errs.push(
            p("preload_compression_m"),
            format!("k(0) = k1 − 2 k2 Ls / L = {k0:.6e} N/m ≤ 0: the loaded position is unstable (snap-through), there is no response about it — reduce the preload"),
        );
        return None;
    }
    let (c, zeta) = match (spec.damping_ratio, spec.damping_n_s_per_m) {
        (Some(_), Some(_)) => {
            errs.push(
                p("damping_n_s_per_m"),
                "give either damping_ratio or damping_n_s_per_m, not both",
            );
            return None;
        }
        (None, Some(c)) => {
            if !errs.finite(&p("damping_n_s_per_m"), c) || c < 0.0 {
                errs.push(p("damping_n_s_per_m"), "must be ≥ 0");
                return None;
            }
            (c, c / (2.0 * (spec.mass_kg * k0).sqrt()))
        }
        (z, None) => {
            let z = z.unwrap_or(DEFAULT_DAMPING_RATIO);
            if !errs.finite(&p("damping_ratio"), z) || !(0.0..=10.0).contains(&z) {
                errs.push(p("damping_ratio"), "must be in [0, 10]");
                return None;
            }
            (2.0 * z * (spec.mass_kg * k0).sqrt(), z)
        }
    };
    let l = spec.bar_length_m;
    let stroke = spec
        .stroke_limit_m
        .unwrap_or(DEFAULT_STROKE_LIMIT_RATIO * l);
    if let Some(s) = spec.stroke_limit_m {
        if !errs.finite(&p("stroke_limit_m"), s) || s <= 0.0 || s >= l {
            errs.push(
                p("stroke_limit_m"),
                format!("must be in (0, L = {l} m): the mechanism is singular at |z − z_b| = L"),
            );
            return None;
        }
    }
    let end_stop = match &spec.end_stop {
        Some(es) => Some(parse_end_stop(errs, &p("end_stop"), es, stroke, l)?),
        None => None,
    };
    let osc = Oscillator1 {
        mass_kg: spec.mass_kg,
        damping_n_s_per_m: c,
        element: Arc::new(nsm),
        stroke_limit_m: stroke,
        end_stop,
    };
    Some(Model::Isolator {
        osc,
        spec,
        damping_ratio: zeta,
    })
}

fn parse_cabin(
    errs: &mut Errors,
    cabin: Cabin,
    direction: BaseDirection,
    ratio: f64,
    end_stop: Option<&EndStopSpec>,
) -> Option<Model> {
    if !cabin.mounts.iter().any(|m| m.nsm.is_some()) {
        errs.push("/cabin/mounts", "no mount has an `nsm` element: the cabin is linear — use the transmissibility analysis");
        return None;
    }
    if cabin.has_dynamic_mounts() {
        errs.push(
            "/cabin/mounts",
            "frequency-dependent mounts (dynamic_stiffness) have no time-domain model: give constant stiffness for the nonlinear analysis",
        );
        return None;
    }
    if cabin
        .mounts
        .iter()
        .any(|m| m.loss_factor.iter().any(|e| *e > 0.0))
    {
        errs.push(
            "/cabin/mounts",
            "a hysteretic loss factor has no time-domain model: give viscous damping (damping_n_s_per_m or damping_ratio) for the nonlinear analysis",
        );
        return None;
    }
    if let Err(e) = crate::modal::solve_cabin(&cabin, "/cabin") {
        errs.0.extend(e.errors);
        return None;
    }
    let min_l = cabin
        .mounts
        .iter()
        .filter_map(|m| m.nsm.map(|n| n.bar_length_m))
        .fold(f64::INFINITY, f64::min);
    let stop = match end_stop {
        Some(es) => Some(parse_end_stop(errs, "/end_stop", es, ratio * min_l, min_l)?),
        None => None,
    };
    let cabin6 = Cabin6::from_cabin_with(&cabin, ratio, stop);
    Some(Model::Cabin {
        cabin6: Box::new(cabin6),
        cabin: Box::new(cabin),
        direction,
    })
}

/// Checks a `nonlinear_transmissibility` input without computing (parse only).
pub fn validate(input: &Value) -> Result<(), InputError> {
    parse(input).map(|_| ())
}

/// One swept curve of the 1-DOF isolator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Curve {
    pub base_amplitude_m: f64,
    /// Sweep direction (time domain); `null` for a continuation curve, which holds both
    /// stable branches and the unstable one between the folds.
    pub sweep: Option<SweepDirection>,
    pub method: Method,
    /// Time domain: ascending frequency. Continuation: arclength order.
    pub points: Vec<CurvePoint>,
    /// How a continuation curve ended (`null` for time-domain sweeps).
    pub continuation_outcome: Option<CurveOutcome>,
}

/// One swept curve of the cabin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Curve6 {
    pub base_amplitude_m: f64,
    pub sweep: Option<SweepDirection>,
    pub method: Method,
    pub points: Vec<CurvePoint6>,
    pub continuation_outcome: Option<CurveOutcome>,
}

/// Kind of a jump.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum JumpKind {
    /// The response falls to the lower branch (up-sweep of a hardening isolator).
    JumpDown,
    /// The response rises to the upper branch (down-sweep).
    JumpUp,
    /// A turning point found by continuation.
    Fold,
}

/// A jump of a sweep (time domain: between two neighbouring points) or a fold (continuation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FoldReport {
    pub base_amplitude_m: f64,
    pub sweep: Option<SweepDirection>,
    pub kind: JumpKind,
    /// The last point before the jump (time domain) or the fold (continuation) [Hz].
    pub frequency_hz: f64,
    pub response_amplitude_m: f64,
    /// The first point after the jump [Hz] (time domain); the fold lies in between.
    pub next_frequency_hz: Option<f64>,
    pub next_response_amplitude_m: Option<f64>,
}

/// Linearised (k(0)) SDOF transmissibility for reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct LinearPoint {
    pub frequency_hz: f64,
    pub transmissibility: f64,
}

/// Counts of the point outcomes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct OutcomeCounts {
    pub converged: usize,
    pub not_converged: usize,
    pub stroke_exceeded: usize,
}

/// Result of the 1-DOF analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct IsolatorResult {
    pub isolator: IsolatorSpec,
    /// k(0) [N/m] and the linearised natural frequency [Hz].
    pub stiffness_at_zero_n_per_m: f64,
    pub natural_frequency_hz: f64,
    pub damping_n_s_per_m: f64,
    pub damping_ratio: f64,
    pub stroke_limit_m: f64,
    pub curves: Vec<Curve>,
    pub folds: Vec<FoldReport>,
    pub outcomes: OutcomeCounts,
    /// The linear isolator with k(0) and the same damping (thesis §4.2.2).
    pub linear_reference: Vec<LinearPoint>,
    /// Steady-state tolerance used (estimated remaining error / amplitude).
    pub steady_tolerance: f64,
}

/// A point of the cabin where the stroke was exceeded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct StrokeExceedance {
    pub base_amplitude_m: f64,
    pub sweep: Option<SweepDirection>,
    pub frequency_hz: f64,
    pub mount: String,
}

/// Result of the 6-DOF analysis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct CabinResult {
    pub base_direction: BaseDirection,
    /// Names of the points in `point_amplitude_m` order.
    pub points: Vec<String>,
    /// Mounts with an NSM and their stroke limits [m].
    pub nsm_mounts: Vec<String>,
    pub stroke_limits_m: Vec<f64>,
    pub curves: Vec<Curve6>,
    pub folds: Vec<FoldReport>,
    pub outcomes: OutcomeCounts,
    pub stroke_exceedances: Vec<StrokeExceedance>,
    pub steady_tolerance: f64,
}

/// The `nonlinear_transmissibility` kind's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(untagged)]
pub enum NonlinearResult {
    Isolator(IsolatorResult),
    Cabin(CabinResult),
}

/// Progress over all points of all curves, monotone under parallel sweeps.
struct Progress<'a> {
    ctl: &'a dyn Control,
    done: Mutex<usize>,
    total: usize,
}

impl Progress<'_> {
    fn tick(&self) {
        let mut d = self.done.lock().unwrap_or_else(|e| e.into_inner());
        *d += 1;
        self.ctl.progress(*d as f64 / self.total.max(1) as f64);
    }
}

/// Jumps of one time-domain sweep: neighbouring converged points differing by > [`JUMP_FACTOR`].
fn jumps(a: f64, dir: SweepDirection, pts: &[(f64, Option<f64>, bool)]) -> Vec<FoldReport> {
    let mut out = Vec::new();
    let order: Vec<usize> = match dir {
        SweepDirection::Up => (0..pts.len()).collect(),
        SweepDirection::Down => (0..pts.len()).rev().collect(),
    };
    for w in order.windows(2) {
        let (p, q) = (&pts[w[0]], &pts[w[1]]);
        let (Some(x), Some(y)) = (p.1, q.1) else {
            continue;
        };
        if !(p.2 && q.2) || x <= 0.0 || y <= 0.0 {
            continue;
        }
        let kind = if x > JUMP_FACTOR * y {
            JumpKind::JumpDown
        } else if y > JUMP_FACTOR * x {
            JumpKind::JumpUp
        } else {
            continue;
        };
        out.push(FoldReport {
            base_amplitude_m: a,
            sweep: Some(dir),
            kind,
            frequency_hz: p.0,
            response_amplitude_m: x,
            next_frequency_hz: Some(q.0),
            next_response_amplitude_m: Some(y),
        });
    }
    out
}

fn count(outcomes: impl Iterator<Item = PointOutcome>) -> OutcomeCounts {
    let mut c = OutcomeCounts::default();
    for o in outcomes {
        match o {
            PointOutcome::Converged => c.converged += 1,
            PointOutcome::NotConverged => c.not_converged += 1,
            PointOutcome::StrokeExceeded => c.stroke_exceeded += 1,
        }
    }
    c
}

fn fold_reports(a: f64, folds: &[Fold]) -> Vec<FoldReport> {
    folds
        .iter()
        .map(|f| FoldReport {
            base_amplitude_m: a,
            sweep: None,
            kind: JumpKind::Fold,
            frequency_hz: f.frequency_hz,
            response_amplitude_m: f.response_amplitude_m,
            next_frequency_hz: None,
            next_response_amplitude_m: None,
        })
        .collect()
}

fn frequency_range(f: &[f64]) -> (f64, f64) {
    f.iter()
        .filter(|f| **f > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)))
}

/// Computes the job's result (no text): the sweeps or continuation curves, in parallel over
/// curves (rayon; each curve is sequential, so results do not depend on the thread count).
pub(crate) fn compute(job: &Job, ctl: &dyn Control) -> Result<NonlinearResult, AnalysisError> {
    let combos: Vec<(f64, Option<SweepDirection>)> = match job.method {
        Method::TimeDomain => job
            .amplitudes_m
            .iter()
            .flat_map(|a| job.directions.iter().map(move |d| (*a, Some(*d))))
            .collect(),
        Method::Continuation => job.amplitudes_m.iter().map(|a| (*a, None)).collect(),
    };
    let per_curve = match job.method {
        Method::TimeDomain => job.frequencies_hz.len(),
        Method::Continuation => 1,
    };
    let progress = Progress {
        ctl,
        done: Mutex::new(0),
        total: combos.len() * per_curve,
    };
    let tick = || progress.tick();
    let (f_lo, f_hi) = frequency_range(&job.frequencies_hz);
    match &job.model {
        Model::Isolator {
            osc,
            spec,
            damping_ratio,
        } => {
            let curves: Vec<(Curve, Vec<FoldReport>)> = combos
                .par_iter()
                .map(|&(a, dir)| match dir {
                    Some(dir) => time_domain::sweep_1dof_with(
                        osc,
                        a,
                        &job.frequencies_hz,
                        dir,
                        &job.opts,
                        ctl,
                        &tick,
                    )
                    .map(|points| {
                        let pts: Vec<_> = points
                            .iter()
                            .map(|p| (p.frequency_hz, p.response_amplitude_m, p.converged))
                            .collect();
                        let folds = jumps(a, dir, &pts);
                        (
                            Curve {
                                base_amplitude_m: a,
                                sweep: Some(dir),
                                method: job.method,
                                points,
                                continuation_outcome: None,
                            },
                            folds,
                        )
                    }),
                    None => {
                        if ctl.is_cancelled() {
                            return Err(AnalysisError::Cancelled);
                        }
                        let c = continuation::curve_1dof(osc, a, f_lo, f_hi, &job.copts);
                        tick();
                        let folds = fold_reports(a, &c.folds);
                        Ok((
                            Curve {
                                base_amplitude_m: a,
                                sweep: None,
                                method: job.method,
                                points: c.points,
                                continuation_outcome: Some(c.outcome),
                            },
                            folds,
                        ))
                    }
                })
                .collect::<Result<_, _>>()?;
            let folds = curves.iter().flat_map(|c| c.1.iter().cloned()).collect();
            let curves: Vec<Curve> = curves.into_iter().map(|c| c.0).collect();
            let k0 = osc.element.stiffness_n_per_m(0.0).unwrap_or(0.0);
            let wn = (k0 / osc.mass_kg).sqrt();
            let mut fl = job.frequencies_hz.clone();
            fl.sort_by(f64::total_cmp);
            let linear_reference = fl
                .iter()
                .map(|&f| LinearPoint {
                    frequency_hz: f,
                    transmissibility: crate::frf::sdof_transmissibility(
                        TWO_PI * f / wn,
                        *damping_ratio,
                    )
                    .norm(),
                })
                .collect();
            Ok(NonlinearResult::Isolator(IsolatorResult {
                isolator: spec.clone(),
                stiffness_at_zero_n_per_m: k0,
                natural_frequency_hz: wn / TWO_PI,
                damping_n_s_per_m: osc.damping_n_s_per_m,
                damping_ratio: *damping_ratio,
                stroke_limit_m: osc.stroke_limit_m,
                outcomes: count(
                    curves
                        .iter()
                        .flat_map(|c| c.points.iter().map(|p| p.outcome)),
                ),
                curves,
                folds,
                linear_reference,
                steady_tolerance: job.opts.steady_tolerance,
            }))
        }
        Model::Cabin {
            cabin6, direction, ..
        } => {
            let dof = direction.dof();
            let curves: Vec<(Curve6, Vec<FoldReport>)> = combos
                .par_iter()
                .map(|&(a, dir)| match dir {
                    Some(dir) => time_domain::sweep_6dof_with(
                        cabin6,
                        dof,
                        a,
                        &job.frequencies_hz,
                        dir,
                        &job.opts,
                        ctl,
                        &tick,
                    )
                    .map(|points| {
                        let pts: Vec<_> = points
                            .iter()
                            .map(|p| {
                                (
                                    p.frequency_hz,
                                    p.response_amplitude.map(|r| r[dof]),
                                    p.converged,
                                )
                            })
                            .collect();
                        let folds = jumps(a, dir, &pts);
                        (
                            Curve6 {
                                base_amplitude_m: a,
                                sweep: Some(dir),
                                method: job.method,
                                points,
                                continuation_outcome: None,
                            },
                            folds,
                        )
                    }),
                    None => {
                        if ctl.is_cancelled() {
                            return Err(AnalysisError::Cancelled);
                        }
                        let c = continuation::curve_6dof(cabin6, dof, a, f_lo, f_hi, &job.copts);
                        tick();
                        let folds = fold_reports(a, &c.folds);
                        Ok((
                            Curve6 {
                                base_amplitude_m: a,
                                sweep: None,
                                method: job.method,
                                points: c.points,
                                continuation_outcome: Some(c.outcome),
                            },
                            folds,
                        ))
                    }
                })
                .collect::<Result<_, _>>()?;
            let folds = curves.iter().flat_map(|c| c.1.iter().cloned()).collect();
            let curves: Vec<Curve6> = curves.into_iter().map(|c| c.0).collect();
            let mut exceed = Vec::new();
            for c in &curves {
                for p in &c.points {
                    if p.outcome == PointOutcome::StrokeExceeded {
                        exceed.push(StrokeExceedance {
                            base_amplitude_m: c.base_amplitude_m,
                            sweep: c.sweep,
                            frequency_hz: p.frequency_hz,
                            mount: p.critical_mount.clone().unwrap_or_default(),
                        });
                    }
                }
            }
            Ok(NonlinearResult::Cabin(CabinResult {
                base_direction: *direction,
                points: cabin6.points.iter().map(|(n, _)| n.clone()).collect(),
                nsm_mounts: cabin6
                    .vertical_elements
                    .iter()
                    .map(|e| e.mount_name.clone())
                    .collect(),
                stroke_limits_m: cabin6
                    .vertical_elements
                    .iter()
                    .map(|e| e.stroke_limit_m)
                    .collect(),
                outcomes: count(
                    curves
                        .iter()
                        .flat_map(|c| c.points.iter().map(|p| p.outcome)),
                ),
                curves,
                folds,
                stroke_exceedances: exceed,
                steady_tolerance: job.opts.steady_tolerance,
            }))
        }
    }
}

/// Runs the `nonlinear_transmissibility` job.
pub fn run_report(input: &Value, ctl: &dyn Control) -> Result<Report, AnalysisError> {
    let job = parse(input)?;
    let result = compute(&job, ctl)?;
    let (summary, warnings, plots) = match &result {
        NonlinearResult::Isolator(r) => isolator_text(r),
        NonlinearResult::Cabin(r) => {
            let Model::Cabin { cabin, .. } = &job.model else {
                unreachable!("cabin result from a cabin model")
            };
            cabin_text(r, cabin)
        }
    };
    Ok(Report {
        kind: "nonlinear_transmissibility".into(),
        input_hash: String::new(),
        summary,
        result: serde_json::to_value(&result).expect("finite numbers serialise"),
        plots,
        warnings,
    })
}

fn sweep_name(d: Option<SweepDirection>) -> &'static str {
    match d {
        Some(SweepDirection::Up) => "up",
        Some(SweepDirection::Down) => "down",
        None => "continuation",
    }
}

fn method_text(m: Method, tol: f64) -> String {
    match m {
        Method::TimeDomain => format!("time-domain steady states (Dormand–Prince 5(4), successive periods agreeing to {tol:.0e})"),
        Method::Continuation => "continuation (harmonic balance, pseudo-arclength, Floquet stability)".into(),
    }
}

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

fn mm(x: f64) -> String {
    format!("{:.0} mm", x * 1e3)
}

fn isolator_text(r: &IsolatorResult) -> (String, Vec<String>, Vec<Plot>) {
    let lin_peak = r.linear_reference.iter().fold((0.0, 0.0), |b, p| {
        if p.transmissibility > b.0 {
            (p.transmissibility, p.frequency_hz)
        } else {
            b
        }
    });
    let mut peaks = Vec::new();
    for c in &r.curves {
        let pk = c
            .points
            .iter()
            .filter(|p| p.converged)
            .fold((0.0, 0.0), |b, p| match p.transmissibility {
                Some(t) if t > b.0 => (t, p.frequency_hz),
                _ => b,
            });
        let se: Vec<f64> = c
            .points
            .iter()
            .filter(|p| p.outcome == PointOutcome::StrokeExceeded)
            .map(|p| p.frequency_hz)
            .collect();
        let stroke = if se.is_empty() {
            String::new()
        } else {
            format!(
                ", stroke exceeded at {} point(s) ({:.2}–{:.2} Hz)",
                se.len(),
                se[0],
                se[se.len() - 1]
            )
        };
        peaks.push(format!(
            "{} {}: peak {:.2} at {:.2} Hz ({:.0} cpm){stroke}",
            mm(c.base_amplitude_m),
            sweep_name(c.sweep),
            pk.0,
            pk.1,
            60.0 * pk.1
        ));
    }
    let jumps: Vec<String> = r
        .folds
        .iter()
        .map(|f| match f.next_frequency_hz {
            Some(n) => format!(
                "{} {} between {:.2} and {:.2} Hz",
                mm(f.base_amplitude_m),
                if f.kind == JumpKind::JumpDown {
                    "jumps down"
                } else {
                    "jumps up"
                },
                f.frequency_hz,
                n
            ),
            None => format!(
                "{} fold at {:.3} Hz",
                mm(f.base_amplitude_m),
                f.frequency_hz
            ),
        })
        .collect();
    let summary = format!(
        "NSM isolator {:.3} kg, k(0) = {:.4e} N/m ({:.3} Hz linearised), damping ζ = {:.1} % at k(0); {}. Transmissibility |z|/A — {}. The linear isolator with the same k(0) and damping peaks at {:.2} at {:.2} Hz.{} {} of {} points converged, {} did not reach a steady state, {} ran past the stroke limit ±{:.1} mm.",
        r.isolator.mass_kg,
        r.stiffness_at_zero_n_per_m,
        r.natural_frequency_hz,
        r.damping_ratio * 100.0,
        method_text(r.curves.first().map_or(Method::TimeDomain, |c| c.method), r.steady_tolerance),
        peaks.join("; "),
        lin_peak.0,
        lin_peak.1,
        if jumps.is_empty() { String::new() } else { format!(" Jumps: {}.", jumps.join("; ")) },
        r.outcomes.converged,
        r.outcomes.converged + r.outcomes.not_converged + r.outcomes.stroke_exceeded,
        r.outcomes.not_converged,
        r.outcomes.stroke_exceeded,
        r.stroke_limit_m * 1e3
    );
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
            "{} point(s) did not reach a period-1 steady state within the budget (near a fold the decay is slow; after a restart the isolator can settle on a subharmonic or quasi-periodic motion): their numbers are the last period's and are flagged converged = false — e.g. {}",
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
    // Plots: transmissibility (log-log) with the linear reference, and the relative stroke.
    let mut tv = Vec::new();
    let mut sv = Vec::new();
    let mut ex = Vec::new();
    for c in &r.curves {
        let series = format!("{} {}", mm(c.base_amplitude_m), sweep_name(c.sweep));
        for p in &c.points {
            if let Some(t) = p.transmissibility.filter(|t| *t > 0.0) {
                tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t, "series": series, "converged": p.converged}));
            }
            if let Some(s) = p.relative_stroke_m {
                sv.push(json!({"frequency_hz": p.frequency_hz, "relative_stroke_mm": s * 1e3, "series": series}));
            }
            if p.outcome == PointOutcome::StrokeExceeded {
                ex.push(json!({"frequency_hz": p.frequency_hz, "series": series}));
            }
        }
    }
    for p in &r.linear_reference {
        if p.transmissibility > 0.0 {
            tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": p.transmissibility, "series": "linear k(0)", "converged": true}));
        }
    }
    let t_plot = Plot {
        name: "nonlinear_transmissibility".into(),
        title: "Nonlinear transmissibility |z|/A (thesis fig. 4-21)".into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": "Nonlinear transmissibility |z|/A (thesis fig. 4-21)",
            "width": 640, "height": 360,
            "layer": [
                {
                    "data": {"values": tv},
                    "mark": {"type": "line", "point": true, "tooltip": true},
                    "encoding": {
                        "x": {"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]", "scale": {"type": "log"}},
                        "y": {"field": "transmissibility", "type": "quantitative", "title": "|z| / A", "scale": {"type": "log"}},
                        "color": {"field": "series", "type": "nominal", "title": "base amplitude, sweep"}
                    }
                },
                {
                    "data": {"values": ex},
                    "mark": {"type": "rule", "opacity": 0.25, "color": "firebrick"},
                    "encoding": {"x": {"field": "frequency_hz", "type": "quantitative"}}
                }
            ]
        }),
    };
    let s_plot = Plot {
        name: "nonlinear_relative_stroke".into(),
        title: "Relative stroke |z − z_b| and the stroke limit".into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": "Relative stroke |z − z_b| and the stroke limit",
            "width": 640, "height": 300,
            "layer": [
                {
                    "data": {"values": sv},
                    "mark": {"type": "line", "tooltip": true},
                    "encoding": {
                        "x": {"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]", "scale": {"type": "log"}},
                        "y": {"field": "relative_stroke_mm", "type": "quantitative", "title": "peak |z − z_b| [mm]"},
                        "color": {"field": "series", "type": "nominal", "title": "base amplitude, sweep"}
                    }
                },
                {
                    "data": {"values": [{"limit_mm": r.stroke_limit_m * 1e3}]},
                    "mark": {"type": "rule", "strokeDash": [6, 4], "color": "firebrick"},
                    "encoding": {"y": {"field": "limit_mm", "type": "quantitative"}}
                }
            ]
        }),
    };
    (summary, warnings, vec![t_plot, s_plot])
}

fn cabin_text(r: &CabinResult, cabin: &Cabin) -> (String, Vec<String>, Vec<Plot>) {
    let dof = r.base_direction.dof();
    let dof_name = crate::dof::DOF_NAMES[dof];
    let mut peaks = Vec::new();
    for c in &r.curves {
        let pk = c
            .points
            .iter()
            .filter(|p| p.converged)
            .fold((0.0, 0.0), |b, p| match p.transmissibility {
                Some(t) if t[dof] > b.0 => (t[dof], p.frequency_hz),
                _ => b,
            });
        peaks.push(format!(
            "{} {}: peak {:.2} at {:.2} Hz ({:.0} cpm)",
            mm(c.base_amplitude_m),
            sweep_name(c.sweep),
            pk.0,
            pk.1,
            60.0 * pk.1
        ));
    }
    let summary = format!(
        "{}cabin {:.0} kg with NSMs at {} of {} mounts, base excitation in {dof_name}; 6-DOF model, {}. {dof_name} transmissibility — {}. {} points converged, {} did not reach a steady state, {} exceeded a mount's stroke.",
        cabin.name.as_ref().map(|n| format!("{n}: ")).unwrap_or_default(),
        cabin.mass_kg,
        r.nsm_mounts.len(),
        cabin.mounts.len(),
        method_text(r.curves.first().map_or(Method::TimeDomain, |c| c.method), r.steady_tolerance),
        peaks.join("; "),
        r.outcomes.converged,
        r.outcomes.not_converged,
        r.outcomes.stroke_exceeded
    );
    let mut warnings = cabin.warnings.clone();
    warnings.extend(continuation_warnings(
        r.curves
            .iter()
            .map(|c| (c.base_amplitude_m, c.continuation_outcome.clone())),
    ));
    if r.outcomes.not_converged > 0 {
        warnings.push(format!(
            "{} point(s) did not reach a period-1 steady state within the budget (slow decay near a fold, or a subharmonic/quasi-periodic motion): flagged converged = false",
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
    let mut tv = Vec::new();
    let mut pv = Vec::new();
    for c in &r.curves {
        let series = format!("{} {}", mm(c.base_amplitude_m), sweep_name(c.sweep));
        for p in &c.points {
            if let Some(t) = &p.transmissibility {
                for (d, name) in crate::dof::DOF_NAMES.iter().enumerate().take(3) {
                    if t[d] > 0.0 {
                        tv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": t[d], "series": series, "dof": name}));
                    }
                }
            }
            if let Some(pa) = &p.point_amplitude_m {
                for (k, name) in r.points.iter().enumerate() {
                    let v = pa[k][dof] / c.base_amplitude_m;
                    if v > 0.0 {
                        pv.push(json!({"frequency_hz": p.frequency_hz, "transmissibility": v, "series": series, "point": name}));
                    }
                }
            }
        }
    }
    let plot = |name: &str, title: &str, values: Vec<Value>, facet: &str| Plot {
        name: name.into(),
        title: title.into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            "data": {"values": values},
            "facet": {"field": facet, "type": "nominal"},
            "columns": 3,
            "spec": {
                "width": 300, "height": 220,
                "mark": {"type": "line", "tooltip": true},
                "encoding": {
                    "x": {"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]", "scale": {"type": "log"}},
                    "y": {"field": "transmissibility", "type": "quantitative", "title": "|q| / A", "scale": {"type": "log"}},
                    "color": {"field": "series", "type": "nominal", "title": "base amplitude, sweep"}
                }
            }
        }),
    };
    let mut plots = vec![plot(
        "nonlinear_transmissibility_cog",
        &format!(
            "Nonlinear transmissibility at the CoG, base in {dof_name} (thesis fig. 4-37–4-39)"
        ),
        tv,
        "dof",
    )];
    if !r.points.is_empty() {
        plots.push(plot(
            "nonlinear_transmissibility_points",
            &format!("Nonlinear transmissibility at the named points, {dof_name} direction"),
            pv,
            "point",
        ));
    }
    (summary, warnings, plots)
}
