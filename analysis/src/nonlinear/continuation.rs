//! Continuation: the periodic steady state of the nonlinear isolator as a whole curve over
//! frequency — both stable branches, the unstable one between the folds, each point's
//! stability and the fold (jump) frequencies. The independent second method beside the time
//! domain (thesis §4.2.3, §4.3.5; docs/design.md, Nonlinear transfer functions).
//!
//! # Method, and why
//! * **Harmonic balance with AFT** (`continuation/hb.rs`):
//!   `y(t) = a0 + Σ_{k≤H} (a_k cos kΩt + b_k sin kΩt)` per DOF, all orders (even ones too — the NSM law is odd, but a
//!   symmetry-breaking solution or an end stop with an offset must not be excluded by
//!   construction). The force is evaluated at `N` samples per period (`N ≥ 4H + 2`, so the
//!   tangent-stiffness harmonics up to `2H` that form the Jacobian are not aliased) and the
//!   Jacobian is analytic (product-to-sum identities on the discrete sums). HB is chosen over
//!   shooting because the response is smooth (no impacts unless end stops are fitted), seven
//!   harmonics reach 1e-5 on the folds, and a point costs about three `(2H+1)·ndof` LU solves
//!   instead of integrating the period repeatedly — which is what makes the 5 ms / 100 ms
//!   budgets possible.
//! * **Pseudo-arclength continuation** (`continuation/tracker.rs`) in `(x/A, ln f)`: follows
//!   the curve through its turning points; folds are where the frequency component of the
//!   tangent changes sign, refined on the arc to |τ_f| < 1e-10 (Seydel 2010, §4.4–4.6).
//! * **Stability** (`continuation/floquet.rs`): Floquet multipliers from the monodromy matrix
//!   of the variational equation integrated (RK4) along the HB orbit; stable iff all
//!   |μ| < 1. Chosen over Hill's method: no spurious-eigenvalue sorting, and `2·ndof`
//!   columns over one period cost less than a `2·ndof·(2H+1)` eigenproblem. The points are
//!   independent, so they are evaluated in parallel (rayon) — bit-for-bit deterministic.
//!   A stability change away from a fold is reported as a [`Bifurcation`] (branch point,
//!   period doubling, Neimark–Sacker); the continuation stays on the period-T branch.
//! * **Domain guard**: a Newton step whose AFT samples reach |y| ≥ L is cut back; a candidate
//!   whose fine-grid (`peak_samples`) motion reaches 0.999 L is rejected — never reported;
//!   a branch that cannot go on without it ends as [`CurveOutcome::DomainLimit`].
//! * **Stroke**: without end stops, a branch that reaches the stroke limit (default 0.95 L)
//!   ends there: the crossing is located on the arc, reported as a point with
//!   [`PointOutcome::StrokeExceeded`] and no transmissibility, and the curve's outcome is
//!   [`CurveOutcome::StrokeExceeded`] with the frequency (and mount for 6 DOF). The rest of
//!   the curve is then traced from `f_stop` downwards ([`ReturnBranch`]). With end stops the
//!   contact spring (corner rounded over ±1 % of the gap, so the AFT residual stays smooth)
//!   is part of the force law and the branch continues.
//!
//! Output: `response_amplitude_m` is the peak |z| of the **absolute** motion `z = y + z_b`
//! over a period, reconstructed from the harmonics on `peak_samples` points (relative error
//! of a sampled sinusoid's peak ≤ (π/peak_samples)²/2 = 7.5e-5 at 256).

mod dense;
mod floquet;
mod hb;
mod tracker;

use crate::dof::Vec6;
use crate::nonlinear::model::{
    Cabin6, CurvePoint, CurvePoint6, EndStop, Fold, Oscillator1, PointOutcome, Restoring,
};

use floquet::Floquet;
use hb::{Element, HbSystem};
use tracker::{RawCurve, RawOutcome, Tracker};

