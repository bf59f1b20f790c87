//! Time-domain steady states of the base-excited isolator (thesis §4.2.3, §4.3.4–4.3.5):
//! integrate `m ÿ + c ẏ + F(y) = m A Ω² sin Ωt` (relative coordinate `y = z − z_b`, restoring
//! force) period after period until successive periods agree, then read the peak |z|.
//!
//! Integrator: [`crate::numerics::dopri5`] (Dormand–Prince 5(4) with dense output); this
//! module adds what is specific to a base-excited isolator on top of it.
//!
//! Steady-state detection (not assumed): the response is sampled at fixed phases of every
//! period; `d_n` = the largest change of the sampled waveform from period n−1 to n. The
//! transient decays geometrically, `d_n ~ ρⁿ`, so the distance to the periodic orbit is
//! `≈ d_n ρ/(1 − ρ)` — far more than `d_n` itself when the decay per period is slow (high
//! forcing frequency, light damping, and above all near a fold where ρ → 1). ρ is measured
//! from the envelope (sliding maximum over a window covering a transient oscillation) and
//! never taken below the linear system's mean contraction. A point converges (period-1) when
//! that estimated remaining error is below `steady_tolerance` × the response amplitude. A
//! waveform that repeats after n ≤ 8 periods instead is `subharmonic` (period n, maxima over
//! the n periods); a point still decaying when its budget runs out is `not_converged`, one
//! that is not decaying at all `non_periodic` (quasi-periodic or chaotic) — both with the
//! maxima over the last 32 periods, never one period's numbers.
//!
//! Extrema (the peaks of |z| per DOF, the element strokes, the named points) are located on
//! the dense output at the zeros of their rates in every step, not read from samples; the
//! stroke limit is checked there too, and a crossing is located in time.
//!
//! Stability: every periodic orbit gets its Floquet multipliers, from the monodromy matrix
//! of the variational equation integrated along the orbit (the tangent stiffness read on the
//! dense output; the same RK4 as the continuation's Floquet step, Nayfeh & Balachandran 1995
//! §3.4), so `stable` (all |μ| < 1) means in the time domain what it means in continuation. A
//! symmetric model never leaves its symmetric subspace, so an orbit the integration converges
//! to can still be unstable to motion outside it (the symmetric cabin's rocking, VALIDATION F1).
//!
//! Sweeps continue from the previous point's steady state (phase-matched: the absolute motion
//! at phase 0 is kept, velocities scale with the frequency), through adaptive sub-steps
//! between the grid points (at most 5 % in frequency, halved where the response changes by
//! more than 15 %, down to 0.1 %), so a hardening isolator follows its upper branch on an
//! up-sweep until it jumps, and its lower branch on a down-sweep, whatever the grid.

use std::sync::Arc;

use nalgebra::Complex;

use super::model::{Cabin6, CurvePoint, CurvePoint6, Oscillator1, PointOutcome};
use crate::dof::{Mat6, Vec6};
pub use crate::numerics::{Dense, Dopri5, ForcedSystem, StepFailure};
use crate::restoring::Restoring;
use crate::{AnalysisError, Control};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// Sweep direction over the frequency grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum SweepDirection {
    Up,
    Down,
}

/// Tolerances and budgets of the time-domain solver.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDomainOptions {
    /// Relative tolerance of each Runge–Kutta step (absolute parts scale with the base motion).
    pub rtol: f64,
    /// Estimated remaining distance to the periodic orbit, relative to the response amplitude,
    /// below which a point counts as steady.
    pub steady_tolerance: f64,
    /// Periods always simulated before convergence is judged.
    pub min_periods: usize,
    /// Budget per frequency point; past it the point is `not_converged`.
    pub max_periods: usize,
    /// Samples per period at which the waveform is compared and the peak is read (the peak is
    /// (the peaks themselves are located on the dense output, see [`steady_state`]).
    pub samples_per_period: usize,
    /// Accelerate the decay of the transient by minimal-polynomial extrapolation of the
    /// period-to-period (Poincaré) map — see [`steady_state`]. Off: plain integration.
    pub extrapolate: bool,
    /// Floquet multipliers of every periodic orbit (the monodromy of the variational
    /// equation along the orbit); off: `stable` is `null` (for measuring their cost).
    pub floquet: bool,
    /// Adaptive sub-steps between the grid points of a sweep (see `MAX_SUBSTEP_LN_F`); off:
    /// each grid point starts from the previous one directly (for measuring their effect).
    pub substeps: bool,
}

