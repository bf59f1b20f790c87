//! The `nonlinear_transmissibility` kind: the NSM isolator (1 DOF) or a cabin with NSM mounts
//! (6 DOF) under harmonic base motion, by time-domain sweeps or by continuation (thesis
//! §4.2.3, §4.3.5). `input` parses, this module computes the curves — in parallel over
//! curves, one generic path for both models — and `present` writes the summary, `warnings`
//! the warnings and `plots` the plots.

mod input;
mod plots;
mod present;
mod warnings;

use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use input::Model;
pub use input::{
    BaseDirection, EndStopSpec, IsolatorSpec, Method, NonlinearTransmissibilityInput,
    NonlinearTransmissibilityRequest, SweepSpec, TimeDomainSpec, DEFAULT_BASE_AMPLITUDES_M,
    DEFAULT_DAMPING_RATIO, DEFAULT_STROKE_LIMIT_RATIO, MAX_CONTINUATION_POINTS_CABIN,
    MAX_CONTINUATION_POINTS_ISOLATOR, MAX_STEADY_STATES_CABIN, MAX_STEADY_STATES_ISOLATOR,
};

use super::{AnalysisKind, Presentation, Reference};
use crate::nonlinear::continuation::{self, BifurcationKind, ContinuationCurve, CurveOutcome};
use crate::nonlinear::model::{Cabin6, CurvePoint, CurvePoint6, Fold, Oscillator1, PointOutcome};
use crate::nonlinear::time_domain::{self, SweepDirection};
use crate::{AnalysisError, Control, InputError};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Up- and down-sweep amplitudes at one frequency that differ by more than this fraction of
/// the larger are on different branches (hysteresis). Both are period-1 steady states to the
/// steady tolerance (1e-4 by default), so 1 % is far above their numerical difference and far
/// below the distance between two branches of a hardening isolator (a factor of 2 and more).
pub const HYSTERESIS_TOLERANCE: f64 = 0.01;

/// The `nonlinear_transmissibility` kind.
pub struct NonlinearTransmissibilityKind;

impl AnalysisKind for NonlinearTransmissibilityKind {
    type Request = NonlinearTransmissibilityRequest;
    type Input = NonlinearTransmissibilityInput;
    type Output = NonlinearTransmissibilityResult;
    type Result = NonlinearTransmissibilityResult;
    const REFERENCES: &'static [Reference] = &[Reference::Cabin];
    /// A 6-DOF time-domain sweep of a few hundred points takes minutes: an hour.
    const DEFAULT_BUDGET_S: u64 = 3600;

    fn parse(
        request: NonlinearTransmissibilityRequest,
    ) -> Result<NonlinearTransmissibilityInput, InputError> {
        input::parse(request)
    }

    fn compute(
        job: &NonlinearTransmissibilityInput,
        ctl: &dyn Control,
    ) -> Result<NonlinearTransmissibilityResult, AnalysisError> {
        compute(job, ctl)
    }

    fn present(
        job: &NonlinearTransmissibilityInput,
        result: &NonlinearTransmissibilityResult,
    ) -> Presentation {
        present::present(job, result)
    }
}

/// One swept curve: `P` is [`CurvePoint`] (the 1-DOF isolator) or [`CurvePoint6`] (the
/// cabin).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Curve<P = CurvePoint> {
    pub base_amplitude_m: f64,
    /// Sweep direction (time domain); `null` for a continuation curve, which holds both
    /// stable branches and the unstable one between the folds.
    pub sweep: Option<SweepDirection>,
    pub method: Method,
    /// Time domain: ascending frequency. Continuation: arclength order.
    pub points: Vec<P>,
    /// How a continuation curve ended (`null` for time-domain sweeps).
    pub continuation_outcome: Option<CurveOutcome>,
}

/// The cabin's [`Curve`].
pub type Curve6 = Curve<CurvePoint6>;

/// The curves' OpenAPI schemas under the names clients know, `Curve` and `Curve6` (utoipa
/// would name the generic `Curve_CurvePoint`): schema-only twins of [`Curve`] whose docs stay
/// word for word those of the struct.
#[cfg(feature = "openapi")]
mod schema {
    #![allow(dead_code)] // never built: they only describe `super::Curve`

