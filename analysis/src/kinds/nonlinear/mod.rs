//! The `nonlinear_transmissibility` kind: the NSM isolator (1 DOF) or a cabin with NSM mounts
//! (6 DOF) under harmonic base motion, by time-domain sweeps or by continuation (thesis
//! §4.2.3, §4.3.5). `input` parses, this module computes the curves — in parallel over
//! curves, one generic path for both models — and `present` writes the summary, warnings
//! and plots.

mod input;
mod present;

use std::sync::Mutex;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use input::Model;
pub use input::{
    BaseDirection, EndStopSpec, IsolatorSpec, Job, Method, NonlinearInput, SweepSpec,
    TimeDomainSpec, DEFAULT_BASE_AMPLITUDES_M, DEFAULT_DAMPING_RATIO, DEFAULT_STROKE_LIMIT_RATIO,
};

use super::{AnalysisKind, Presentation};
use crate::nonlinear::continuation::{self, ContinuationCurve, CurveOutcome};
use crate::nonlinear::model::{Cabin6, CurvePoint, CurvePoint6, Fold, Oscillator1, PointOutcome};
use crate::nonlinear::time_domain::{self, SweepDirection};
use crate::{AnalysisError, Control, InputError, Kind};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Neighbouring converged points whose amplitudes differ by more than this factor mark a jump.
/// The flank of a linear 3 %-damped peak changes by ≤ 1.4× per 2 % frequency step; a jump
/// between the branches of a hardening isolator is several times that.
pub const JUMP_FACTOR: f64 = 2.0;

/// The `nonlinear_transmissibility` kind.
pub struct NonlinearTransmissibility;

impl AnalysisKind for NonlinearTransmissibility {
    const KIND: Kind = Kind::NonlinearTransmissibility;
    type Input = Job;
    type Output = NonlinearResult;

    fn parse(input: &Value) -> Result<Job, InputError> {
        input::parse(input)
    }

    fn compute(job: &Job, ctl: &dyn Control) -> Result<NonlinearResult, AnalysisError> {
        compute(job, ctl)
    }

    fn present(job: &Job, result: &NonlinearResult) -> Presentation {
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
        job: &Job,
        dir: SweepDirection,
        ctl: &dyn Control,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<Self::Point>, AnalysisError>;
    fn continuation(
        &self,
        a: f64,
        f_lo: f64,
        f_hi: f64,
        job: &Job,
    ) -> ContinuationCurve<Self::Point>;
    /// `(frequency, amplitude of the excited DOF, converged)` of a point, for [`jumps`].
    fn jump_key(&self, p: &Self::Point) -> (f64, Option<f64>, bool);
}

struct IsolatorModel<'a>(&'a Oscillator1);

impl CurveModel for IsolatorModel<'_> {
    type Point = CurvePoint;
    fn sweep(
        &self,
        a: f64,
        job: &Job,
        dir: SweepDirection,
        ctl: &dyn Control,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<CurvePoint>, AnalysisError> {
        time_domain::sweep_1dof_with(self.0, a, &job.frequencies_hz, dir, &job.opts, ctl, tick)
    }
    fn continuation(&self, a: f64, f_lo: f64, f_hi: f64, job: &Job) -> ContinuationCurve {
        continuation::curve_1dof(self.0, a, f_lo, f_hi, &job.copts)
    }
    fn jump_key(&self, p: &CurvePoint) -> (f64, Option<f64>, bool) {
        (p.frequency_hz, p.response_amplitude_m, p.converged())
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
        job: &Job,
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
        job: &Job,
    ) -> ContinuationCurve<CurvePoint6> {
        continuation::curve_6dof(self.cabin6, self.dof, a, f_lo, f_hi, &job.copts)
    }
    fn jump_key(&self, p: &CurvePoint6) -> (f64, Option<f64>, bool) {
        (
            p.frequency_hz,
            p.response_amplitude.map(|r| r[self.dof]),
            p.converged(),
        )
    }
}

/// The curves of a job and the jumps or folds found on them.
type CurvesAndFolds<P> = (Vec<Curve<P>>, Vec<FoldReport>);

/// Every curve of the job for one model, with the jumps (time domain) or folds
/// (continuation) of each, in the job's (amplitude, direction) order. Curves run in
/// parallel (rayon); each curve is sequential, so the result does not depend on the thread
/// count.
fn curves<M: CurveModel>(
    model: &M,
    job: &Job,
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
    let curves: Vec<(Curve<M::Point>, Vec<FoldReport>)> = combos
        .par_iter()
        .map(|&(a, dir)| match dir {
            Some(dir) => model.sweep(a, job, dir, ctl, &tick).map(|points| {
                let pts: Vec<_> = points.iter().map(|p| model.jump_key(p)).collect();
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
                let c = model.continuation(a, f_lo, f_hi, job);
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
    Ok((curves.into_iter().map(|c| c.0).collect(), folds))
}

/// Computes the job's result (no text).
fn compute(job: &Job, ctl: &dyn Control) -> Result<NonlinearResult, AnalysisError> {
    match &job.model {
        Model::Isolator {
            osc,
            spec,
            damping_ratio,
        } => {
            let (curves, folds) = curves(&IsolatorModel(osc), job, ctl)?;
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
            let model = CabinModel {
                cabin6,
                dof: direction.dof(),
            };
            let (curves, folds) = curves(&model, job, ctl)?;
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