/// Numerical settings of the continuation. Defaults are what the tests and benchmarks use.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(default, deny_unknown_fields)]
pub struct ContinuationOptions {
    /// Harmonics H (orders 0..=H, cos and sin). 7 is within 1.2e-5 of H = 15 on the NSM's
    /// folds at 0.7 L and within 3.3e-3 on the located stroke frequency at 0.95 L (test
    /// `harmonic_truncation_is_converged_for_the_nsm`).
    pub harmonics: usize,
    /// AFT samples per period; raised to `4H + 2` if smaller.
    pub time_samples: usize,
    /// First arclength step (scaled units: x/A and ln f).
    pub initial_step: f64,
    /// Below this step the branch is given up (the curve ends as `no_convergence`).
    pub min_step: f64,
    pub max_step: f64,
    /// Largest advance of ln f per step (0.04 ≈ 100 points over 0.2–10 Hz away from peaks).
    pub max_log_frequency_step: f64,
    /// Reject a step whose tangent turns more than this (cosine) — keeps the corrector on
    /// the branch it started from.
    pub min_tangent_cos: f64,
    /// Newton converged when the max-norm step ≤ tol·(1 + ‖u‖∞) in scaled units.
    pub newton_tolerance: f64,
    pub max_newton_iterations: usize,
    /// Accepted points per curve before the curve ends as `max_points`.
    pub max_points: usize,
    /// Samples per period for peaks (response, stroke) and the fine-grid domain check.
    pub peak_samples: usize,
    /// Compute Floquet stability for every point.
    pub stability: bool,
    /// RK4 steps of the monodromy integration: at least this many per period …
    pub floquet_min_steps: usize,
    /// … and at least this many per period of the fastest linearised natural frequency …
    pub floquet_steps_per_natural_period: usize,
    /// … but never more than this.
    pub floquet_max_steps: usize,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            harmonics: 7,
            time_samples: 64,
            initial_step: 0.05,
            min_step: 1e-7,
            max_step: 0.5,
            max_log_frequency_step: 0.04,
            min_tangent_cos: 0.9,
            newton_tolerance: 1e-8,
            max_newton_iterations: 12,
            max_points: 2000,
            peak_samples: 256,
            stability: true,
            floquet_min_steps: 32,
            floquet_steps_per_natural_period: 20,
            floquet_max_steps: 20_000,
        }
    }
}

/// How a curve ended. Only `Completed` reached `f_stop`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum CurveOutcome {
    /// The branch was followed from `f_start` to `f_stop`.
    Completed,
    /// The relative motion reached the stroke limit at this frequency (the last point, no
    /// transmissibility); `mount` names the element for 6 DOF.
    StrokeExceeded {
        frequency_hz: f64,
        mount: Option<String>,
    },
    /// `max_points` accepted before `f_stop`; the last point's frequency.
    MaxPoints { frequency_hz: f64 },
    /// The corrector failed even at the smallest step, at this frequency.
    NoConvergence { frequency_hz: f64 },
    /// The branch cannot continue without the relative motion reaching |y| ≥ L, where the
    /// force law is undefined (with end stops: the contact spring is too soft to hold the
    /// motion inside the mechanism's travel), at this frequency.
    DomainLimit { frequency_hz: f64 },
    /// The branch turned back past its starting frequency (an isola-like curve), here.
    LeftRange { frequency_hz: f64 },
    /// The branch came back onto a fold it had already passed (here): the discretised curve
    /// is a closed loop. Physically a forced curve from rest is not; it happens when stiff
    /// end stops are under-resolved — raise `harmonics` and `time_samples`.
    ClosedLoop { frequency_hz: f64 },
    /// The input or the options cannot be analysed; nothing was computed.
    InvalidInput { detail: String },
}

/// How a Floquet multiplier leaves (or enters) the unit circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum BifurcationKind {
    /// Real multiplier through +1 away from a fold: a branch point — for the symmetric cabin
    /// the symmetry-breaking onset of rocking.
    BranchPoint,
    /// Real multiplier through −1: a period-2T (subharmonic) response branches off.
    PeriodDoubling,
    /// Complex pair through |μ| = 1: a quasi-periodic (beating) response branches off.
    NeimarkSacker,
}