    use std::borrow::Cow;

    use utoipa::openapi::{schema::Schema, RefOr};
    use utoipa::{PartialSchema, ToSchema};

    use super::{CurveOutcome, Method, SweepDirection};
    use crate::nonlinear::model::{wire, CurvePoint, CurvePoint6};

    /// One swept curve of the 1-DOF isolator.
    #[derive(ToSchema)]
    pub struct Curve {
        pub base_amplitude_m: f64,
        /// Sweep direction (time domain); `null` for a continuation curve, which holds both
        /// stable branches and the unstable one between the folds.
        pub sweep: Option<SweepDirection>,
        pub method: Method,
        /// Time domain: ascending frequency. Continuation: arclength order.
        pub points: Vec<wire::CurvePoint>,
        /// How a continuation curve ended (`null` for time-domain sweeps).
        pub continuation_outcome: Option<CurveOutcome>,
    }

    /// One swept curve of the cabin.
    #[derive(ToSchema)]
    pub struct Curve6 {
        pub base_amplitude_m: f64,
        pub sweep: Option<SweepDirection>,
        pub method: Method,
        pub points: Vec<wire::CurvePoint6>,
        pub continuation_outcome: Option<CurveOutcome>,
    }

    /// `Curve<$point>` is documented by its twin `$twin`.
    macro_rules! schema_of_twin {
        ($point:ty => $twin:ident) => {
            impl PartialSchema for super::Curve<$point> {
                fn schema() -> RefOr<Schema> {
                    $twin::schema()
                }
            }

            impl ToSchema for super::Curve<$point> {
                fn name() -> Cow<'static, str> {
                    $twin::name()
                }
                fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
                    $twin::schemas(schemas)
                }
            }
        };
    }

    schema_of_twin!(CurvePoint => Curve);
    schema_of_twin!(CurvePoint6 => Curve6);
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

/// A stability change of a curve that is not a fold (see
/// `Bifurcation` of the continuation): where a Floquet multiplier leaves the unit circle.
/// Continuation: interpolated between the two bracketing points of its curve. Time domain:
/// between two neighbouring period-1 points of a sweep whose `stable` differ, at the
/// frequency where |μ| = 1 by linear interpolation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct BifurcationReport {
    pub base_amplitude_m: f64,
    pub sweep: Option<SweepDirection>,
    pub method: Method,
    pub frequency_hz: f64,
    pub kind: BifurcationKind,
    /// True when the branch regains stability here (in sweep or arclength order).
    pub becomes_stable: bool,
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
    pub subharmonic: usize,
    pub non_periodic: usize,
}

impl OutcomeCounts {
    pub fn total(&self) -> usize {
        self.converged
            + self.not_converged
            + self.stroke_exceeded
            + self.subharmonic
            + self.non_periodic
    }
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
    /// Time domain: jumps where the up- and down-sweeps disagree (hysteresis), to the grid
    /// interval. Continuation: the located folds.
    pub folds: Vec<FoldReport>,
    /// Stability changes that are not folds (both methods).
    pub bifurcations: Vec<BifurcationReport>,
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
    /// Time domain: jumps where the up- and down-sweeps disagree (hysteresis), to the grid
    /// interval. Continuation: the located folds.
    pub folds: Vec<FoldReport>,
    /// Stability changes that are not folds (both methods).
    pub bifurcations: Vec<BifurcationReport>,
    pub outcomes: OutcomeCounts,
    pub stroke_exceedances: Vec<StrokeExceedance>,
    pub steady_tolerance: f64,
}

