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
//! never taken below the linear system's mean contraction. A point converges when that
//! estimated remaining error is below `steady_tolerance` × the response amplitude; otherwise
//! it is reported `not_converged` with the last period's numbers.
//!
//! Sweeps continue from the previous point's steady state (phase-matched: the absolute motion
//! at phase 0 is kept, velocities scale with the frequency), so a hardening isolator follows
//! its upper branch on an up-sweep until it jumps, and its lower branch on a down-sweep.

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
    /// refined by a parabola through the largest sample and its neighbours).
    pub samples_per_period: usize,
    /// Accelerate the decay of the transient by minimal-polynomial extrapolation of the
    /// period-to-period (Poincaré) map — see [`steady_state`]. Off: plain integration.
    pub extrapolate: bool,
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
    /// Largest |relative stroke| over the elements and its index.
    fn max_stroke(&self, x: &[f64; N]) -> (f64, usize);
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
}

/// One converged (or not) periodic response.
#[derive(Debug, Clone)]
pub(crate) struct Steady<const N: usize> {
    /// Relative state at phase 0 at the end (start of the next point).
    pub x_end: [f64; N],
    /// Peak |absolute displacement| per displacement DOF over the last period.
    pub peak_abs: [f64; N],
    /// Peak |relative stroke| over the last period and the element index.
    pub peak_stroke: (f64, usize),
    /// Samples of the relative displacement over the last period, `samples × dofs`.
    pub samples: Vec<[f64; N]>,
    pub outcome: PointOutcome,
    pub steps: u64,
    pub periods: usize,
    /// `d_n` per period since the last extrapolation: largest change of the displacement
    /// waveform from the period before.
    pub period_changes: Vec<f64>,
}

/// Peak of |s| over a periodic sampled signal, refined by a parabola through the extreme
/// sample and its neighbours (exact for a sampled quadratic; for a sinusoid sampled 64 times
/// per period the error is ~1e-7 relative instead of 1.2e-3 unrefined).
pub(crate) fn periodic_peak(s: &[f64]) -> f64 {
    let n = s.len();
    if n < 3 {
        return s.iter().fold(0.0, |m, v| m.max(v.abs()));
    }
    let (mut best, mut bi) = (0.0, 0);
    for (i, v) in s.iter().enumerate() {
        if v.abs() > best {
            best = v.abs();
            bi = i;
        }
    }
    let sign = if s[bi] < 0.0 { -1.0 } else { 1.0 };
    let a = sign * s[(bi + n - 1) % n];
    let b = sign * s[bi];
    let c = sign * s[(bi + 1) % n];
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        (b - (a - c) * (a - c) / (8.0 * den)).max(b)
    } else {
        b
    }
}

/// Time constants 1/σ of the linear transient after which an unsteady point is given up.
const BUDGET_TIME_CONSTANTS: f64 = 40.0;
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
    let radius = comp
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