/// A stability change of the followed branch that is not a fold. Past it the physical
/// response leaves this period-T branch (rocking, subharmonic or quasi-periodic motion);
/// the continuation keeps following the now-unstable branch and does not switch onto the
/// new one — a time-domain run shows where the motion goes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Bifurcation {
    /// Interpolated where |μ| = 1 between the two bracketing points.
    pub frequency_hz: f64,
    pub kind: BifurcationKind,
    /// True when the branch regains stability here (in arclength order).
    pub becomes_stable: bool,
}

/// How the critical multiplier `re + i·im` (|im| taken) crosses the unit circle: a complex
/// pair (Neimark–Sacker), through −1 (period doubling) or through +1 (branch point).
pub fn classify_multiplier(re: f64, im: f64) -> BifurcationKind {
    if im.abs() > 1e-3 * re.hypot(im) {
        BifurcationKind::NeimarkSacker
    } else if re < 0.0 {
        BifurcationKind::PeriodDoubling
    } else {
        BifurcationKind::BranchPoint
    }
}

/// Stability changes between consecutive points with no fold between them.
fn bifurcations(raw: &RawCurve, nx: usize) -> Vec<Bifurcation> {
    let mut out = Vec::new();
    for (i, w) in raw.points.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let (Some(sa), Some(sb), Some(ma), Some(mb)) =
            (a.stable, b.stable, a.max_multiplier, b.max_multiplier)
        else {
            continue;
        };
        if sa == sb || raw.fold_after.contains(&i) {
            continue;
        }
        let (na, nb) = (ma.0.hypot(ma.1), mb.0.hypot(mb.1));
        let (fa, fb) = (a.u[nx].exp(), b.u[nx].exp());
        let s = ((1.0 - na) / (nb - na)).clamp(0.0, 1.0);
        let crit = if sa { mb } else { ma };
        let kind = classify_multiplier(crit.0, crit.1);
        out.push(Bifurcation {
            frequency_hz: fa + s * (fb - fa),
            kind,
            becomes_stable: sb,
        });
    }
    out
}

/// Per-point numbers behind a curve point (for checks and diagnostics).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PointDiagnostics {
    /// Harmonic coefficients (m) of the relative motion `y = q − q_b`, DOF by DOF, each
    /// `[a0, a1, b1, a2, b2, …, aH, bH]` of `y(θ) = a0 + Σ a_k cos kθ + b_k sin kθ`, θ = Ωt.
    pub harmonics_m: Vec<f64>,
    /// Largest Floquet multiplier modulus (None if not computed).
    pub floquet_multiplier_max: Option<f64>,
    /// That multiplier as `[re, |im|]`.
    pub floquet_multiplier_critical: Option<[f64; 2]>,
    pub newton_iterations: usize,
    /// Scaled arclength from the first point.
    pub arclength: f64,
}

/// A nonlinear transmissibility curve by continuation: `P` is [`CurvePoint`] (1 DOF) or
/// [`CurvePoint6`] (6 DOF; folds then give the excited DOF's absolute peak).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContinuationCurve<P = CurvePoint> {
    /// In arclength order, unstable points included (`stable = Some(false)`).
    pub points: Vec<P>,
    /// Turning points in arclength order.
    pub folds: Vec<Fold>,
    /// Stability changes that are not folds (see [`Bifurcation`]), e.g. the cabin's heave
    /// branch becoming unstable to rocking (parametric excitation of roll/pitch through the
    /// NSM stiffness at 2Ω).
    pub bifurcations: Vec<Bifurcation>,
    pub outcome: CurveOutcome,
    /// Parallel to `points`.
    pub diagnostics: Vec<PointDiagnostics>,
    /// Present when `outcome` is `stroke_exceeded`, `domain_limit`, `no_convergence` or
    /// `closed_loop`.
    pub return_branch: Option<ReturnBranch<P>>,
}

