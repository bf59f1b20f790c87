//! The `nonlinear_transmissibility` input: its schema and its parsing into a [`NonlinearTransmissibilityInput`].
//!
//! Input: `{isolator: {...}}` (1 DOF) or `{cabin: {...}, base_direction}` (6 DOF), plus
//! `base_amplitudes_m` (default 5, 10, 25 mm as in the thesis), `frequencies_hz` (a list or
//! `{start, stop, points, spacing}`), `sweep: up | down | both` (default both),
//! `method: time_domain | continuation` (default time_domain), optional `time_domain`
//! tolerances.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::frequency_range;
use crate::cabin::Cabin;
use crate::error::{from_value, Errors, InputError};
use crate::nonlinear::continuation::ContinuationOptions;
pub use crate::nonlinear::model::DEFAULT_STROKE_LIMIT_RATIO;
use crate::nonlinear::model::{EndStop, Oscillator1};
use crate::nonlinear::time_domain::{self, SweepDirection, TimeDomainOptions};
use crate::nonlinear::Cabin6;
use crate::nsm::SpringPreloadedNsm;

/// Thesis eq. 79: 3 % of critical at k(0) unless given.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.03;
/// Thesis §4.2.3 / §4.3.5 base amplitudes.
pub const DEFAULT_BASE_AMPLITUDES_M: [f64; 3] = [0.005, 0.010, 0.025];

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
pub struct NonlinearTransmissibilityRequest {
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

/// The parsed job: only [`parse`] builds one.
#[derive(Debug, Clone)]
pub struct NonlinearTransmissibilityInput {
    pub(super) model: Model,
    pub(super) amplitudes_m: Vec<f64>,
    pub(super) frequencies_hz: Vec<f64>,
    pub(super) directions: Vec<SweepDirection>,
    pub(super) method: Method,
    pub(super) opts: TimeDomainOptions,
    pub(super) copts: ContinuationOptions,
}

#[derive(Debug, Clone)]
pub(super) enum Model {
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
    ok &= errs.positive(
        &format!("{p}/contact_stiffness_n_per_m"),
        es.contact_stiffness_n_per_m,
    );
    ok.then_some(EndStop {
        gap_m: gap,
        contact_stiffness_n_per_m: es.contact_stiffness_n_per_m,
    })
}

pub(super) fn parse(
    i: NonlinearTransmissibilityRequest,
) -> Result<NonlinearTransmissibilityInput, InputError> {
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
        if errs.finite(&p, *a) {
            errs.rule(&p, *a > 0.0, "base amplitude must be > 0 m");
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
    let opts = time_domain_options(&i, &mut errs);
    let model = parse_model(&i, &mut errs);
    check_work(
        &mut errs,
        &i,
        amplitudes_m.len(),
        frequencies_hz.len(),
        &copts,
    );
    errs.into_result()?;
    let model = model.expect("no errors means a model");
    check_damping(&i, &model)?;
    let directions = match i.sweep {
        SweepSpec::Up => vec![SweepDirection::Up],
        SweepSpec::Down => vec![SweepDirection::Down],
        SweepSpec::Both => vec![SweepDirection::Up, SweepDirection::Down],
    };
    Ok(NonlinearTransmissibilityInput {
        model,
        amplitudes_m,
        frequencies_hz,
        directions,
        method: i.method,
        opts,
        copts,
    })
}

/// Most steady states a `time_domain` job may ask for (frequencies × amplitudes × sweep
/// directions) with the 1-DOF isolator, and with a 6-DOF cabin. A worker slot computes one
/// job at a time, so the caps bound how long a job holds a slot: at the measured cost per
/// steady state (docs/design.md, "Limits": about 1.3 ms for the isolator, 3 ms for the
/// cabin, dev profile) each is about five minutes of one core. Every point's own budget is
/// `time_domain.max_periods`.
pub const MAX_STEADY_STATES_ISOLATOR: usize = 200_000;
pub const MAX_STEADY_STATES_CABIN: usize = 100_000;
/// Most `amplitudes × continuation.max_points` of a `continuation` job (the points of a
/// curve are bounded by `max_points`, not by the frequency grid): about 45 µs and 0.4 ms
/// per point measured, so about one and three minutes of one core.
pub const MAX_CONTINUATION_POINTS_ISOLATOR: usize = 1_000_000;
pub const MAX_CONTINUATION_POINTS_CABIN: usize = 500_000;

/// The job's total work against its cap, by method and model (an error names the cap).
fn check_work(
    errs: &mut Errors,
    i: &NonlinearTransmissibilityRequest,
    amplitudes: usize,
    frequencies: usize,
    copts: &ContinuationOptions,
) {
    let cabin = i.cabin.is_some();
    match i.method {
        Method::TimeDomain => {
            let sweeps = if i.sweep == SweepSpec::Both { 2 } else { 1 };
            let n = frequencies * amplitudes * sweeps;
            let (cap, name) = if cabin {
                (MAX_STEADY_STATES_CABIN, "MAX_STEADY_STATES_CABIN")
            } else {
                (MAX_STEADY_STATES_ISOLATOR, "MAX_STEADY_STATES_ISOLATOR")
            };
            if n > cap {
                errs.push(
                    "/frequencies_hz",
                    format!("the job asks for {n} steady states ({frequencies} frequencies × {amplitudes} amplitudes × {sweeps} sweep directions); at most {cap} are accepted ({name}): fewer frequencies, amplitudes or one sweep direction, or split the job"),
                );
            }
        }
        Method::Continuation => {
            let n = amplitudes.saturating_mul(copts.max_points);
            let (cap, name) = if cabin {
                (
                    MAX_CONTINUATION_POINTS_CABIN,
                    "MAX_CONTINUATION_POINTS_CABIN",
                )
            } else {
                (
                    MAX_CONTINUATION_POINTS_ISOLATOR,
                    "MAX_CONTINUATION_POINTS_ISOLATOR",
                )
            };
            if n > cap {
                let at = if i
                    .continuation
                    .as_ref()
                    .is_some_and(|c| c.get("max_points").is_some())
                {
                    "/continuation/max_points"
                } else {
                    "/base_amplitudes_m"
                };
                errs.push(
                    at,
                    format!("the job allows {n} continuation points ({amplitudes} amplitudes × max_points {}); at most {cap} are accepted ({name}): fewer amplitudes or a smaller max_points", copts.max_points),
                );
            }
        }
    }
}

/// The time-domain options: the defaults, each one the request gives checked and used.
fn time_domain_options(
    i: &NonlinearTransmissibilityRequest,
    errs: &mut Errors,
) -> TimeDomainOptions {
    let mut opts = TimeDomainOptions::default();
    if let Some(td) = &i.time_domain {
        if let Some(v) = td.steady_tolerance {
            let p = "/time_domain/steady_tolerance";
            if errs.finite(p, v) {
                errs.rule(p, v > 0.0 && v < 0.1, "must be in (0, 0.1)");
            }
            opts.steady_tolerance = v;
        }
        if let Some(v) = td.rtol {
            let p = "/time_domain/rtol";
            if errs.finite(p, v) {
                errs.rule(p, (1e-13..=1e-4).contains(&v), "must be in [1e-13, 1e-4]");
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
    opts
}

/// The model: the 1-DOF isolator or the 6-DOF cabin (exactly one of them), the fields that
/// apply to the other refused.
fn parse_model(i: &NonlinearTransmissibilityRequest, errs: &mut Errors) -> Option<Model> {
    match (&i.isolator, &i.cabin) {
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
                Ok(spec) => parse_isolator(errs, spec),
                Err(e) => {
                    errs.0.extend(e.errors);
                    None
                }
            }
        }
        (None, Some(v)) => {
            let ratio = i.stroke_limit_ratio.unwrap_or(DEFAULT_STROKE_LIMIT_RATIO);
            if errs.finite("/stroke_limit_ratio", ratio) {
                errs.rule(
                    "/stroke_limit_ratio",
                    ratio > 0.0 && ratio < 1.0,
                    "must be in (0, 1): the mechanism is singular at |z| = L",
                );
            }
            match Cabin::from_json(v, "/cabin") {
                Ok(cabin) => parse_cabin(
                    errs,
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
    }
}

/// A time-domain job needs damping: a steady state is detected by the transient dying out.
fn check_damping(i: &NonlinearTransmissibilityRequest, model: &Model) -> Result<(), InputError> {
    if i.method == Method::TimeDomain {
        // A steady state is detected by the transient dying out: without damping it never does.
        match model {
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
    Ok(())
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
        if strict {
            errs.positive(&p(f), v);
        } else {
            errs.non_negative(&p(f), v);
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
            if !errs.non_negative(&p("damping_n_s_per_m"), c) {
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
    if !cabin.has_nsm_mounts() {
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
        .mounts()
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
        .mounts()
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
