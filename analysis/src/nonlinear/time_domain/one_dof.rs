//! The 1-DOF isolator (thesis §4.2.3): the base-excited model in its relative coordinate,
//! its sweeps, one periodic response, and an oscillator from a damping ratio.

use std::sync::Arc;

use nalgebra::Complex;

use super::sweep::sweep;
use super::{
    steady_state, BaseExcited, Signal, Steady, SweepDirection, Swept, TimeDomainOptions, TWO_PI,
};
use crate::nonlinear::model::{CurvePoint, Oscillator1, PointOutcome};
use crate::restoring::Restoring;
use crate::{AnalysisError, Control};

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
    let s = steady_state(&sys, base_amplitude_m, w, x0, opts, true, &crate::NoControl);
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