/// The 6-DOF [`ContinuationCurve`].
pub type ContinuationCurve6 = ContinuationCurve<CurvePoint6>;

/// The rest of a curve whose branch from `f_start` stopped early (stroke, domain, no
/// convergence): traced from `f_stop` down in frequency — the isolation branch, its fold and
/// the unstable branch above it — until it stops too. Without it a stroke-limited curve would
/// report nothing above the resonance, where the excitation (cutter 2–4 Hz) usually is.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReturnBranch<P = CurvePoint> {
    /// In arclength order from `f_stop`.
    pub points: Vec<P>,
    pub folds: Vec<Fold>,
    pub bifurcations: Vec<Bifurcation>,
    pub outcome: CurveOutcome,
    pub diagnostics: Vec<PointDiagnostics>,
}

/// The 6-DOF [`ReturnBranch`].
pub type ReturnBranch6 = ReturnBranch<CurvePoint6>;

impl<P> ContinuationCurve<P> {
    /// Nothing computed: the input or the options cannot be analysed.
    fn invalid(detail: String) -> Self {
        ContinuationCurve {
            points: vec![],
            folds: vec![],
            bifurcations: vec![],
            outcome: CurveOutcome::InvalidInput { detail },
            diagnostics: vec![],
            return_branch: None,
        }
    }

    /// The branch from `f_start` and, when it stopped early, the one back from `f_stop`.
    fn from_branches(main: ReturnBranch<P>, return_branch: Option<ReturnBranch<P>>) -> Self {
        ContinuationCurve {
            points: main.points,
            folds: main.folds,
            bifurcations: main.bifurcations,
            outcome: main.outcome,
            diagnostics: main.diagnostics,
            return_branch,
        }
    }
}

/// Frequency [Hz] of the log-frequency parameter; the range ends are solved at exactly
/// `ln f`, so they are reported as the caller's numbers rather than `exp(ln f)`.
fn frequency_of(p: f64, f_start_hz: f64, f_stop_hz: f64) -> f64 {
    if p == f_start_hz.ln() {
        f_start_hz
    } else if p == f_stop_hz.ln() {
        f_stop_hz
    } else {
        p.exp()
    }
}

/// Whether a branch that ended like this leaves part of the range unexplored from above.
fn needs_return_branch(o: &RawOutcome) -> bool {
    matches!(
        o,
        RawOutcome::StrokeExceeded { .. }
            | RawOutcome::DomainLimit { .. }
            | RawOutcome::NoConvergence { .. }
            | RawOutcome::ClosedLoop { .. }
    )
}

fn check_common(
    a_m: f64,
    f_start_hz: f64,
    f_stop_hz: f64,
    opts: &ContinuationOptions,
) -> Result<(), String> {
    if !(a_m.is_finite() && a_m > 0.0) {
        return Err("base amplitude must be a positive finite number [m]".into());
    }
    if !(f_start_hz.is_finite()
        && f_stop_hz.is_finite()
        && f_start_hz > 0.0
        && f_stop_hz > f_start_hz)
    {
        return Err("need 0 < f_start < f_stop, finite [Hz]".into());
    }
    let o = opts;
    if o.harmonics == 0 || o.harmonics > 64 {
        return Err("harmonics must be 1..=64".into());
    }
    let steps_ok = o.min_step > 0.0
        && o.initial_step >= o.min_step
        && o.max_step >= o.initial_step
        && o.max_step.is_finite()
        && o.max_log_frequency_step > 0.0
        && o.max_log_frequency_step.is_finite();
    if !steps_ok {
        return Err(
            "steps must satisfy 0 < min_step ≤ initial_step ≤ max_step, max_log_frequency_step > 0"
                .into(),
        );
    }
    let tol_ok = o.newton_tolerance > 0.0 && o.newton_tolerance < 1e-2;
    if !tol_ok || o.max_newton_iterations < 2 {
        return Err("newton_tolerance must be in (0, 1e-2) and max_newton_iterations ≥ 2".into());
    }
    let cos_ok = o.min_tangent_cos > -1.0 && o.min_tangent_cos < 1.0;
    if !cos_ok {
        return Err("min_tangent_cos must be in (−1, 1)".into());
    }
    if o.max_points < 2 || o.peak_samples < 16 || o.floquet_min_steps == 0 {
        return Err("max_points ≥ 2, peak_samples ≥ 16, floquet_min_steps ≥ 1".into());
    }
    Ok(())
}