/// The `nonlinear_transmissibility` kind's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(untagged)]
pub enum NonlinearTransmissibilityResult {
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

/// What the jump and bifurcation detection reads of a point.
#[derive(Debug, Clone, Copy)]
struct JumpKey {
    frequency_hz: f64,
    /// Amplitude of the excited DOF.
    amplitude: Option<f64>,
    /// A period-1 steady state.
    converged: bool,
    /// `(|μ|, [re, |im|])` of the critical Floquet multiplier.
    multiplier: Option<(f64, [f64; 2])>,
}

/// Jumps of a pair of time-domain sweeps at one amplitude, from the hysteresis between
/// them: a jump is reported only where the up- and down-sweeps disagree (amplitudes differ
/// by more than [`HYSTERESIS_TOLERANCE`] at period-1 points of both). For each run of
/// consecutive grid points where they disagree, the up-sweep jumps between the run's last
/// point and the next one above it, and the down-sweep between the run's first point and the
/// next one below it — where the two agree again. A steep linear flank, however coarse the
/// grid, is the same in both sweeps and gives no jump. `up` and `down` are index-aligned
/// on the same grid.
fn hysteresis_jumps(a: f64, up: &[JumpKey], down: &[JumpKey]) -> Vec<FoldReport> {
    let mut order: Vec<usize> = (0..up.len().min(down.len())).collect();
    order.sort_by(|&i, &j| up[i].frequency_hz.total_cmp(&up[j].frequency_hz));
    let state = |i: usize| -> Option<bool> {
        let (u, d) = (&up[i], &down[i]);
        match (u.amplitude, d.amplitude) {
            (Some(x), Some(y)) if u.converged && d.converged => {
                Some((x - y).abs() > HYSTERESIS_TOLERANCE * x.abs().max(y.abs()))
            }
            _ => None,
        }
    };
    let report = |dir: SweepDirection, from: &JumpKey, to: &JumpKey| {
        let (x, y) = (from.amplitude.unwrap_or(0.0), to.amplitude.unwrap_or(0.0));
        FoldReport {
            base_amplitude_m: a,
            sweep: Some(dir),
            kind: if x > y {
                JumpKind::JumpDown
            } else {
                JumpKind::JumpUp
            },
            frequency_hz: from.frequency_hz,
            response_amplitude_m: x,
            next_frequency_hz: Some(to.frequency_hz),
            next_response_amplitude_m: Some(y),
        }
    };
    let mut out = Vec::new();
    let mut k = 0;
    while k < order.len() {
        if state(order[k]) != Some(true) {
            k += 1;
            continue;
        }
        let start = k;
        while k + 1 < order.len() && state(order[k + 1]) == Some(true) {
            k += 1;
        }
        let (first, last) = (order[start], order[k]);
        if start > 0 && state(order[start - 1]) == Some(false) {
            out.push(report(
                SweepDirection::Down,
                &down[first],
                &down[order[start - 1]],
            ));
        }
        if k + 1 < order.len() && state(order[k + 1]) == Some(false) {
            out.push(report(SweepDirection::Up, &up[last], &up[order[k + 1]]));
        }
        k += 1;
    }
    out
}

/// Stability changes along one time-domain sweep (in sweep order): neighbouring period-1
/// points whose Floquet stability differs, at the frequency where |μ| = 1 (linear
/// interpolation), classified by the critical multiplier as the continuation does.
fn sweep_bifurcations(
    a: f64,
    dir: SweepDirection,
    method: Method,
    pts: &[JumpKey],
) -> Vec<BifurcationReport> {
    let mut order: Vec<usize> = (0..pts.len()).collect();
    order.sort_by(|&i, &j| pts[i].frequency_hz.total_cmp(&pts[j].frequency_hz));
    if dir == SweepDirection::Down {
        order.reverse();
    }
    let mut out = Vec::new();
    for w in order.windows(2) {
        let (p, q) = (&pts[w[0]], &pts[w[1]]);
        let (true, true, Some((mp, cp)), Some((mq, cq))) =
            (p.converged, q.converged, p.multiplier, q.multiplier)
        else {
            continue;
        };
        let (sp, sq) = (mp < 1.0, mq < 1.0);
        if sp == sq {
            continue;
        }
        let s = ((1.0 - mp) / (mq - mp)).clamp(0.0, 1.0);
        let crit = if sp { cq } else { cp };
        out.push(BifurcationReport {
            base_amplitude_m: a,
            sweep: Some(dir),
            method,
            frequency_hz: p.frequency_hz + s * (q.frequency_hz - p.frequency_hz),
            kind: continuation::classify_multiplier(crit[0], crit[1]),
            becomes_stable: sq,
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
            PointOutcome::Subharmonic => c.subharmonic += 1,
            PointOutcome::NonPeriodic => c.non_periodic += 1,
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

pub(super) fn frequency_range(f: &[f64]) -> (f64, f64) {
    f.iter()
        .filter(|f| **f > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(*x), b.max(*x)))
}

/// What the curve orchestration needs of a model: one time-domain sweep, one continuation
/// curve, and the response a jump is judged on.
trait CurveModel: Sync {
    type Point: Send;
    fn sweep(
        &self,
        a: f64,
        job: &NonlinearTransmissibilityInput,
        dir: SweepDirection,
        ctl: &dyn Control,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<Self::Point>, AnalysisError>;
    fn continuation(
        &self,
        a: f64,
        f_lo: f64,
        f_hi: f64,
        job: &NonlinearTransmissibilityInput,
    ) -> ContinuationCurve<Self::Point>;
    /// Key of a point for [`hysteresis_jumps`] and [`sweep_bifurcations`].
    fn jump_key(&self, p: &Self::Point) -> JumpKey;
}

struct IsolatorModel<'a>(&'a Oscillator1);

impl CurveModel for IsolatorModel<'_> {
    type Point = CurvePoint;
    fn sweep(
        &self,
        a: f64,
        job: &NonlinearTransmissibilityInput,
        dir: SweepDirection,
        ctl: &dyn Control,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<CurvePoint>, AnalysisError> {
        time_domain::sweep_1dof_with(self.0, a, &job.frequencies_hz, dir, &job.opts, ctl, tick)
    }
    fn continuation(
        &self,
        a: f64,
        f_lo: f64,
        f_hi: f64,
        job: &NonlinearTransmissibilityInput,
    ) -> ContinuationCurve {
        continuation::curve_1dof(self.0, a, f_lo, f_hi, &job.copts)
    }
    fn jump_key(&self, p: &CurvePoint) -> JumpKey {
        JumpKey {
            frequency_hz: p.frequency_hz,
            amplitude: p.response_amplitude_m,
            converged: p.converged(),
            multiplier: p.floquet_multiplier_max.zip(p.floquet_multiplier_critical),
        }
    }
}

struct CabinModel<'a> {
    cabin6: &'a Cabin6,
    dof: usize,
}

impl CurveModel for CabinModel<'_> {
    type Point = CurvePoint6;
    fn sweep(
        &self,
        a: f64,
        job: &NonlinearTransmissibilityInput,
        dir: SweepDirection,
        ctl: &dyn Control,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<CurvePoint6>, AnalysisError> {
        time_domain::sweep_6dof_with(
            self.cabin6,
            self.dof,
            a,
            &job.frequencies_hz,
            dir,
            &job.opts,
            ctl,
            tick,
        )
    }
    fn continuation(
        &self,
        a: f64,
        f_lo: f64,
        f_hi: f64,
        job: &NonlinearTransmissibilityInput,
    ) -> ContinuationCurve<CurvePoint6> {
        continuation::curve_6dof(self.cabin6, self.dof, a, f_lo, f_hi, &job.copts)
    }
    fn jump_key(&self, p: &CurvePoint6) -> JumpKey {
        JumpKey {
            frequency_hz: p.frequency_hz,
            amplitude: p.response_amplitude.map(|r| r[self.dof]),
            converged: p.converged(),
            multiplier: p.floquet_multiplier_max.zip(p.floquet_multiplier_critical),
        }
    }
}

/// The curves of a job, the jumps or folds found on them, and their bifurcations.
type CurvesAndFolds<P> = (Vec<Curve<P>>, Vec<FoldReport>, Vec<BifurcationReport>);

/// Every curve of the job for one model, with the jumps (time domain: hysteresis between the
/// up- and down-sweeps of an amplitude) or folds (continuation), and the stability changes,
/// in the job's (amplitude, direction) order. Curves run in parallel (rayon); each curve is
/// sequential, so the result does not depend on the thread count.
fn curves<M: CurveModel>(
    model: &M,
    job: &NonlinearTransmissibilityInput,
    ctl: &dyn Control,
) -> Result<CurvesAndFolds<M::Point>, AnalysisError> {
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
    type One<P> = (Curve<P>, Vec<FoldReport>, Vec<BifurcationReport>);
    let curves: Vec<One<M::Point>> = combos
        .par_iter()
        .map(|&(a, dir)| match dir {
            Some(dir) => model.sweep(a, job, dir, ctl, &tick).map(|points| {
                let keys: Vec<_> = points.iter().map(|p| model.jump_key(p)).collect();
                let bifs = sweep_bifurcations(a, dir, job.method, &keys);
                (
                    Curve {
                        base_amplitude_m: a,
                        sweep: Some(dir),
                        method: job.method,
                        points,
                        continuation_outcome: None,
                    },
                    vec![],
                    bifs,
                )
            }),
            None => {
                if ctl.is_cancelled() {
                    return Err(AnalysisError::Cancelled);
                }
                let c = model.continuation(a, f_lo, f_hi, job);
                tick();
                let folds = fold_reports(a, &c.folds);
                let bifs = c
                    .bifurcations
                    .iter()
                    .map(|b| BifurcationReport {
                        base_amplitude_m: a,
                        sweep: None,
                        method: job.method,
                        frequency_hz: b.frequency_hz,
                        kind: b.kind,
                        becomes_stable: b.becomes_stable,
                    })
                    .collect();
                Ok((
                    Curve {
                        base_amplitude_m: a,
                        sweep: None,
                        method: job.method,
                        points: c.points,
                        continuation_outcome: Some(c.outcome),
                    },
                    folds,
                    bifs,
                ))
            }
        })
        .collect::<Result<_, _>>()?;
    let mut folds: Vec<FoldReport> = curves.iter().flat_map(|c| c.1.iter().cloned()).collect();
    // Time domain: jumps from the hysteresis of each amplitude's up/down pair.
    for c in &curves {
        if c.0.sweep != Some(SweepDirection::Up) {
            continue;
        }
        if let Some(d) = curves.iter().find(|d| {
            d.0.sweep == Some(SweepDirection::Down) && d.0.base_amplitude_m == c.0.base_amplitude_m
        }) {
            let up: Vec<_> = c.0.points.iter().map(|p| model.jump_key(p)).collect();
            let down: Vec<_> = d.0.points.iter().map(|p| model.jump_key(p)).collect();
            folds.extend(hysteresis_jumps(c.0.base_amplitude_m, &up, &down));
        }
    }
    let bifs = curves.iter().flat_map(|c| c.2.iter().cloned()).collect();
    Ok((curves.into_iter().map(|c| c.0).collect(), folds, bifs))
}

/// Computes the job's result (no text).
fn compute(
    job: &NonlinearTransmissibilityInput,
    ctl: &dyn Control,
) -> Result<NonlinearTransmissibilityResult, AnalysisError> {
    match &job.model {
        Model::Isolator {
            osc,
            spec,
            damping_ratio,
        } => {
            let (curves, folds, bifurcations) = curves(&IsolatorModel(osc), job, ctl)?;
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
            Ok(NonlinearTransmissibilityResult::Isolator(IsolatorResult {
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
                bifurcations,
                linear_reference,
                steady_tolerance: job.opts.steady_tolerance,
            }))
        }
        Model::Cabin {
            cabin6, direction, ..
        } => {
            let model = CabinModel {
                cabin6,
                dof: direction.dof(),
            };
            let (curves, folds, bifurcations) = curves(&model, job, ctl)?;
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
            Ok(NonlinearTransmissibilityResult::Cabin(CabinResult {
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
                bifurcations,
                stroke_exceedances: exceed,
                steady_tolerance: job.opts.steady_tolerance,
            }))
        }
    }
}