impl Default for TimeDomainOptions {
    fn default() -> Self {
        TimeDomainOptions {
            rtol: 1e-8,
            steady_tolerance: 1e-4,
            min_periods: 4,
            max_periods: 2000,
            samples_per_period: 64,
            extrapolate: true,
            floquet: true,
            substeps: true,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Periodic steady state of a base-excited system
// ---------------------------------------------------------------------------------------------

/// What the steady-state driver needs to know of a model with `N` states, `D` displacements
/// (the first `D` states; the next `D` are their velocities).
pub(crate) trait BaseExcited<const N: usize> {
    /// `x' = f(t, x)` at base amplitude `a` and circular frequency `w`.
    fn rhs(&self, a: f64, w: f64, t: f64, x: &[f64; N]) -> Option<[f64; N]>;
    /// Index of the element whose relative stroke is at or past its limit, if any.
    fn stroke_exceeded(&self, x: &[f64; N]) -> Option<usize>;
    /// Base displacement (per displacement DOF) for `a sin(phase)` = `a sin(w t)`; the relative
    /// state plus this gives the absolute motion.
    fn base_unit(&self) -> [f64; N];
    /// Linear system's mean decay rate of transients, σ = ζω [1/s] (a floor for ρ), and the
    /// lowest linearised natural frequency [rad/s] (sets the envelope window).
    fn decay_rate_and_omega(&self) -> (f64, f64);
    /// Absolute tolerance per state at base amplitude `a` and frequency `w`.
    fn atol(&self, a: f64, w: f64, rtol: f64) -> [f64; N];
    /// Number of displacement DOFs (the first `dofs` states).
    fn dofs(&self) -> usize;
    /// Order k of the Poincaré-map extrapolation (number of multipliers fitted).
    fn extrapolation_order(&self) -> usize;
    /// The signals whose extrema over a period are located on the dense output: first the
    /// `dofs()` absolute displacements, then the `elements()` relative strokes, then any
    /// further outputs of the model (the cabin's named points).
    fn signals(&self) -> &[Signal<N>];
    /// Number of nonlinear elements.
    fn elements(&self) -> usize;
    /// |stroke| of element `e` at which the point ends `stroke_exceeded` (the stroke limit;
    /// with end stops the mechanism's own domain limit).
    fn stroke_cutoff_m(&self, e: usize) -> f64;
    /// The stroke limit element `e`'s closeness is judged against (the critical element is
    /// the one with the largest stroke / limit).
    fn stroke_limit_m(&self, e: usize) -> f64;
    /// `M⁻¹ K_t(x)` row-major `dofs × dofs`: the tangent stiffness of all restoring forces at
    /// the relative state `x` (linear parts included), for the variational equation.
    fn tangent_minv_k(&self, x: &[f64; N], out: &mut [f64]) -> Option<()>;
    /// `M⁻¹ C` row-major `dofs × dofs`.
    fn minv_c(&self) -> &[f64];
}

/// A linear output of the state, `s = w·y + b·A sin Ωt` (its rate `w·ẏ + b·AΩ cos Ωt`), with
/// `w` on the displacement states: an absolute displacement (b = the base's share), an
/// element's relative stroke (b = 0) or a named point's absolute translation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Signal<const N: usize> {
    pub w: [f64; N],
    pub base: f64,
}

impl<const N: usize> Signal<N> {
    /// `s` at the state `x`, with the base displacement `zb = A sin Ωt` of that time.
    #[inline]
    fn value(&self, x: &[f64; N], dofs: usize, zb: f64) -> f64 {
        let lin: f64 = self.w[..dofs]
            .iter()
            .zip(&x[..dofs])
            .map(|(c, v)| c * v)
            .sum();
        self.base * zb + lin
    }
    /// `ṡ` at the state `x`, with the base velocity `vb = AΩ cos Ωt` of that time.
    #[inline]
    fn rate(&self, x: &[f64; N], dofs: usize, vb: f64) -> f64 {
        let lin: f64 = self.w[..dofs]
            .iter()
            .zip(&x[dofs..2 * dofs])
            .map(|(c, v)| c * v)
            .sum();
        self.base * vb + lin
    }
}

/// One converged (or not) response at one frequency.
#[derive(Debug, Clone)]
pub(crate) struct Steady<const N: usize> {
    /// Relative state at phase 0 at the end (start of the next point).
    pub x_end: [f64; N],
    /// Peak |absolute displacement| per displacement DOF over the reporting window.
    pub peak_abs: [f64; N],
    /// Peak |relative stroke| over the window and the element index (the element with the
    /// largest stroke / limit); for `stroke_exceeded` the located crossing of the cut-off.
    pub peak_stroke: (f64, usize),
    /// Peak |s| of every [`BaseExcited::signals`] over the window.
    pub signal_peaks: Vec<f64>,
    /// Samples of the relative state over the last period.
    pub samples: Vec<[f64; N]>,
    pub outcome: PointOutcome,
    pub steps: u64,
    pub periods: usize,
    /// `d_n` per period since the last extrapolation: largest change of the displacement
    /// waveform from the period before.
    pub period_changes: Vec<f64>,
    /// 1 (period-1), n (subharmonic) or `None`.
    pub period_multiple: Option<u32>,
    /// Forcing periods the peaks are taken over.
    pub window_periods: u32,
    /// Largest Floquet multiplier `(|μ|, re, |im|)` of the periodic orbit (`None` when there
    /// is no periodic orbit or the monodromy could not be integrated).
    pub floquet: Option<(f64, f64, f64)>,
}

/// Time constants 1/σ of the linear transient after which an unsteady point is given up.
const BUDGET_TIME_CONSTANTS: f64 = 40.0;
/// Schur iterations allowed for the extrapolation's multipliers (a k ≤ 6 companion matrix
/// converges in tens when it converges at all).
const SCHUR_MAX_ITERATIONS: usize = 1_000;
/// Largest modulus of a fitted Poincaré multiplier for which an extrapolation is taken: the
/// fitted fixed point must be attracting, so a jump can never land on an unstable orbit.
const MAX_EXTRAPOLATION_MULTIPLIER: f64 = 0.995;
/// Two extrapolations from overlapping windows must agree to this fraction of the jump: true
/// only once the transient is in its linear (asymptotic) regime. Without it a jump taken
/// from a far, nonlinear transient can cross into the other branch's basin of attraction
/// near a fold (seen in the cross-method test before this guard).
const EXTRAPOLATION_CONSISTENCY: f64 = 0.01;
/// The waveform may change by at most this fraction of the response amplitude from one
/// period to the next before an extrapolation is tried (the motion is near a period-1 orbit).
const NEAR_ORBIT: f64 = 0.05;
/// Extrapolations per frequency point.
const MAX_EXTRAPOLATIONS: usize = 8;
/// Longest period (in forcing periods) of a subharmonic that is detected as such.
pub const MAX_PERIOD_MULTIPLE: usize = 8;
/// Forcing periods over which a non-periodic (or still unsteady) motion's maxima are taken.
pub const NON_PERIODIC_WINDOW_PERIODS: usize = 32;
/// A period-n orbit is told from a period-1 one by consecutive periods differing by more
/// than this many steady tolerances (× amplitude) throughout the last n periods.
const NOT_PERIOD_ONE: f64 = 100.0;
/// RK4 steps of the variational equation per fastest linearised natural period along the
/// orbit and per forcing period at least (as the continuation's Floquet step, VALIDATION C7).
const FLOQUET_STEPS_PER_NATURAL_PERIOD: f64 = 20.0;
const FLOQUET_MIN_STEPS_PER_PERIOD: usize = 32;
const FLOQUET_MAX_STEPS: usize = 20_000;

/// Minimal-polynomial extrapolation (Cabay & Jackson 1976; Sidi, *Vector Extrapolation
/// Methods*, ch. 1) of the period map from the k + 2 states `xs` at successive period ends:
/// with `u_i = x_{i+1} − x_i`, find `c` (c_k = 1) minimising `‖Σ c_i u_i‖` (weighted by
/// `1/scale`), then `s = Σ γ_i x_i`, `γ = c / Σ c`. Exact for a linear map with ≤ k
/// multipliers. The roots of `Σ c_i λ^i` estimate the multipliers; `None` unless all lie
/// inside [`MAX_EXTRAPOLATION_MULTIPLIER`] (an attracting fixed point) and `s` is finite.
fn mpe<const N: usize>(xs: &[[f64; N]], scale: &[f64; N]) -> Option<[f64; N]> {
    use nalgebra::{DMatrix, DVector};
    let k = xs.len().checked_sub(2).filter(|k| *k >= 1)?;
    let u = |i: usize, r: usize| (xs[i + 1][r] - xs[i][r]) / scale[r];
    let um = DMatrix::<f64>::from_fn(N, k, |r, c| u(c, r));
    let rhs = DVector::<f64>::from_fn(N, |r, _| -u(k, r));
    let svd = um.svd(true, true);
    let smax = svd.singular_values.iter().cloned().fold(0.0, f64::max);
    if smax.is_nan() || smax <= 0.0 {
        return None;
    }
    let c = svd.solve(&rhs, 1e-10 * smax).ok()?;
    // Multipliers: eigenvalues of the companion matrix of λ^k + c_{k−1} λ^{k−1} + … + c_0.
    let mut comp = DMatrix::<f64>::zeros(k, k);
    for i in 0..k {
        if i + 1 < k {
            comp[(i + 1, i)] = 1.0;
        }
        comp[(i, k - 1)] = -c[i];
    }
    if !c.iter().all(|x| x.is_finite()) {
        return None;
    }
    // A bounded Schur iteration: nalgebra's `complex_eigenvalues()` iterates without limit
    // (max_niter = 0), and on some companion matrices it never converges (a 6-DOF sweep hung
    // there). No convergence means no extrapolation: the period map is integrated instead.
    let radius = nalgebra::linalg::Schur::try_new(comp, f64::EPSILON, SCHUR_MAX_ITERATIONS)?
        .complex_eigenvalues()
        .iter()
        .fold(0.0f64, |m, l| m.max(l.norm()));
    if radius.is_nan() || radius >= MAX_EXTRAPOLATION_MULTIPLIER {
        return None;
    }
    let sum: f64 = c.iter().sum::<f64>() + 1.0;
    let mut s = [0.0; N];
    for (i, x) in xs.iter().take(k + 1).enumerate() {
        let g = if i == k { 1.0 } else { c[i] } / sum;
        for r in 0..N {
            s[r] += g * x[r];
        }
    }
    s.iter().all(|v| v.is_finite()).then_some(s)
}

/// Root of `r` in `[ta, tb]` (`r(ta)`, `r(tb)` of opposite signs) by the Illinois variant of
/// regula falsi. An extremum's value is flat in time (its error is ½ s'' δt²), and the rate
/// is nearly linear over one step, so 4 iterations (root to ~1e-6 of the step, value to
/// ~1e-12 relative) are all the value needs.
fn illinois(r: impl Fn(f64) -> f64, mut ta: f64, mut ra: f64, mut tb: f64, mut rb: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..4 {
        let t = (ta * rb - tb * ra) / (rb - ra);
        if !t.is_finite() {
            break;
        }
        let rt = r(t);
        if rt == 0.0 {
            return t;
        }
        if (rt > 0.0) == (ra > 0.0) {
            ta = t;
            ra = rt;
            if side == -1 {
                rb *= 0.5;
            }
            side = -1;
        } else {
            tb = t;
            rb = rt;
            if side == 1 {
                ra *= 0.5;
            }
            side = 1;
        }
    }
    let t = (ta * rb - tb * ra) / (rb - ra);
    if t.is_finite() {
        t
    } else {
        0.5 * (ta + tb)
    }
}

/// The largest |s| of every signal over one accepted step, located on the dense output: the
/// step end, and every zero of the signal's rate inside the step (an extremum of s). Also
/// the earliest time inside the step at which an element's |stroke| reaches its cut-off.
#[allow(clippy::too_many_arguments)]
fn scan_step<const N: usize, S: BaseExcited<N>>(
    sys: &S,
    dense: &Dense<N>,
    x_start: &[f64; N],
    t_end: f64,
    x_end: &[f64; N],
    a: f64,
    w: f64,
    with_stroke_limit: bool,
    maxima: &mut [f64],
) -> Option<(usize, f64, f64)> {
    let dofs = sys.dofs();
    let t_start = dense.t_old;
    let first_el = dofs;
    let n_el = sys.elements();
    let mut event: Option<(usize, f64, f64)> = None;
    // The base's displacement and velocity at a time (one sin/cos per time, not per signal).
    let base = |t: f64| {
        let (s, c) = (w * t).sin_cos();
        (a * s, a * w * c)
    };
    let vb0 = base(t_start).1;
    let (zb1, vb1) = base(t_end);
    for (j, sig) in sys.signals().iter().enumerate() {
        let v_end = sig.value(x_end, dofs, zb1).abs();
        let (r0, r1) = (sig.rate(x_start, dofs, vb0), sig.rate(x_end, dofs, vb1));
        let mut step_max = (v_end, t_end);
        if (r0 > 0.0) != (r1 > 0.0) && r0 != 0.0 && r1 != 0.0 {
            let rate = |t: f64| sig.rate(&dense.at(t), dofs, base(t).1);
            let tr = illinois(rate, t_start, r0, t_end, r1);
            let v = sig.value(&dense.at(tr), dofs, base(tr).0).abs();
            if v > step_max.0 {
                step_max = (v, tr);
            }
        }
        if step_max.0 > maxima[j] {
            maxima[j] = step_max.0;
        }
        if with_stroke_limit && j >= first_el && j < first_el + n_el {
            let e = j - first_el;
            let cut = sys.stroke_cutoff_m(e);
            if step_max.0 >= cut {
                // Locate the crossing |s| = cut between the step start (inside: the previous
                // step passed) and the extremum (bisection, 40 halvings of the step).
                let g = |t: f64| sig.value(&dense.at(t), dofs, base(t).0).abs() - cut;
                let (mut lo, mut hi) = (t_start, step_max.1);
                if g(lo) >= 0.0 {
                    hi = lo;
                }
                for _ in 0..40 {
                    if hi - lo <= 1e-14 * hi.abs().max(1.0) {
                        break;
                    }
                    let mid = 0.5 * (lo + hi);
                    if g(mid) >= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                let v = sig.value(&dense.at(hi), dofs, base(hi).0).abs();
                if event.is_none_or(|(_, t, _)| hi < t) {
                    event = Some((e, hi, v));
                }
            }
        }
    }
    event
}

/// Largest Floquet multiplier `(|μ|, re, |im|)` of the periodic orbit given by the dense
/// output `segs` over `[t0, t0 + span]` (span = one period of the orbit): the monodromy of
/// the variational equation `δÿ = −M⁻¹K_t(y*(t)) δy − M⁻¹C δẏ` by RK4 from `Φ(0) = I`
/// (the same integrator as the continuation's, [`crate::numerics::monodromy`]), with the
/// tangent stiffness read on the integrated orbit. Steps: ≥ 32 per forcing period and ≥ 20
/// per fastest linearised natural period along the orbit (Gershgorin bound).
fn floquet<const N: usize, S: BaseExcited<N>>(
    sys: &S,
    segs: &[Dense<N>],
    t0: f64,
    span: f64,
    periods: usize,
) -> Option<(f64, f64, f64)> {
    use crate::numerics::monodromy::{critical_multiplier, rk4_dynamic, rk4_fixed};
    let nd = sys.dofs();
    if segs.is_empty() || span <= 0.0 {
        return None;
    }
    let mut blk = vec![0.0; nd * nd];
    let minv_c = sys.minv_c();
    let rate = (0..nd)
        .map(|i| (0..nd).map(|l| minv_c[i * nd + l].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut w2 = 0.0f64;
    for d in segs {
        sys.tangent_minv_k(&d.at(d.t_old + d.h), &mut blk)?;
        for i in 0..nd {
            w2 = w2.max((0..nd).map(|l| blk[i * nd + l].abs()).sum::<f64>());
        }
    }
    let omega_max = w2.sqrt() + rate;
    let wanted = (FLOQUET_STEPS_PER_NATURAL_PERIOD * omega_max * span / TWO_PI).ceil();
    let lo = FLOQUET_MIN_STEPS_PER_PERIOD * periods.max(1);
    let steps = if wanted.is_finite() {
        (wanted as usize).clamp(lo, FLOQUET_MAX_STEPS.max(lo))
    } else {
        FLOQUET_MAX_STEPS.max(lo)
    };
    let h = span / steps as f64;
    let nstage = 2 * steps;
    let mut keff = vec![0.0; nstage * nd * nd];
    let mut seg = 0usize;
    for (m, out) in keff.chunks_exact_mut(nd * nd).enumerate() {
        let t = t0 + m as f64 * 0.5 * h;
        while seg + 1 < segs.len() && t > segs[seg].t_old + segs[seg].h {
            seg += 1;
        }
        sys.tangent_minv_k(&segs[seg].at(t), out)?;
    }
    let phi = match nd {
        1 => rk4_fixed::<1, 2>(&keff, minv_c, h, steps),
        6 => rk4_fixed::<6, 12>(&keff, minv_c, h, steps),
        _ => rk4_dynamic(nd, &keff, minv_c, h, steps),
    };
    critical_multiplier(&phi, 2 * nd)
}

/// Largest change of the displacement waveform between two sampled periods.
fn wave_diff<const N: usize>(p: &[[f64; N]], q: &[[f64; N]], dofs: usize) -> f64 {
    let mut d = 0.0f64;
    for (a, b) in p.iter().zip(q) {
        for i in 0..dofs {
            d = d.max((a[i] - b[i]).abs());
        }
    }
    d
}

/// Runs one frequency point from the relative state `x0` at phase 0 to its steady state.
///
/// Period-1 convergence: successive periods agree (the remaining-error estimate of the module
/// doc). Period-n (2 ≤ n ≤ [`MAX_PERIOD_MULTIPLE`]): the waveform repeats after n periods to
/// the same estimate (contraction measured over n periods) while consecutive periods still
/// differ ([`NOT_PERIOD_ONE`]); reported `subharmonic` with the maxima over the n periods. A
/// point that reaches its budget is `not_converged` when its period-to-period changes are
/// still falling, `non_periodic` when they are not; both report the maxima over the last
/// [`NON_PERIODIC_WINDOW_PERIODS`] periods. Extrema are located on the dense output (zeros
/// of the rate), and the stroke cut-off is checked there, not only at the samples; a
/// crossing is located in time and reported at the cut-off. A periodic orbit gets its
/// Floquet multipliers ([`floquet`]).
///
/// Acceleration (when `opts.extrapolate`): the states at the period ends are iterates of the
/// period map P; every k + 1 periods the fixed point of P is extrapolated from them ([`mpe`])
/// and the integration restarts there — only when the fitted multipliers show an attracting
/// orbit. The extrapolation only chooses a better starting state: convergence is still
/// decided by successive periods of the integration agreeing, with the waveform history
/// cleared after every jump.
pub(crate) fn steady_state<const N: usize, S: BaseExcited<N>>(
    sys: &S,
    a: f64,
    w: f64,
    x0: [f64; N],
    opts: &TimeDomainOptions,
    with_stroke_limit: bool,
) -> Steady<N> {
    use std::collections::VecDeque;
    let dofs = sys.dofs();
    let n_sig = sys.signals().len();
    let n_el = sys.elements();
    let period = TWO_PI / w;
    let ns = opts.samples_per_period.max(8);
    let (sigma, w_ref) = sys.decay_rate_and_omega();
    let rho_floor = (-sigma * period).exp();
    // Envelope window: at least one transient oscillation (2π/ω_ref) and 2 periods.
    let win = ((w / w_ref.max(1e-300)).ceil() as usize + 1).clamp(2, 64);
    let min_periods = opts.min_periods.max(2 * win + 1);
    // Budget: a period-1 transient of the linearised system has decayed by e^-40 after 40
    // time constants 1/σ; a point not steady by then is not approaching a periodic orbit
    // (quasi-periodic or chaotic motion, or a multiplier ≈ 1 at a fold).
    let budget = if sigma > 0.0 {
        ((BUDGET_TIME_CONSTANTS / sigma / period).ceil() as usize).max(min_periods + 1)
    } else {
        opts.max_periods
    };
    let max_periods = opts.max_periods.min(budget);
    let f = |t: f64, x: &[f64; N]| sys.rhs(a, w, t, x);
    let atol = sys.atol(a, w, opts.rtol);
    let mut out = Steady {
        x_end: x0,
        peak_abs: [0.0; N],
        peak_stroke: (0.0, 0),
        signal_peaks: vec![0.0; n_sig],
        samples: Vec::new(),
        outcome: PointOutcome::NotConverged,
        steps: 0,
        periods: 0,
        period_changes: Vec::new(),
        period_multiple: None,
        window_periods: 1,
        floquet: None,
    };
    // Peaks of the signals → the report's peaks (critical element: largest stroke / limit).
    let fill_peaks = |out: &mut Steady<N>, peaks: Vec<f64>| {
        out.peak_abs[..dofs].copy_from_slice(&peaks[..dofs]);
        let mut best = (0.0, 0, -1.0);
        for e in 0..n_el {
            let d = peaks[dofs + e];
            let r = d / sys.stroke_limit_m(e);
            if r > best.2 {
                best = (d, e, r);
            }
        }
        out.peak_stroke = (best.0, best.1);
        out.signal_peaks = peaks;
    };
    let Some(mut rk) = Dopri5::new(&f, 0.0, x0, period / 40.0, opts.rtol, atol) else {
        out.outcome = PointOutcome::StrokeExceeded;
        return out;
    };
    let mut prev: Vec<[f64; N]> = Vec::new();
    let mut cur: Vec<[f64; N]> = Vec::with_capacity(ns);
    let mut diffs: Vec<f64> = Vec::new();
    // Histories since the last extrapolation: sampled waveforms (2·n_max periods), dense
    // segments (n_max periods), per-period signal maxima (the non-periodic window), and the
    // period-n differences D_n.
    let mut waves: VecDeque<Vec<[f64; N]>> = VecDeque::new();
    let mut seg_hist: VecDeque<Vec<Dense<N>>> = VecDeque::new();
    let mut cur_segs: Vec<Dense<N>> = Vec::new();
    let mut pmax_hist: VecDeque<Vec<f64>> = VecDeque::new();
    let mut dn_hist: Vec<Vec<f64>> = vec![Vec::new(); MAX_PERIOD_MULTIPLE + 1];
    let mut en_hist: Vec<Vec<f64>> = vec![Vec::new(); MAX_PERIOD_MULTIPLE + 1];
    let k_ext = sys.extrapolation_order();
    let mut poincare: Vec<[f64; N]> = vec![x0];
    let mut since_reset = 0usize;
    let mut jumps = 0usize;
    let mut steps_before = 0u64;
    let mut finished = false;
    for n in 0..max_periods {
        let t0 = n as f64 * period;
        let t1 = (n + 1) as f64 * period;
        cur.clear();
        cur_segs.clear();
        let mut pmax = vec![0.0f64; n_sig];
        let mut k = 1;
        let sample_t = |k: usize| {
            if k == ns {
                t1
            } else {
                t0 + period * k as f64 / ns as f64
            }
        };
        while k <= ns {
            let x_start = rk.x;
            let dense = match rk.step(&f, t1) {
                Ok(d) => d,
                Err(StepFailure::OutOfDomain) => {
                    out.outcome = PointOutcome::StrokeExceeded;
                    out.steps = steps_before + rk.accepted;
                    out.periods = n;
                    return out;
                }
            };
            if let Some((e, _t, v)) = scan_step(
                sys,
                &dense,
                &x_start,
                rk.t,
                &rk.x,
                a,
                w,
                with_stroke_limit,
                &mut pmax,
            ) {
                out.outcome = PointOutcome::StrokeExceeded;
                out.peak_stroke = (v, e);
                out.steps = steps_before + rk.accepted;
                out.periods = n;
                return out;
            }
            cur_segs.push(dense);
            // Samples inside this step (the step ends exactly on t1, the last sample).
            while k <= ns && sample_t(k) <= rk.t {
                let xs = if k == ns { rk.x } else { dense.at(sample_t(k)) };
                cur.push(xs);
                k += 1;
            }
        }
        out.periods = n + 1;
        if !prev.is_empty() {
            diffs.push(wave_diff(&prev, &cur, dofs));
        }
        std::mem::swap(&mut prev, &mut cur);
        // Histories of this period.
        let mut buf = if waves.len() == 2 * MAX_PERIOD_MULTIPLE {
            waves.pop_front().unwrap_or_default()
        } else {
            Vec::with_capacity(ns)
        };
        buf.clear();
        buf.extend_from_slice(&prev);
        waves.push_back(buf);
        let reuse = if seg_hist.len() == MAX_PERIOD_MULTIPLE {
            seg_hist.pop_front()
        } else {
            None
        };
        seg_hist.push_back(std::mem::replace(&mut cur_segs, reuse.unwrap_or_default()));
        if pmax_hist.len() == NON_PERIODIC_WINDOW_PERIODS {
            pmax_hist.pop_front();
        }
        let rel = prev
            .iter()
            .flat_map(|x| x[..dofs].iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = pmax[..dofs].iter().fold(1e-3 * rel, |m, v| m.max(*v));
        pmax_hist.push_back(pmax);
        let m = diffs.len();
        since_reset += 1;
        let noise = 50.0 * opts.rtol * rel;
        if since_reset >= min_periods && m >= 2 * win {
            let env_now = diffs[m - win..].iter().cloned().fold(0.0, f64::max);
            let env_before = diffs[m - 2 * win..m - win]
                .iter()
                .cloned()
                .fold(0.0, f64::max);
            let rho = if env_before > 0.0 {
                (env_now / env_before).powf(1.0 / win as f64).max(rho_floor)
            } else {
                rho_floor
            };
            let remaining = if rho < 1.0 {
                env_now * rho / (1.0 - rho)
            } else {
                f64::INFINITY
            };
            if env_now <= noise || remaining <= opts.steady_tolerance * scale {
                out.outcome = PointOutcome::Converged;
                out.period_multiple = Some(1);
                out.window_periods = 1;
                let peaks = pmax_hist.back().cloned().unwrap_or_default();
                fill_peaks(&mut out, peaks);
                out.floquet = seg_hist
                    .back()
                    .filter(|_| opts.floquet)
                    .and_then(|segs| floquet(sys, segs, t1 - period, period, 1));
                finished = true;
                break;
            }
        }
        // Period n: D_n = largest change of the waveform over n periods, at every phase of
        // the n-cycle (the last n periods against the n before them).
        let mut found: Option<usize> = None;
        for nn in 2..=MAX_PERIOD_MULTIPLE {
            if waves.len() < nn + 1 {
                break;
            }
            // e_n(k) = change over n periods ending at period k; D_n = max of the last n.
            let l = waves.len();
            let e = wave_diff(&waves[l - 1], &waves[l - 1 - nn], dofs);
            let ring = &mut en_hist[nn];
            if ring.len() > 4 * MAX_PERIOD_MULTIPLE {
                ring.drain(..2 * MAX_PERIOD_MULTIPLE);
            }
            ring.push(e);
            if ring.len() < nn {
                continue;
            }
            let d = ring[ring.len() - nn..].iter().cloned().fold(0.0, f64::max);
            let hist = &mut dn_hist[nn];
            if hist.len() > 4 * MAX_PERIOD_MULTIPLE {
                hist.drain(..2 * MAX_PERIOD_MULTIPLE);
            }
            hist.push(d);
            if found.is_some() || since_reset < min_periods || m < nn {
                continue;
            }
            let scale_n = pmax_hist
                .iter()
                .rev()
                .take(nn)
                .flat_map(|p| p[..dofs].iter())
                .fold(scale, |s, v| s.max(*v));
            let not_period_one = diffs[m - nn..]
                .iter()
                .all(|d1| *d1 > NOT_PERIOD_ONE * opts.steady_tolerance * scale_n);
            if !not_period_one {
                continue;
            }
            let hl = hist.len();
            let rho = if hl > nn && hist[hl - 1 - nn] > 0.0 {
                (d / hist[hl - 1 - nn]).max(rho_floor.powi(nn as i32))
            } else {
                continue;
            };
            let remaining = if rho < 1.0 {
                d * rho / (1.0 - rho)
            } else {
                f64::INFINITY
            };
            if d <= noise || remaining <= opts.steady_tolerance * scale_n {
                found = Some(nn);
            }
        }
        // The estimate over n periods contracts like ρⁿ, so a multiple of the true period
        // passes first: take the smallest divisor p of n whose own D_p is as small (within
        // 10×, or at the noise level) — for a true period-n orbit every D_p, p | n, p < n,
        // is of the order of the amplitude.
        let found = found.map(|nn| {
            let d_n = dn_hist[nn].last().copied().unwrap_or(0.0);
            (2..nn)
                .filter(|p| nn % p == 0)
                .find(|p| dn_hist[*p].last().is_some_and(|d| *d <= 10.0 * d_n + noise))
                .unwrap_or(nn)
        });
        if let Some(nn) = found {
            out.outcome = PointOutcome::Subharmonic;
            out.period_multiple = Some(nn as u32);
            out.window_periods = nn as u32;
            let mut peaks = vec![0.0f64; n_sig];
            for p in pmax_hist.iter().rev().take(nn) {
                for (q, v) in peaks.iter_mut().zip(p) {
                    *q = q.max(*v);
                }
            }
            fill_peaks(&mut out, peaks);
            let segs: Vec<Dense<N>> = seg_hist
                .iter()
                .skip(seg_hist.len() - nn)
                .flat_map(|s| s.iter().copied())
                .collect();
            let span = nn as f64 * period;
            out.floquet = opts
                .floquet
                .then(|| floquet(sys, &segs, t1 - span, span, nn))
                .flatten();
            finished = true;
            break;
        }
        poincare.push(rk.x);
        // No jump that would leave too few periods to confirm the result, and none before
        // the motion itself is already close to a period-1 orbit: the extrapolation may only
        // speed up the approach the dynamics is making, never pick an attractor for it (from
        // rest, the prototype NSM at 4 Hz heads for a 3T subharmonic; a jump taken early
        // would have landed on the coexisting period-1 orbit instead).
        let room = n + 1 + min_periods < max_periods;
        let near_orbit = diffs.last().is_some_and(|d| *d <= NEAR_ORBIT * scale);
        if opts.extrapolate
            && room
            && near_orbit
            && jumps < MAX_EXTRAPOLATIONS
            && poincare.len() >= k_ext + 3
        {
            let len = poincare.len();
            let s1 = mpe(&poincare[len - k_ext - 3..len - 1], &atol);
            let s2 = mpe(&poincare[len - k_ext - 2..], &atol);
            let dist = |a: &[f64; N], b: &[f64; N]| {
                (0..N)
                    .map(|r| ((a[r] - b[r]) / atol[r]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            let jump = match (s1, s2) {
                (Some(s1), Some(s2))
                    if dist(&s1, &s2) <= EXTRAPOLATION_CONSISTENCY * dist(&s2, &rk.x) =>
                {
                    Some(s2)
                }
                _ => None,
            }
            .filter(|s| sys.stroke_exceeded(s).is_none());
            if let Some(rk_new) = jump.and_then(|s| Dopri5::new(&f, rk.t, s, rk.h, opts.rtol, atol))
            {
                steps_before += rk.accepted;
                rk = rk_new;
                poincare = vec![rk.x];
                prev.clear();
                diffs.clear();
                waves.clear();
                seg_hist.clear();
                pmax_hist.clear();
                dn_hist.iter_mut().for_each(Vec::clear);
                en_hist.iter_mut().for_each(Vec::clear);
                since_reset = 0;
                jumps += 1;
            } else {
                // Keep the last k + 2 states for the next attempt.
                poincare.drain(..poincare.len() - (k_ext + 2));
            }
        }
    }
    if !finished {
        // Budget reached: still decaying (the changes fell by half over the last 8 periods
        // against the 8 before) or not periodic at all. Either way the maxima over the
        // window, never one period's numbers.
        let m = diffs.len();
        let decaying = m >= 16 && {
            let recent = diffs[m - 8..].iter().cloned().fold(0.0, f64::max);
            let before = diffs[m - 16..m - 8].iter().cloned().fold(0.0, f64::max);
            recent < 0.5 * before
        };
        out.outcome = if decaying || m < 16 {
            PointOutcome::NotConverged
        } else {
            PointOutcome::NonPeriodic
        };
        let mut peaks = vec![0.0f64; n_sig];
        for p in &pmax_hist {
            for (q, v) in peaks.iter_mut().zip(p) {
                *q = q.max(*v);
            }
        }
        out.window_periods = pmax_hist.len().max(1) as u32;
        fill_peaks(&mut out, peaks);
    }
    out.x_end = rk.x;
    out.samples = prev;
    out.steps = steps_before + rk.accepted;
    out.period_changes = diffs;
    out
}

// ---------------------------------------------------------------------------------------------
// 1 DOF
// ---------------------------------------------------------------------------------------------

/// The 1-DOF isolator in the relative coordinate: state `[y, ẏ]`.
struct One<'a> {
    osc: &'a Oscillator1,
    k0: f64,
    /// Absolute displacement z = y + z_b, relative stroke y.
    signals: [Signal<2>; 2],
    minv_c: [f64; 1],
}

impl<'a> One<'a> {
    fn new(osc: &'a Oscillator1) -> One<'a> {
        One {
            osc,
            k0: osc.element.stiffness_n_per_m(0.0).unwrap_or(0.0),
            signals: [
                Signal {
                    w: [1.0, 0.0],
                    base: 1.0,
                },
                Signal {
                    w: [1.0, 0.0],
                    base: 0.0,
                },
            ],
            minv_c: [osc.damping_n_s_per_m / osc.mass_kg],
        }
    }
}

impl BaseExcited<2> for One<'_> {
    #[inline]
    fn rhs(&self, a: f64, w: f64, t: f64, x: &[f64; 2]) -> Option<[f64; 2]> {
        let o = self.osc;
        let mut f = o.element.force_n(x[0])?;
        if let Some(es) = &o.end_stop {
            f += es.force_and_stiffness(x[0]).0;
        }
        // m ÿ = m A Ω² sin Ωt − c ẏ − F(y)   (model.rs: the force is restoring)
        Some([
            x[1],
            a * w * w * (w * t).sin() - (o.damping_n_s_per_m * x[1] + f) / o.mass_kg,
        ])
    }
    fn stroke_exceeded(&self, x: &[f64; 2]) -> Option<usize> {
        let lim = if self.osc.end_stop.is_some() {
            // With end stops the contact spring acts; only the mechanism's own domain limits.
            self.osc.element.domain_limit_m()
        } else {
            self.osc.stroke_limit_m
        };
        (x[0].abs() >= lim).then_some(0)
    }
    fn base_unit(&self) -> [f64; 2] {
        [1.0, 0.0]
    }
    fn decay_rate_and_omega(&self) -> (f64, f64) {
        let o = self.osc;
        (
            o.damping_n_s_per_m / (2.0 * o.mass_kg),
            (self.k0.max(0.0) / o.mass_kg).sqrt(),
        )
    }
    fn atol(&self, a: f64, w: f64, rtol: f64) -> [f64; 2] {
        [rtol * a, rtol * a * w]
    }
    fn dofs(&self) -> usize {
        1
    }
    fn extrapolation_order(&self) -> usize {
        2 // the 2×2 period map: exact for its two multipliers
    }
    fn signals(&self) -> &[Signal<2>] {
        &self.signals
    }
    fn elements(&self) -> usize {
        1
    }
    fn stroke_cutoff_m(&self, _e: usize) -> f64 {
        if self.osc.end_stop.is_some() {
            self.osc.element.domain_limit_m()
        } else {
            self.osc.stroke_limit_m
        }
    }
    fn stroke_limit_m(&self, _e: usize) -> f64 {
        self.osc.stroke_limit_m
    }
    fn tangent_minv_k(&self, x: &[f64; 2], out: &mut [f64]) -> Option<()> {
        let o = self.osc;
        let mut k = o.element.stiffness_n_per_m(x[0])?;
        if let Some(es) = &o.end_stop {
            k += es.force_and_stiffness(x[0]).1;
        }
        out[0] = k / o.mass_kg;
        Some(())
    }
    fn minv_c(&self) -> &[f64] {
        &self.minv_c
    }
}

impl Swept<2> for One<'_> {
    type Point = CurvePoint;

    fn static_point(&self, frequency_hz: f64, a: f64) -> CurvePoint {
        // 0 Hz: the payload follows the static base exactly (T = 1, no relative motion).
        CurvePoint {
            frequency_hz,
            response_amplitude_m: Some(a),
            transmissibility: Some(1.0),
            relative_stroke_m: Some(0.0),
            stable: Some(true),
            floquet_multiplier_max: None,
            floquet_multiplier_critical: None,
            period_multiple: Some(1),
            window_periods: Some(1),
            outcome: PointOutcome::Converged,
        }
    }

    fn linear_start(&self, a: f64, w: f64) -> [f64; 2] {
        linear_start_1dof(self.osc, self.k0, a, w)
    }

    fn point(
        &self,
        frequency_hz: f64,
        a: f64,
        s: &Steady<2>,
        _opts: &TimeDomainOptions,
    ) -> CurvePoint {
        if s.outcome == PointOutcome::StrokeExceeded {
            return CurvePoint {
                frequency_hz,
                response_amplitude_m: None,
                transmissibility: None,
                relative_stroke_m: Some(s.peak_stroke.0),
                stable: None,
                floquet_multiplier_max: None,
                floquet_multiplier_critical: None,
                period_multiple: None,
                window_periods: None,
                outcome: s.outcome,
            };
        }
        CurvePoint {
            frequency_hz,
            response_amplitude_m: Some(s.peak_abs[0]),
            transmissibility: Some(s.peak_abs[0] / a),
            relative_stroke_m: Some(s.peak_stroke.0),
            stable: s.floquet.map(|m| m.0 < 1.0),
            floquet_multiplier_max: s.floquet.map(|m| m.0),
            floquet_multiplier_critical: s.floquet.map(|m| [m.1, m.2]),
            period_multiple: s.period_multiple,
            window_periods: Some(s.window_periods),
            outcome: s.outcome,
        }
    }
}

/// Linearised (k(0)) steady state at phase 0 in the relative coordinate: `y = Im(Y e^{iΩt})`,
/// `Y = m A Ω² / (k0 − mΩ² + i c Ω)`. The starting guess of a sweep's first point.
fn linear_start_1dof(osc: &Oscillator1, k0: f64, a: f64, w: f64) -> [f64; 2] {
    let m = osc.mass_kg;
    let y =
        Complex::new(m * a * w * w, 0.0) / Complex::new(k0 - m * w * w, osc.damping_n_s_per_m * w);
    if y.re.is_finite() && y.im.is_finite() && y.im.abs() < 0.9 * osc.stroke_limit_m {
        [y.im, w * y.re]
    } else {
        [0.0, 0.0]
    }
}

/// Moves a relative state at phase 0 from frequency `w_old` to `w_new`: the absolute motion
/// `z(0) = y(0)` is kept and the absolute velocity scales with the frequency (the periodic
/// orbit changes slowly *in phase*), so the new point starts close to its own orbit.
fn carry_over<const N: usize>(
    x: &[f64; N],
    dofs: usize,
    base: &[f64; N],
    a: f64,
    w_old: f64,
    w_new: f64,
) -> [f64; N] {
    let mut out = *x;
    for i in 0..dofs {
        let v_abs = x[dofs + i] + base[i] * a * w_old;
        out[dofs + i] = v_abs * (w_new / w_old) - base[i] * a * w_new;
    }
    out
}

/// Order in which a sweep visits the grid.
fn visit_order(frequencies_hz: &[f64], dir: SweepDirection) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..frequencies_hz.len()).collect();
    idx.sort_by(|&i, &j| frequencies_hz[i].total_cmp(&frequencies_hz[j]));
    if dir == SweepDirection::Down {
        idx.reverse();
    }
    idx
}

/// What a sweep adds to [`BaseExcited`]: its first guess and how a steady state becomes the
/// model's report point.
pub(crate) trait Swept<const N: usize>: BaseExcited<N> {
    type Point;
    /// The point at 0 Hz, where the payload follows the static base.
    fn static_point(&self, frequency_hz: f64, a: f64) -> Self::Point;
    /// Relative state at phase 0 that starts a sweep (the linearised steady state, or rest).
    fn linear_start(&self, a: f64, w: f64) -> [f64; N];
    /// The report point of a steady state (or of its stroke exceedance).
    fn point(
        &self,
        frequency_hz: f64,
        a: f64,
        s: &Steady<N>,
        opts: &TimeDomainOptions,
    ) -> Self::Point;
}

/// Largest step in ln f between the states a sweep carries over (sub-steps between the
/// user's grid points): 5 %, so the phase-matched carry-over starts each solve close to its
/// own orbit whatever the grid.
pub const MAX_SUBSTEP_LN_F: f64 = 0.05;
/// Smallest sub-step in ln f (0.1 %): where the response still changes by more than
/// [`MAX_SUBSTEP_CHANGE`] over it, the branch ends there (a fold) and the sweep jumps.
pub const MIN_SUBSTEP_LN_F: f64 = 1e-3;
/// Largest relative change of the response (the vector of peak displacements, rotations
/// through the mounts' lever arm, in units of the base amplitude) accepted per sub-step.
pub const MAX_SUBSTEP_CHANGE: f64 = 0.15;
/// Solves per grid interval at most (accepted and rejected sub-steps); past it the sweep goes
/// straight to the grid point.
const MAX_SUBSTEP_SOLVES: usize = 32;

/// Size of a response for the sub-step control: `‖peak_i / scale_i‖₂` over the displacement
/// DOFs, `scale` the base amplitude (rotations: per lever arm, as in the tolerances).
fn response_size<const N: usize, S: BaseExcited<N>>(sys: &S, a: f64, s: &Steady<N>) -> f64 {
    let sc = sys.atol(a, 1.0, 1.0);
    (0..sys.dofs())
        .map(|i| (s.peak_abs[i] / sc[i].max(1e-300)).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Steps from the period-1 steady state `x` at `w_from` to the grid frequency `w_to`
/// through sub-steps of at most [`MAX_SUBSTEP_LN_F`] in ln f, halving a sub-step whose
/// response differs from the previous one by more than [`MAX_SUBSTEP_CHANGE`] (or which is
/// not a period-1 steady state) down to [`MIN_SUBSTEP_LN_F`]. So the branch the sweep
/// follows is decided by the dynamics, not by the user's grid: a steep flank is accepted when
/// the secant of the last accepted step predicts it (to the same 15 %), a fold is approached
/// to 0.1 % before the sweep leaves its branch.
/// Returns the steady state at `w_to`, or the sub-step's `stroke_exceeded` when the branch
/// ran out of stroke on the way.
#[allow(clippy::too_many_arguments)]
fn substepped<const N: usize, S: Swept<N>>(
    sys: &S,
    a: f64,
    x: [f64; N],
    w_from: f64,
    size_from: f64,
    slope_from: Option<f64>,
    w_to: f64,
    opts: &TimeDomainOptions,
) -> (Steady<N>, Option<f64>) {
    let base = sys.base_unit();
    let dofs = sys.dofs();
    // Intermediate sub-steps only carry the state: a 10× looser steady tolerance, no Floquet
    // step, and a budget of a quarter of the grid point's (they are never reported).
    let (sigma, _) = sys.decay_rate_and_omega();
    let trial = TimeDomainOptions {
        steady_tolerance: 10.0 * opts.steady_tolerance,
        floquet: false,
        max_periods: if sigma > 0.0 {
            let period = TWO_PI / w_from.min(w_to);
            (((BUDGET_TIME_CONSTANTS / 4.0) / sigma / period).ceil() as usize)
                .clamp(opts.min_periods + 1, opts.max_periods)
        } else {
            opts.max_periods
        },
        ..opts.clone()
    };
    let (mut x, mut lw, mut size, mut slope) = (x, w_from.ln(), size_from, slope_from);
    let lt = w_to.ln();
    let dir = if lt >= lw { 1.0 } else { -1.0 };
    let mut h = (lt - lw).abs().min(MAX_SUBSTEP_LN_F);
    let mut solves = 0usize;
    loop {
        let remaining = (lt - lw).abs();
        let last = h >= remaining * (1.0 - 1e-12) || solves >= MAX_SUBSTEP_SOLVES;
        let w_try = if last { w_to } else { (lw + dir * h).exp() };
        let s = steady_state(
            sys,
            a,
            w_try,
            carry_over(&x, dofs, &base, a, lw.exp(), w_try),
            if last { opts } else { &trial },
            true,
        );
        solves += 1;
        let size_new = response_size(sys, a, &s);
        // Smooth: the response changed little, or as the secant of the last accepted step
        // predicts (a steep flank of the same branch); a branch switch fails both.
        let dl = w_try.ln() - lw;
        let plain = (size_new - size).abs() / size_new.max(size).max(1e-300);
        let predicted = slope.map_or(f64::INFINITY, |k| {
            let p = size + k * dl;
            (size_new - p).abs() / size_new.max(p.abs()).max(1e-300)
        });
        // A motion that is not period-1 (subharmonic, non-periodic, still decaying) is judged
        // by its maxima the same way: it is no reason to refine when it continues smoothly.
        let smooth =
            s.outcome != PointOutcome::StrokeExceeded && plain.min(predicted) <= MAX_SUBSTEP_CHANGE;
        if smooth || h <= MIN_SUBSTEP_LN_F * (1.0 + 1e-9) || solves >= MAX_SUBSTEP_SOLVES {
            let slope_new = (smooth && dl != 0.0).then(|| (size_new - size) / dl);
            if last {
                return (s, slope_new);
            }
            if s.outcome == PointOutcome::StrokeExceeded {
                // The branch ran out of stroke on the way to the grid point: the point is
                // reported `stroke_exceeded` (the sweep's motion reached the limit), and the
                // next one restarts from rest, as after any stroke exceedance.
                return (s, None);
            }
            x = s.x_end;
            lw = w_try.ln();
            size = size_new;
            slope = slope_new;
            if smooth {
                h = (2.0 * h).min(MAX_SUBSTEP_LN_F);
            }
            h = h.min((lt - lw).abs());
        } else {
            h = (0.5 * h).max(MIN_SUBSTEP_LN_F);
        }
    }
}

/// One sweep of any base-excited model over the grid in direction `dir`: each point starts
/// from the previous steady state (phase-matched, [`carry_over`]), reached through adaptive
/// sub-steps ([`substepped`]) when that was a period-1 steady state; after a stroke
/// exceedance the next point restarts from rest relative to the deck. Points come back in
/// the grid's order whatever the direction. Checks `ctl` between points; `on_point` after
/// each.
fn sweep<const N: usize, S: Swept<N>>(
    sys: &S,
    a: f64,
    frequencies_hz: &[f64],
    dir: SweepDirection,
    opts: &TimeDomainOptions,
    ctl: &dyn Control,
    on_point: &(dyn Fn() + Sync),
) -> Result<Vec<S::Point>, AnalysisError> {
    let base = sys.base_unit();
    let mut pts: Vec<Option<S::Point>> = frequencies_hz.iter().map(|_| None).collect();
    // State at phase 0, its frequency, its size when it is a period-1 steady state, and the
    // size's slope in ln f over the last accepted sub-step (the predictor).
    let mut state: Option<([f64; N], f64, Option<f64>)> = None;
    let mut slope: Option<f64> = None;
    for i in visit_order(frequencies_hz, dir) {
        if ctl.is_cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        let f_hz = frequencies_hz[i];
        let w = TWO_PI * f_hz;
        if w.is_nan() || w <= 0.0 {
            pts[i] = Some(sys.static_point(f_hz, a));
            on_point();
            continue;
        }
        let s = match state {
            // A grid already finer than twice the smallest sub-step decides nothing a
            // sub-step could refine: straight to the point.
            Some((x, w_old, Some(size)))
                if w_old != w
                    && opts.substeps
                    && (w / w_old).ln().abs() > 2.0 * MIN_SUBSTEP_LN_F =>
            {
                let (s, k) = substepped(sys, a, x, w_old, size, slope, w, opts);
                slope = k;
                s
            }
            Some((x, w_old, _)) => steady_state(
                sys,
                a,
                w,
                carry_over(&x, sys.dofs(), &base, a, w_old, w),
                opts,
                true,
            ),
            None => steady_state(sys, a, w, sys.linear_start(a, w), opts, true),
        };
        if s.outcome != PointOutcome::Converged {
            slope = None;
        }
        state = Some(if s.outcome == PointOutcome::StrokeExceeded {
            ([0.0; N], w, None) // restart from rest (relative to the deck)
        } else {
            let size = (s.outcome == PointOutcome::Converged).then(|| response_size(sys, a, &s));
            (s.x_end, w, size)
        });
        pts[i] = Some(sys.point(f_hz, a, &s, opts));
        on_point();
    }
    Ok(pts
        .into_iter()
        .map(|p| p.expect("every grid point visited"))
        .collect())
}

/// Frequency sweep of the 1-DOF isolator at base amplitude `base_amplitude_m` (thesis
/// §4.2.3.1). Points are returned in ascending frequency order whatever the direction. A
/// point whose relative motion reaches the stroke limit is `stroke_exceeded` (no
/// transmissibility) and the next point restarts from rest relative to the deck. Checks
/// `ctl` between points; progress is reported by the caller (see [`sweep_1dof_with`]).
pub fn sweep_1dof(
    osc: &Oscillator1,
    base_amplitude_m: f64,
    frequencies_hz: &[f64],
    dir: SweepDirection,
    opts: &TimeDomainOptions,
    ctl: &dyn Control,
) -> Result<Vec<CurvePoint>, AnalysisError> {
    sweep_1dof_with(
        osc,
        base_amplitude_m,
        frequencies_hz,
        dir,
        opts,
        ctl,
        &|| {},
    )
}

/// [`sweep_1dof`] with a callback after every point (progress accounting across curves).
pub fn sweep_1dof_with(
    osc: &Oscillator1,
    base_amplitude_m: f64,
    frequencies_hz: &[f64],
    dir: SweepDirection,
    opts: &TimeDomainOptions,
    ctl: &dyn Control,
    on_point: &(dyn Fn() + Sync),
) -> Result<Vec<CurvePoint>, AnalysisError> {
    let sys = One::new(osc);
    sweep(
        &sys,
        base_amplitude_m,
        frequencies_hz,
        dir,
        opts,
        ctl,
        on_point,
    )
}

/// One periodic response of the 1-DOF isolator (for time-series plots, energy checks and
/// diagnostics).
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicResponse1 {
    pub outcome: PointOutcome,
    /// Period of the forcing [s].
    pub period_s: f64,
    /// Relative displacement y = z − z_b and velocity ẏ at phases k/n of the last period,
    /// k = 1..=n (the last sample is the period's end).
    pub relative_displacement_m: Vec<f64>,
    pub relative_velocity_m_per_s: Vec<f64>,
    /// Peak |z| of the absolute motion over the reporting window (`window_periods`) [m],
    /// extrema located on the dense output.
    pub response_amplitude_m: f64,
    /// Peak |y| over the same window [m] (at a stroke exceedance: the located crossing).
    pub relative_stroke_m: f64,
    /// State (y, ẏ) at the end of the last period (phase 0).
    pub final_state: [f64; 2],
    /// Periods simulated and Runge–Kutta steps accepted.
    pub periods: usize,
    pub steps: u64,
    /// Largest change of the waveform from one period to the next, per period [m].
    pub period_changes_m: Vec<f64>,
    /// 1 (period-1), n (a 1/n subharmonic) or `None` (no periodic orbit found).
    pub period_multiple: Option<u32>,
    /// Forcing periods over which `response_amplitude_m` and `relative_stroke_m` are maxima.
    pub window_periods: u32,
    /// Largest Floquet multiplier modulus of the periodic orbit (`None` without one).
    pub floquet_multiplier_max: Option<f64>,
    /// That multiplier as `[re, |im|]` (how it leaves the unit circle: +1, −1 or a complex pair).
    pub floquet_multiplier_critical: Option<[f64; 2]>,
}

/// Runs one frequency point of the 1-DOF isolator from the relative state `start` at phase 0
/// (`None`: the linearised steady state) to its steady state.
pub fn periodic_response_1dof(
    osc: &Oscillator1,
    base_amplitude_m: f64,
    frequency_hz: f64,
    start: Option<[f64; 2]>,
    opts: &TimeDomainOptions,
) -> PeriodicResponse1 {
    let sys = One::new(osc);
    let w = TWO_PI * frequency_hz;
    let x0 = start.unwrap_or_else(|| linear_start_1dof(osc, sys.k0, base_amplitude_m, w));
    let s = steady_state(&sys, base_amplitude_m, w, x0, opts, true);
    PeriodicResponse1 {
        outcome: s.outcome,
        period_s: TWO_PI / w,
        relative_displacement_m: s.samples.iter().map(|x| x[0]).collect(),
        relative_velocity_m_per_s: s.samples.iter().map(|x| x[1]).collect(),
        response_amplitude_m: s.peak_abs[0],
        relative_stroke_m: s.peak_stroke.0,
        final_state: s.x_end,
        periods: s.periods,
        steps: s.steps,
        period_changes_m: s.period_changes,
        period_multiple: s.period_multiple,
        window_periods: s.window_periods,
        floquet_multiplier_max: s.floquet.map(|m| m.0),
        floquet_multiplier_critical: s.floquet.map(|m| [m.1, m.2]),
    }
}

/// A 1-DOF oscillator from any restoring law, damping from a ratio at its k(0):
/// `c = 2ζ√(m k(0))` (thesis eq. 79 with ζ = 0.03 by default).
pub fn oscillator_with_damping_ratio(
    mass_kg: f64,
    element: Arc<dyn Restoring>,
    damping_ratio: f64,
    stroke_limit_m: f64,
) -> Oscillator1 {
    let k0 = element.stiffness_n_per_m(0.0).unwrap_or(0.0).max(0.0);
    Oscillator1 {
        mass_kg,
        damping_n_s_per_m: 2.0 * damping_ratio * (mass_kg * k0).sqrt(),
        element,
        stroke_limit_m,
        end_stop: None,
    }
}

// ---------------------------------------------------------------------------------------------
// 6 DOF
// ---------------------------------------------------------------------------------------------

/// The cabin in relative coordinates `y = q − q_b`: state `[y (6), ẏ (6)]`,
/// `M ÿ + C ẏ + K_lin y + Σ_e t_e F_e(t_eᵀ y) = A Ω² M e_j sin Ωt` (base rotations disregarded,
/// thesis §4.3.5), precomputed as `ÿ = A Ω² e_j sin Ωt − M⁻¹(C ẏ + K_lin y) − Σ (M⁻¹ t_e) F_e`.
struct Six<'a> {
    cabin: &'a Cabin6,
    base_dof: usize,
    minv_k: Mat6,
    minv_c: Mat6,
    minv_t: Vec<Vec6>,
    sigma: f64,
    omega_ref: f64,
    rot_scale_m: f64,
    /// Absolute DOFs, element strokes, named points' absolute translations (x, y, z each).
    signals: Vec<Signal<12>>,
    minv_c_rows: [f64; 36],
}

impl<'a> Six<'a> {
    fn new(cabin: &'a Cabin6, base_dof: usize) -> Option<Six<'a>> {
        let minv = cabin.mass.try_inverse()?;
        let minv_t = cabin
            .vertical_elements
            .iter()
            .map(|e| minv * e.t_z)
            .collect();
        // Slowest decay of the linearised (k(0)) damped system: σ = min −Re λ of the state
        // matrix [[0, I], [−M⁻¹K0, −M⁻¹C]]; lowest natural frequency from K0 φ = ω² M φ.
        let k0 = cabin.stiffness_at_zero();
        let mut a = nalgebra::SMatrix::<f64, 12, 12>::zeros();
        a.fixed_view_mut::<6, 6>(0, 6).copy_from(&Mat6::identity());
        a.fixed_view_mut::<6, 6>(6, 0).copy_from(&(-(minv * k0)));
        a.fixed_view_mut::<6, 6>(6, 6)
            .copy_from(&(-(minv * cabin.damping)));
        let sigma = a
            .complex_eigenvalues()
            .iter()
            .fold(f64::INFINITY, |m, l| m.min(-l.re))
            .max(0.0);
        let omega_ref = crate::modal::solve(&cabin.mass, &k0)
            .map(|s| s.eigenvalues[0].max(0.0).sqrt())
            .unwrap_or(0.0);
        // Rotations are compared with translations through the largest lever arm of the mounts.
        let rot_scale_m = cabin
            .vertical_elements
            .iter()
            .map(|e| (e.t_z[3] * e.t_z[3] + e.t_z[4] * e.t_z[4]).sqrt())
            .fold(0.1f64, f64::max);
        let mut signals = Vec::new();
        for d in 0..6 {
            let mut w = [0.0; 12];
            w[d] = 1.0;
            signals.push(Signal {
                w,
                base: if d == base_dof { 1.0 } else { 0.0 },
            });
        }
        for e in &cabin.vertical_elements {
            let mut w = [0.0; 12];
            w[..6].copy_from_slice(e.t_z.as_slice());
            signals.push(Signal { w, base: 0.0 });
        }
        for (_, tp) in &cabin.points {
            for ax in 0..3 {
                let mut w = [0.0; 12];
                for (i, wi) in w.iter_mut().enumerate().take(6) {
                    *wi = tp[(ax, i)];
                }
                signals.push(Signal {
                    w,
                    base: tp[(ax, base_dof)],
                });
            }
        }
        let minv_c = minv * cabin.damping;
        let minv_c_rows = std::array::from_fn(|k| minv_c[(k / 6, k % 6)]);
        Some(Six {
            cabin,
            base_dof,
            minv_k: minv * cabin.linear_stiffness,
            minv_c,
            signals,
            minv_c_rows,
            minv_t,
            sigma: if sigma.is_finite() { sigma } else { 0.0 },
            omega_ref,
            rot_scale_m,
        })
    }

    fn deflection(&self, e: usize, x: &[f64; 12]) -> f64 {
        let t = &self.cabin.vertical_elements[e].t_z;
        (0..6).map(|i| t[i] * x[i]).sum()
    }
}

impl BaseExcited<12> for Six<'_> {
    #[inline]
    fn rhs(&self, a: f64, w: f64, t: f64, x: &[f64; 12]) -> Option<[f64; 12]> {
        let y = Vec6::from_column_slice(&x[..6]);
        let v = Vec6::from_column_slice(&x[6..]);
        let mut acc = -(self.minv_k * y + self.minv_c * v);
        acc[self.base_dof] += a * w * w * (w * t).sin();
        for (e, el) in self.cabin.vertical_elements.iter().enumerate() {
            let d = el.t_z.dot(&y);
            let mut f = el.element.force_n(d)?;
            if let Some(es) = &el.end_stop {
                f += es.force_and_stiffness(d).0;
            }
            acc -= self.minv_t[e] * f;
        }
        let mut out = [0.0; 12];
        out[..6].copy_from_slice(&x[6..]);
        out[6..].copy_from_slice(acc.as_slice());
        Some(out)
    }
    fn stroke_exceeded(&self, x: &[f64; 12]) -> Option<usize> {
        self.cabin
            .vertical_elements
            .iter()
            .enumerate()
            .find_map(|(e, el)| {
                let lim = if el.end_stop.is_some() {
                    el.element.domain_limit_m()
                } else {
                    el.stroke_limit_m
                };
                (self.deflection(e, x).abs() >= lim).then_some(e)
            })
    }
    fn base_unit(&self) -> [f64; 12] {
        let mut b = [0.0; 12];
        b[self.base_dof] = 1.0;
        b
    }
    fn decay_rate_and_omega(&self) -> (f64, f64) {
        (self.sigma, self.omega_ref)
    }
    fn atol(&self, a: f64, w: f64, rtol: f64) -> [f64; 12] {
        let mut t = [0.0; 12];
        for i in 0..6 {
            let s = if i < 3 { a } else { a / self.rot_scale_m };
            t[i] = rtol * s;
            t[6 + i] = rtol * s * w;
        }
        t
    }
    fn dofs(&self) -> usize {
        6
    }
    fn extrapolation_order(&self) -> usize {
        // The slowest three mode pairs; faster modes have decayed by the time it matters.
        6
    }
    fn signals(&self) -> &[Signal<12>] {
        &self.signals
    }
    fn elements(&self) -> usize {
        self.cabin.vertical_elements.len()
    }
    fn stroke_cutoff_m(&self, e: usize) -> f64 {
        let el = &self.cabin.vertical_elements[e];
        if el.end_stop.is_some() {
            el.element.domain_limit_m()
        } else {
            el.stroke_limit_m
        }
    }
    fn stroke_limit_m(&self, e: usize) -> f64 {
        self.cabin.vertical_elements[e].stroke_limit_m
    }
    fn tangent_minv_k(&self, x: &[f64; 12], out: &mut [f64]) -> Option<()> {
        // M⁻¹(K_lin + Σ t_e t_eᵀ k_e(t_e·y)).
        for (k, o) in out.iter_mut().enumerate().take(36) {
            *o = self.minv_k[(k / 6, k % 6)];
        }
        for (e, el) in self.cabin.vertical_elements.iter().enumerate() {
            let d = self.deflection(e, x);
            let mut k = el.element.stiffness_n_per_m(d)?;
            if let Some(es) = &el.end_stop {
                k += es.force_and_stiffness(d).1;
            }
            let mt = &self.minv_t[e];
            for i in 0..6 {
                let wi = mt[i] * k;
                if wi != 0.0 {
                    for l in 0..6 {
                        out[i * 6 + l] += wi * el.t_z[l];
                    }
                }
            }
        }
        Some(())
    }
    fn minv_c(&self) -> &[f64] {
        &self.minv_c_rows
    }
}

/// Slowest decay rate σ = min(−Re λ) [1/s] of the cabin's transients, linearised about the
/// loaded position (k(0)); 0 when some mode is undamped (or the mass matrix is singular).
pub fn slowest_decay_rate_per_s(cabin: &Cabin6) -> f64 {
    Six::new(cabin, 2).map_or(0.0, |s| {
        if s.sigma > 1e-9 * s.omega_ref {
            s.sigma
        } else {
            0.0
        }
    })
}

/// Frequency sweep of the cabin with NSM mounts, base motion `A sin Ωt` in `base_dof`
/// (0 surge, 1 sway, 2 heave; thesis §4.3.5). Points in ascending frequency order; a point
/// where any mount's relative vertical deflection reaches its stroke limit is
/// `stroke_exceeded` with that mount named, and the next point restarts from rest.
pub fn sweep_6dof(
    cabin: &Cabin6,
    base_dof: usize,
    base_amplitude_m: f64,
    frequencies_hz: &[f64],
    dir: SweepDirection,
    opts: &TimeDomainOptions,
    ctl: &dyn Control,
) -> Result<Vec<CurvePoint6>, AnalysisError> {
    sweep_6dof_with(
        cabin,
        base_dof,
        base_amplitude_m,
        frequencies_hz,
        dir,
        opts,
        ctl,
        &|| {},
    )
}

/// [`sweep_6dof`] with a callback after every point.
#[allow(clippy::too_many_arguments)]
pub fn sweep_6dof_with(
    cabin: &Cabin6,
    base_dof: usize,
    base_amplitude_m: f64,
    frequencies_hz: &[f64],
    dir: SweepDirection,
    opts: &TimeDomainOptions,
    ctl: &dyn Control,
    on_point: &(dyn Fn() + Sync),
) -> Result<Vec<CurvePoint6>, AnalysisError> {
    assert!(
        base_dof < 3,
        "base excitation is a translation: 0 surge, 1 sway, 2 heave"
    );
    let Some(sys) = Six::new(cabin, base_dof) else {
        // A singular mass matrix cannot come from a validated cabin; report every point as
        // not converged rather than panic.
        return Ok(frequencies_hz
            .iter()
            .map(|&f| CurvePoint6 {
                frequency_hz: f,
                response_amplitude: None,
                transmissibility: None,
                point_amplitude_m: None,
                max_relative_stroke_m: None,
                critical_mount: None,
                stable: None,
                floquet_multiplier_max: None,
                floquet_multiplier_critical: None,
                period_multiple: None,
                window_periods: None,
                outcome: PointOutcome::NotConverged,
            })
            .collect());
    };
    sweep(
        &sys,
        base_amplitude_m,
        frequencies_hz,
        dir,
        opts,
        ctl,
        on_point,
    )
}

impl Swept<12> for Six<'_> {
    type Point = CurvePoint6;

    fn static_point(&self, frequency_hz: f64, a: f64) -> CurvePoint6 {
        let d = self.base_dof;
        let mut r = [0.0; 6];
        r[d] = a;
        let mut t = [0.0; 6];
        t[d] = 1.0;
        CurvePoint6 {
            frequency_hz,
            response_amplitude: Some(r),
            transmissibility: Some(t),
            point_amplitude_m: Some(
                self.cabin
                    .points
                    .iter()
                    .map(|(_, tp)| std::array::from_fn(|ax| (tp[(ax, d)] * a).abs()))
                    .collect(),
            ),
            max_relative_stroke_m: Some(0.0),
            critical_mount: None,
            stable: Some(true),
            floquet_multiplier_max: None,
            floquet_multiplier_critical: None,
            period_multiple: Some(1),
            window_periods: Some(1),
            outcome: PointOutcome::Converged,
        }
    }

    fn linear_start(&self, a: f64, w: f64) -> [f64; 12] {
        linear_start_6dof(self.cabin, self.base_dof, a, w).unwrap_or([0.0; 12])
    }

    fn point(
        &self,
        frequency_hz: f64,
        a: f64,
        s: &Steady<12>,
        _opts: &TimeDomainOptions,
    ) -> CurvePoint6 {
        let critical_mount = self
            .cabin
            .vertical_elements
            .get(s.peak_stroke.1)
            .map(|el| el.mount_name.clone());
        if s.outcome == PointOutcome::StrokeExceeded {
            return CurvePoint6 {
                frequency_hz,
                response_amplitude: None,
                transmissibility: None,
                point_amplitude_m: None,
                max_relative_stroke_m: Some(s.peak_stroke.0),
                critical_mount,
                stable: None,
                floquet_multiplier_max: None,
                floquet_multiplier_critical: None,
                period_multiple: None,
                window_periods: None,
                outcome: s.outcome,
            };
        }
        let r: [f64; 6] = std::array::from_fn(|d| s.peak_abs[d]);
        // Named points: extrema of T_p q located on the dense output (absolute motion).
        let first = 6 + self.cabin.vertical_elements.len();
        let point_amp = (0..self.cabin.points.len())
            .map(|k| std::array::from_fn(|ax| s.signal_peaks[first + 3 * k + ax]))
            .collect();
        CurvePoint6 {
            frequency_hz,
            response_amplitude: Some(r),
            transmissibility: Some(r.map(|v| v / a)),
            point_amplitude_m: Some(point_amp),
            max_relative_stroke_m: Some(s.peak_stroke.0),
            critical_mount,
            stable: s.floquet.map(|m| m.0 < 1.0),
            floquet_multiplier_max: s.floquet.map(|m| m.0),
            floquet_multiplier_critical: s.floquet.map(|m| [m.1, m.2]),
            period_multiple: s.period_multiple,
            window_periods: Some(s.window_periods),
            outcome: s.outcome,
        }
    }
}

/// Linearised (k(0)) steady state of the cabin at phase 0: `Y = (K0 − Ω²M + iΩC)⁻¹ A Ω² M e_j`,
/// `y = Im(Y e^{iΩt})`.
fn linear_start_6dof(cabin: &Cabin6, base_dof: usize, a: f64, w: f64) -> Option<[f64; 12]> {
    type C6 = nalgebra::SMatrix<Complex<f64>, 6, 6>;
    let k0 = cabin.stiffness_at_zero();
    let dyn_k = C6::from_fn(|i, j| {
        Complex::new(
            k0[(i, j)] - w * w * cabin.mass[(i, j)],
            w * cabin.damping[(i, j)],
        )
    });
    let rhs = nalgebra::SVector::<Complex<f64>, 6>::from_fn(|i, _| {
        Complex::new(a * w * w * cabin.mass[(i, base_dof)], 0.0)
    });
    let y = dyn_k.lu().solve(&rhs)?;
    let mut x = [0.0; 12];
    for i in 0..6 {
        x[i] = y[i].im;
        x[6 + i] = w * y[i].re;
    }
    // Start from rest instead when the linear guess would already be past a stroke limit.
    let ok = cabin.vertical_elements.iter().all(|e| {
        let d: f64 = (0..6).map(|i| e.t_z[i] * x[i]).sum();
        d.abs() < 0.9 * e.stroke_limit_m && x.iter().all(|v| v.is_finite())
    });
    ok.then_some(x)
}
