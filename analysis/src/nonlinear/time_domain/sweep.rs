//! The generic frequency sweep over any [`Swept`] model: the visiting order, the
//! phase-matched carry-over from point to point, and the adaptive sub-steps between the grid
//! points.

use super::steady_state::BUDGET_TIME_CONSTANTS;
use super::{steady_state, BaseExcited, Steady, SweepDirection, TimeDomainOptions, TWO_PI};
use crate::nonlinear::model::PointOutcome;
use crate::{AnalysisError, Control};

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
    ctl: &dyn Control,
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
            ctl,
        );
        solves += 1;
        if ctl.is_cancelled() {
            return (s, None); // the sweep sees the stop and discards it
        }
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
pub(super) fn sweep<const N: usize, S: Swept<N>>(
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
                let (s, k) = substepped(sys, a, x, w_old, size, slope, w, opts, ctl);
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
                ctl,
            ),
            None => steady_state(sys, a, w, sys.linear_start(a, w), opts, true, ctl),
        };
        // A point cut short by a stop request is no result.
        if ctl.is_cancelled() {
            return Err(AnalysisError::Cancelled);
        }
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