fn time_samples(opts: &ContinuationOptions) -> usize {
    opts.time_samples.max(4 * opts.harmonics + 2)
}

fn check_element(
    name: &str,
    law: &dyn Restoring,
    stroke: f64,
    stop: Option<EndStop>,
) -> Result<(), String> {
    let at_rest_ok = matches!(
        (law.force_n(0.0), law.stiffness_n_per_m(0.0)),
        (Some(f), Some(k)) if f.is_finite() && k.is_finite()
    );
    if !(at_rest_ok && law.domain_limit_m() > 0.0) {
        return Err(format!("{name}: the force law is not defined at y = 0"));
    }
    match stop {
        // NaN-safe: a NaN stroke fails `> 0` and is refused.
        None if stroke.is_nan() || stroke <= 0.0 => {
            Err(format!("{name}: stroke limit must be positive [m]"))
        }
        Some(s)
            if !(s.gap_m > 0.0
                && s.contact_stiffness_n_per_m >= 0.0
                && s.contact_stiffness_n_per_m.is_finite()) =>
        {
            Err(format!(
                "{name}: end stop needs gap > 0 and a finite contact stiffness ≥ 0"
            ))
        }
        _ => Ok(()),
    }
}

fn raw_outcome(raw: &RawOutcome, mount: impl Fn(usize) -> Option<String>) -> CurveOutcome {
    let hz = |p: f64| p.exp();
    match *raw {
        RawOutcome::Completed => CurveOutcome::Completed,
        RawOutcome::StrokeExceeded { p, element } => CurveOutcome::StrokeExceeded {
            frequency_hz: hz(p),
            mount: mount(element),
        },
        RawOutcome::MaxPoints { p } => CurveOutcome::MaxPoints {
            frequency_hz: hz(p),
        },
        RawOutcome::NoConvergence { p } => CurveOutcome::NoConvergence {
            frequency_hz: hz(p),
        },
        RawOutcome::LeftRange { p } => CurveOutcome::LeftRange {
            frequency_hz: hz(p),
        },
        RawOutcome::DomainLimit { p } => CurveOutcome::DomainLimit {
            frequency_hz: hz(p),
        },
        RawOutcome::ClosedLoop { p } => CurveOutcome::ClosedLoop {
            frequency_hz: hz(p),
        },
    }
}