/// Runs one frequency point from the relative state `x0` at phase 0 to its steady state.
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
    let dofs = sys.dofs();
    let period = TWO_PI / w;
    let ns = opts.samples_per_period.max(8);
    let (sigma, w_ref) = sys.decay_rate_and_omega();
    let rho_floor = (-sigma * period).exp();
    // Envelope window: at least one transient oscillation (2π/ω_ref) and 2 periods.
    let win = ((w / w_ref.max(1e-300)).ceil() as usize + 1).clamp(2, 64);
    let min_periods = opts.min_periods.max(2 * win + 1);
    // Budget: a period-1 transient of the linearised system has decayed by e^-40 after 40
    // time constants 1/σ; a point not steady by then is not approaching a period-1 orbit
    // (subharmonic or quasi-periodic motion, or a multiplier ≈ 1 at a fold).
    let budget = if sigma > 0.0 {
        ((BUDGET_TIME_CONSTANTS / sigma / period).ceil() as usize).max(min_periods + 1)
    } else {
        opts.max_periods
    };
    let max_periods = opts.max_periods.min(budget);
    let f = |t: f64, x: &[f64; N]| sys.rhs(a, w, t, x);
    let atol = sys.atol(a, w, opts.rtol);
    let base = sys.base_unit();
    let mut out = Steady {
        x_end: x0,
        peak_abs: [0.0; N],
        peak_stroke: (0.0, 0),
        samples: Vec::new(),
        outcome: PointOutcome::NotConverged,
        steps: 0,
        periods: 0,
        period_changes: Vec::new(),
    };
    let Some(mut rk) = Dopri5::new(&f, 0.0, x0, period / 40.0, opts.rtol, atol) else {
        out.outcome = PointOutcome::StrokeExceeded;
        return out;
    };
    let mut prev: Vec<[f64; N]> = Vec::new();
    let mut cur: Vec<[f64; N]> = Vec::with_capacity(ns);
    let mut diffs: Vec<f64> = Vec::new();
    let k_ext = sys.extrapolation_order();
    let mut poincare: Vec<[f64; N]> = vec![x0];
    let mut since_reset = 0usize;
    let mut jumps = 0usize;
    let mut steps_before = 0u64;
    for n in 0..max_periods {
        let t0 = n as f64 * period;
        let t1 = (n + 1) as f64 * period;
        cur.clear();
        let mut k = 1;
        let mut stroke = (0.0f64, 0usize);
        let sample_t = |k: usize| {
            if k == ns {
                t1
            } else {
                t0 + period * k as f64 / ns as f64
            }
        };
        while k <= ns {
            let dense = match rk.step(&f, t1) {
                Ok(d) => d,
                Err(StepFailure::OutOfDomain) => {
                    out.outcome = PointOutcome::StrokeExceeded;
                    out.steps = rk.accepted;
                    out.periods = n;
                    return out;
                }
            };
            if with_stroke_limit && sys.stroke_exceeded(&rk.x).is_some() {
                out.outcome = PointOutcome::StrokeExceeded;
                out.peak_stroke = sys.max_stroke(&rk.x);
                out.steps = rk.accepted;
                out.periods = n;
                return out;
            }
            // Samples inside this step (the step ends exactly on t1, the last sample).
            while k <= ns && sample_t(k) <= rk.t {
                let xs = if k == ns { rk.x } else { dense.at(sample_t(k)) };
                if with_stroke_limit && sys.stroke_exceeded(&xs).is_some() {
                    out.outcome = PointOutcome::StrokeExceeded;
                    out.peak_stroke = sys.max_stroke(&xs);
                    out.steps = rk.accepted;
                    out.periods = n;
                    return out;
                }
                let st = sys.max_stroke(&xs);
                if st.0 > stroke.0 {
                    stroke = st;
                }
                cur.push(xs);
                k += 1;
            }
        }
        out.periods = n + 1;
        out.peak_stroke = stroke;
        if !prev.is_empty() {
            // Largest change of the displacement waveform between successive periods.
            let mut d = 0.0f64;
            for (p, c) in prev.iter().zip(cur.iter()) {
                for i in 0..dofs {
                    d = d.max((p[i] - c[i]).abs());
                }
            }
            diffs.push(d);
        }
        std::mem::swap(&mut prev, &mut cur);
        // Peaks of the absolute motion over this period: relative + base a sin(w t).
        let mut scale = 0.0f64;
        for i in 0..dofs {
            let sig: Vec<f64> = prev
                .iter()
                .enumerate()
                .map(|(j, x)| x[i] + base[i] * a * (TWO_PI * (j + 1) as f64 / ns as f64).sin())
                .collect();
            out.peak_abs[i] = periodic_peak(&sig);
            let rel = prev.iter().fold(0.0f64, |m, x| m.max(x[i].abs()));
            scale = scale.max(out.peak_abs[i]).max(1e-3 * rel);
        }
        let m = diffs.len();
        since_reset += 1;
        if since_reset >= min_periods && m >= 2 * win {
            let env_now = diffs[m - win..].iter().cloned().fold(0.0, f64::max);
            let env_before = diffs[m - 2 * win..m - win]
                .iter()
                .cloned()
                .fold(0.0, f64::max);
            let noise = 50.0
                * opts.rtol
                * prev
                    .iter()
                    .flat_map(|x| x[..dofs].iter())
                    .fold(0.0f64, |m, v| m.max(v.abs()));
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
                break;
            }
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
                since_reset = 0;
                jumps += 1;
            } else {
                // Keep the last k + 2 states for the next attempt.
                poincare.drain(..poincare.len() - (k_ext + 2));
            }
        }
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
    fn max_stroke(&self, x: &[f64; 2]) -> (f64, usize) {
        (x[0].abs(), 0)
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
                outcome: s.outcome,
            };
        }
        CurvePoint {
            frequency_hz,
            response_amplitude_m: Some(s.peak_abs[0]),
            transmissibility: Some(s.peak_abs[0] / a),
            relative_stroke_m: Some(s.peak_stroke.0),
            // A time-domain steady state that persisted is stable by construction.
            stable: s.outcome.is_converged().then_some(true),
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

/// One sweep of any base-excited model over the grid in direction `dir`: each point starts
/// from the previous steady state (phase-matched, [`carry_over`]); after a stroke exceedance
/// the next point restarts from rest relative to the deck. Points come back in the grid's
/// order whatever the direction. Checks `ctl` between points; `on_point` after each.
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
    let mut state: Option<([f64; N], f64)> = None;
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
        let x0 = match state {
            Some((x, w_old)) => carry_over(&x, sys.dofs(), &base, a, w_old, w),
            None => sys.linear_start(a, w),
        };
        let s = steady_state(sys, a, w, x0, opts, true);
        let restart = if s.outcome == PointOutcome::StrokeExceeded {
            [0.0; N] // restart from rest (relative to the deck)
        } else {
            s.x_end
        };
        state = Some((restart, w));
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
    let k0 = osc.element.stiffness_n_per_m(0.0).unwrap_or(0.0);
    let sys = One { osc, k0 };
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
    /// Peak |z| of the absolute motion over the last period [m].
    pub response_amplitude_m: f64,
    /// Peak |y| [m].
    pub relative_stroke_m: f64,
    /// State (y, ẏ) at the end of the last period (phase 0).
    pub final_state: [f64; 2],
    /// Periods simulated and Runge–Kutta steps accepted.
    pub periods: usize,
    pub steps: u64,
    /// Largest change of the waveform from one period to the next, per period [m].
    pub period_changes_m: Vec<f64>,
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
    let k0 = osc.element.stiffness_n_per_m(0.0).unwrap_or(0.0);
    let sys = One { osc, k0 };
    let w = TWO_PI * frequency_hz;
    let x0 = start.unwrap_or_else(|| linear_start_1dof(osc, k0, base_amplitude_m, w));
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
        Some(Six {
            cabin,
            base_dof,
            minv_k: minv * cabin.linear_stiffness,
            minv_c: minv * cabin.damping,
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
    fn max_stroke(&self, x: &[f64; 12]) -> (f64, usize) {
        // Largest deflection relative to its own limit (the critical mount), reported in m.
        let mut best = (0.0, 0, -1.0);
        for (e, el) in self.cabin.vertical_elements.iter().enumerate() {
            let d = self.deflection(e, x).abs();
            let r = d / el.stroke_limit_m;
            if r > best.2 {
                best = (d, e, r);
            }
        }
        (best.0, best.1)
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
        opts: &TimeDomainOptions,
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
                outcome: s.outcome,
            };
        }
        let ns = opts.samples_per_period.max(8);
        let base = self.base_unit();
        let r: [f64; 6] = std::array::from_fn(|d| s.peak_abs[d]);
        // Named points: peaks of T_p q over the sampled period (absolute motion).
        let point_amp = self
            .cabin
            .points
            .iter()
            .map(|(_, tp)| {
                std::array::from_fn(|ax| {
                    let sig: Vec<f64> = s
                        .samples
                        .iter()
                        .enumerate()
                        .map(|(j, x)| {
                            let zb = a * (TWO_PI * (j + 1) as f64 / ns as f64).sin();
                            (0..6)
                                .map(|d| tp[(ax, d)] * (x[d] + base[d] * zb))
                                .sum::<f64>()
                        })
                        .collect();
                    periodic_peak(&sig)
                })
            })
            .collect();
        CurvePoint6 {
            frequency_hz,
            response_amplitude: Some(r),
            transmissibility: Some(r.map(|v| v / a)),
            point_amplitude_m: Some(point_amp),
            max_relative_stroke_m: Some(s.peak_stroke.0),
            critical_mount,
            stable: s.outcome.is_converged().then_some(true),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_peak_refines_a_sampled_sine() {
        let n = 64;
        let s: Vec<f64> = (0..n)
            .map(|k| 2.0 * (TWO_PI * k as f64 / n as f64 + 0.3).sin())
            .collect();
        // 2e-6: parabolic refinement error of a sinusoid at 64 samples/period is ~(π/64)^4/… .
        assert!(
            (periodic_peak(&s) - 2.0).abs() < 2e-6 * 2.0,
            "{}",
            periodic_peak(&s)
        );
    }
}