/// Absolute-motion samples `q(θ_m) = y(θ_m) + A sin θ_m e_j`, DOF-major `[dof][m]`.
fn absolute_samples(sys: &HbSystem, u: &[f64], nf: usize) -> Vec<Vec<f64>> {
    (0..sys.ndof)
        .map(|i| {
            let mut buf = Vec::with_capacity(nf);
            let mut coef = sys.dof_coefficients(u, i);
            if i == sys.base_dof {
                // z = y + A sin θ: the base motion is the sin-1 coefficient A.
                coef[2] += sys.base_amplitude_m;
            }
            sys.synthesize(&coef, nf, &mut buf);
            buf
        })
        .collect()
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

fn diagnostics(sys: &HbSystem, raw: &RawCurve) -> Vec<PointDiagnostics> {
    let nx = sys.nx();
    raw.points
        .iter()
        .map(|p| PointDiagnostics {
            harmonics_m: p.u[..nx].iter().map(|x| x * sys.base_amplitude_m).collect(),
            floquet_multiplier_max: p.max_multiplier.map(|(re, im)| re.hypot(im)),
            floquet_multiplier_critical: p.max_multiplier.map(|(re, im)| [re, im]),
            newton_iterations: p.newton_iterations,
            arclength: p.arclength,
        })
        .collect()
}

/// The whole 1-DOF steady-state curve from `f_start_hz` to `f_stop_hz` for base amplitude
/// `A` (thesis eq. 78–80, F restoring): `m ÿ + c ẏ + F(y) = m A Ω² sin Ωt`, `y = z − z_b`.
/// See the module documentation for the method; never panics, never returns NaN — every way
/// of ending is a [`CurveOutcome`].
pub fn curve_1dof(
    osc: &Oscillator1,
    base_amplitude_m: f64,
    f_start_hz: f64,
    f_stop_hz: f64,
    opts: &ContinuationOptions,
) -> ContinuationCurve {
    let invalid = ContinuationCurve::invalid;
    if let Err(d) = check_common(base_amplitude_m, f_start_hz, f_stop_hz, opts) {
        return invalid(d);
    }
    if !(osc.mass_kg.is_finite() && osc.mass_kg > 0.0) {
        return invalid("mass must be positive [kg]".into());
    }
    if !(osc.damping_n_s_per_m.is_finite() && osc.damping_n_s_per_m >= 0.0) {
        return invalid("damping must be finite and ≥ 0 [N·s/m]".into());
    }
    if let Err(d) = check_element(
        "element",
        osc.element.as_ref(),
        osc.stroke_limit_m,
        osc.end_stop,
    ) {
        return invalid(d);
    }
    let sys = HbSystem::new(
        1,
        opts.harmonics,
        time_samples(opts),
        vec![osc.mass_kg],
        vec![osc.damping_n_s_per_m],
        vec![0.0],
        0,
        base_amplitude_m,
        vec![Element {
            t: vec![1.0],
            law: osc.element.clone(),
            stroke_limit_m: osc.stroke_limit_m,
            end_stop: osc.end_stop,
        }],
        opts.peak_samples,
    );
    let a = base_amplitude_m;
    let nf = opts.peak_samples;
    let hz = |p: f64| frequency_of(p, f_start_hz, f_stop_hz);
    let assemble = |raw: &RawCurve| {
        let points = raw
            .points
            .iter()
            .map(|p| {
                let stroke = p.element_peaks_m[0];
                if p.stroke_exceeded {
                    return CurvePoint {
                        frequency_hz: hz(p.u[sys.nx()]),
                        response_amplitude_m: None,
                        transmissibility: None,
                        relative_stroke_m: Some(stroke),
                        stable: None,
                        floquet_multiplier_max: None,
                        floquet_multiplier_critical: None,
                        period_multiple: None,
                        window_periods: None,
                        outcome: PointOutcome::StrokeExceeded,
                    };
                }
                let z = peak(&absolute_samples(&sys, &p.u, nf)[0]);
                CurvePoint {
                    frequency_hz: hz(p.u[sys.nx()]),
                    response_amplitude_m: Some(z),
                    transmissibility: Some(z / a),
                    relative_stroke_m: Some(stroke),
                    stable: p.stable,
                    floquet_multiplier_max: p.max_multiplier.map(|(re, im)| re.hypot(im)),
                    floquet_multiplier_critical: p.max_multiplier.map(|(re, im)| [re, im]),
                    period_multiple: Some(1),
                    window_periods: Some(1),
                    outcome: PointOutcome::Converged,
                }
            })
            .collect();
        let folds = raw
            .folds
            .iter()
            .map(|u| Fold {
                frequency_hz: hz(u[sys.nx()]),
                response_amplitude_m: peak(&absolute_samples(&sys, u, nf)[0]),
            })
            .collect();
        ReturnBranch {
            points,
            folds,
            bifurcations: bifurcations(raw, sys.nx()),
            outcome: raw_outcome(&raw.outcome, |_| None),
            diagnostics: diagnostics(&sys, raw),
        }
    };
    trace(&sys, opts, f_start_hz, f_stop_hz, assemble)
}

fn track(sys: &HbSystem, opts: &ContinuationOptions, f_start_hz: f64, f_stop_hz: f64) -> RawCurve {
    let floquet = if opts.stability {
        Floquet::new(
            sys,
            opts.floquet_min_steps,
            opts.floquet_steps_per_natural_period,
            opts.floquet_max_steps,
        )
    } else {
        None
    };
    Tracker::new(sys, opts, floquet).run(f_start_hz.ln(), f_stop_hz.ln())
}

/// The branch from `f_start_hz` and, when it stopped early, the one traced back from
/// `f_stop_hz`, each turned into report points by `assemble`.
fn trace<P>(
    sys: &HbSystem,
    opts: &ContinuationOptions,
    f_start_hz: f64,
    f_stop_hz: f64,
    assemble: impl Fn(&RawCurve) -> ReturnBranch<P>,
) -> ContinuationCurve<P> {
    let raw = track(sys, opts, f_start_hz, f_stop_hz);
    let main = assemble(&raw);
    let return_branch = needs_return_branch(&raw.outcome)
        .then(|| assemble(&track(sys, opts, f_stop_hz, f_start_hz)));
    ContinuationCurve::from_branches(main, return_branch)
}

/// The 6-DOF cabin's steady-state curve for base excitation `q_b = A sin(Ωt) e_j` in
/// `base_dof` (0 surge, 1 sway, 2 heave — base rotations are disregarded, thesis §4.3.5):
/// `M ÿ + C ẏ + K_lin y + Σ_e t_e F_e(t_eᵀ y) = A Ω² M e_j sin Ωt`, `y = q − q_b`.
/// Per point: per-DOF absolute peaks and transmissibility, the named points' peaks, the
/// largest relative vertical deflection and the critical mount (largest peak/stroke ratio).
///
/// Long on purpose: the model's assembly, the continuation call and the per-point
/// post-processing read the converged harmonic coefficients in place, point by point; the
/// continuation itself is `Tracker::track`.
pub fn curve_6dof(
    cabin: &Cabin6,
    base_dof: usize,
    base_amplitude_m: f64,
    f_start_hz: f64,
    f_stop_hz: f64,
    opts: &ContinuationOptions,
) -> ContinuationCurve6 {
    let invalid = ContinuationCurve::invalid;
    if let Err(d) = check_common(base_amplitude_m, f_start_hz, f_stop_hz, opts) {
        return invalid(d);
    }
    if base_dof > 2 {
        return invalid("base_dof must be 0 (surge), 1 (sway) or 2 (heave)".into());
    }
    let finite = |m: &crate::dof::Mat6| m.iter().all(|v| v.is_finite());
    let all_finite =
        finite(&cabin.mass) && finite(&cabin.damping) && finite(&cabin.linear_stiffness);
    if !all_finite {
        return invalid("cabin matrices must be finite".into());
    }
    for ve in &cabin.vertical_elements {
        if !ve.t_z.iter().all(|v| v.is_finite()) {
            return invalid(format!("{}: t_z must be finite", ve.mount_name));
        }
        if let Err(d) = check_element(
            &ve.mount_name,
            ve.element.as_ref(),
            ve.stroke_limit_m,
            ve.end_stop,
        ) {
            return invalid(d);
        }
    }
    let rows = |m: &crate::dof::Mat6| (0..36).map(|k| m[(k / 6, k % 6)]).collect::<Vec<_>>();
    let elements = cabin
        .vertical_elements
        .iter()
        .map(|ve| Element {
            t: ve.t_z.iter().copied().collect(),
            law: ve.element.clone(),
            stroke_limit_m: ve.stroke_limit_m,
            end_stop: ve.end_stop,
        })
        .collect();
    let sys = HbSystem::new(
        6,
        opts.harmonics,
        time_samples(opts),
        rows(&cabin.mass),
        rows(&cabin.damping),
        rows(&cabin.linear_stiffness),
        base_dof,
        base_amplitude_m,
        elements,
        opts.peak_samples,
    );
    if opts.stability
        && Floquet::new(
            &sys,
            opts.floquet_min_steps,
            opts.floquet_steps_per_natural_period,
            opts.floquet_max_steps,
        )
        .is_none()
    {
        return invalid("the mass matrix is singular".into());
    }
    let a = base_amplitude_m;
    let nf = opts.peak_samples;
    let hz = |p: f64| frequency_of(p, f_start_hz, f_stop_hz);
    let mount = |e: usize| cabin.vertical_elements.get(e).map(|v| v.mount_name.clone());
    let critical = |peaks: &[f64]| {
        let mut best: Option<(usize, f64)> = None;
        for (e, (ve, &pk)) in cabin.vertical_elements.iter().zip(peaks).enumerate() {
            let lim = ve.end_stop.map_or(ve.stroke_limit_m, |s| s.gap_m);
            let r = pk / lim;
            if best.is_none_or(|(_, b)| r > b) {
                best = Some((e, r));
            }
        }
        best.map(|(e, _)| e)
    };
    let assemble = |raw: &RawCurve| {
        let points = raw
            .points
            .iter()
            .map(|p| {
                let max_stroke = (!p.element_peaks_m.is_empty()).then(|| peak(&p.element_peaks_m));
                let crit = critical(&p.element_peaks_m).and_then(mount);
                let frequency_hz = hz(p.u[sys.nx()]);
                if p.stroke_exceeded {
                    return CurvePoint6 {
                        frequency_hz,
                        response_amplitude: None,
                        transmissibility: None,
                        point_amplitude_m: None,
                        max_relative_stroke_m: max_stroke,
                        critical_mount: crit,
                        stable: None,
                        floquet_multiplier_max: None,
                        floquet_multiplier_critical: None,
                        period_multiple: None,
                        window_periods: None,
                        outcome: PointOutcome::StrokeExceeded,
                    };
                }
                let q = absolute_samples(&sys, &p.u, nf);
                let mut resp = [0.0; 6];
                for (r, qi) in resp.iter_mut().zip(&q) {
                    *r = peak(qi);
                }
                let pts = cabin
                    .points
                    .iter()
                    .map(|(_, t)| {
                        let mut pk = [0.0_f64; 3];
                        // Sample m of the absolute motion is column m across the DOF rows of q.
                        let columns = (0..nf).map(|m| Vec6::from_fn(|i, _| q[i][m]));
                        for qm in columns {
                            let x = t * qm;
                            for (p, v) in pk.iter_mut().zip(x.iter()) {
                                *p = p.max(v.abs());
                            }
                        }
                        pk
                    })
                    .collect();
                CurvePoint6 {
                    frequency_hz,
                    response_amplitude: Some(resp),
                    transmissibility: Some(resp.map(|r| r / a)),
                    point_amplitude_m: Some(pts),
                    max_relative_stroke_m: max_stroke,
                    critical_mount: crit,
                    stable: p.stable,
                    floquet_multiplier_max: p.max_multiplier.map(|(re, im)| re.hypot(im)),
                    floquet_multiplier_critical: p.max_multiplier.map(|(re, im)| [re, im]),
                    period_multiple: Some(1),
                    window_periods: Some(1),
                    outcome: PointOutcome::Converged,
                }
            })
            .collect();
        let folds = raw
            .folds
            .iter()
            .map(|u| Fold {
                frequency_hz: hz(u[sys.nx()]),
                response_amplitude_m: peak(&absolute_samples(&sys, u, nf)[base_dof]),
            })
            .collect();
        ReturnBranch {
            points,
            folds,
            bifurcations: bifurcations(raw, sys.nx()),
            outcome: raw_outcome(&raw.outcome, mount),
            diagnostics: diagnostics(&sys, raw),
        }
    };
    trace(&sys, opts, f_start_hz, f_stop_hz, assemble)
}
