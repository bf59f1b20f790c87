//! The shared model of the nonlinear analyses: elastic laws, the 1-DOF isolator, the 6-DOF
//! cabin with nonlinear vertical elements, and the per-point outcome. Both solution methods
//! (time domain and continuation) consume these types and produce [`CurvePoint`]s, so their
//! results can be compared point by point.
//!
//! Equation of motion (thesis eq. 78–80, eq. 78's sign corrected — the force is restoring):
//! `m z̈ = −c (ż − ż_b) − F(z − z_b)`, base `z_b = A sin Ωt`. In the relative coordinate
//! `y = z − z_b`: `m ÿ + c ẏ + F(y) = m A Ω² sin Ωt`.

use std::sync::Arc;

use crate::dof::{Mat3x6, Mat6, Vec6};

pub use crate::restoring::Restoring;

/// Default stroke limit as a fraction of the bar length: short of the mechanism's singularity
/// at |y| = L.
pub const DEFAULT_STROKE_LIMIT_RATIO: f64 = 0.95;

/// Linear spring `F = k y`.
#[derive(Debug, Clone, Copy)]
pub struct LinearSpring {
    pub stiffness_n_per_m: f64,
}

impl Restoring for LinearSpring {
    fn force_n(&self, y_m: f64) -> Option<f64> {
        Some(self.stiffness_n_per_m * y_m)
    }
    fn stiffness_n_per_m(&self, _y_m: f64) -> Option<f64> {
        Some(self.stiffness_n_per_m)
    }
    fn domain_limit_m(&self) -> f64 {
        f64::INFINITY
    }
}

/// Duffing spring `F = k y + k3 y³` — the textbook hardening oscillator used to validate the
/// solvers against first-order harmonic balance.
#[derive(Debug, Clone, Copy)]
pub struct DuffingSpring {
    pub linear_stiffness_n_per_m: f64,
    pub cubic_stiffness_n_per_m3: f64,
}

impl Restoring for DuffingSpring {
    fn force_n(&self, y_m: f64) -> Option<f64> {
        Some(self.linear_stiffness_n_per_m * y_m + self.cubic_stiffness_n_per_m3 * y_m * y_m * y_m)
    }
    fn stiffness_n_per_m(&self, y_m: f64) -> Option<f64> {
        Some(self.linear_stiffness_n_per_m + 3.0 * self.cubic_stiffness_n_per_m3 * y_m * y_m)
    }
    fn domain_limit_m(&self) -> f64 {
        f64::INFINITY
    }
}

/// Optional end stops: a stiff contact spring engaging at |y| > `gap_m` (the hardware's stroke).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndStop {
    pub gap_m: f64,
    pub contact_stiffness_n_per_m: f64,
}

impl EndStop {
    /// Contact force [N] (restoring, same sign as `y`) and its stiffness.
    pub fn force_and_stiffness(&self, y_m: f64) -> (f64, f64) {
        let over = y_m.abs() - self.gap_m;
        if over > 0.0 {
            (
                self.contact_stiffness_n_per_m * over * y_m.signum(),
                self.contact_stiffness_n_per_m,
            )
        } else {
            (0.0, 0.0)
        }
    }
}

/// Base-excited 1-DOF isolator.
#[derive(Debug, Clone)]
pub struct Oscillator1 {
    pub mass_kg: f64,
    /// Viscous damping on the relative velocity [N·s/m].
    pub damping_n_s_per_m: f64,
    pub element: Arc<dyn Restoring>,
    /// |y| at which the point is reported `stroke_exceeded` (default 0.95 L) — used when there
    /// are no end stops.
    pub stroke_limit_m: f64,
    /// When present the contact spring acts instead of the stroke cut-off.
    pub end_stop: Option<EndStop>,
}

/// One nonlinear vertical element of the 6-DOF cabin, at a mount.
#[derive(Debug, Clone)]
pub struct VerticalElement {
    pub mount_name: String,
    /// Row z of the mount's `T = [I₃, −skew(r)]`: relative vertical deflection `y = t_z·(q − q_b)`.
    pub t_z: Vec6,
    pub element: Arc<dyn Restoring>,
    pub stroke_limit_m: f64,
    pub end_stop: Option<EndStop>,
}

/// The cabin with nonlinear vertical elements (thesis §4.3.5). Linear parts are in the
/// matrices (horizontal springs, any linear vertical spring beside the NSM, all damping);
/// the force of the vertical elements is `Σ t_z F_e(t_z·(q − q_b))`.
#[derive(Debug, Clone)]
pub struct Cabin6 {
    pub mass: Mat6,
    pub damping: Mat6,
    pub linear_stiffness: Mat6,
    pub vertical_elements: Vec<VerticalElement>,
    /// Named points `(name, T)` whose translation `T q` is reported.
    pub points: Vec<(String, Mat3x6)>,
}

/// How one frequency point ended (argmin-style explicit outcome, never a silent number).
/// `converged` is the period-1 steady state; `not_converged` a motion still decaying
/// towards one when the budget ran out (numbers: maxima over `window_periods`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum PointOutcome {
    /// Steady state found (time domain: successive periods agree; continuation: Newton converged).
    Converged,
    /// No steady state within the budget; the numbers are the last period's, flagged.
    NotConverged,
    /// The relative motion reached the stroke limit; no transmissibility is reported.
    StrokeExceeded,
    /// A periodic steady state whose period is `period_multiple` = n forcing periods
    /// (2 ≤ n ≤ 8, a 1/n subharmonic); the numbers are the maxima over those n periods.
    Subharmonic,
    /// Neither period-1 nor period-n (n ≤ 8) nor still decaying towards either:
    /// quasi-periodic or chaotic motion. The numbers are maxima over the last
    /// `window_periods` forcing periods, not the amplitude of a periodic response.
    NonPeriodic,
}

/// One point of a 1-DOF nonlinear transmissibility curve.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "wire::CurvePoint", from = "wire::CurvePoint")]
pub struct CurvePoint {
    pub frequency_hz: f64,
    /// Steady-state peak |z| of the absolute payload motion [m]; `None` when stroke exceeded.
    pub response_amplitude_m: Option<f64>,
    /// `response_amplitude_m / A` (thesis' normalised transmissibility); `None` when stroke exceeded.
    pub transmissibility: Option<f64>,
    /// Peak |z − z_b| over the period [m].
    pub relative_stroke_m: Option<f64>,
    /// Floquet stability of the period-1 (or period-n) orbit: all multipliers |μ| < 1. Both
    /// methods compute it from the monodromy matrix of the variational equation along the
    /// orbit; `None` where there is no periodic orbit (stroke, non-periodic, not converged).
    pub stable: Option<bool>,
    /// Largest Floquet multiplier modulus |μ| behind `stable`.
    pub floquet_multiplier_max: Option<f64>,
    /// That multiplier as `[re, |im|]` (how it leaves the unit circle: +1, −1 or a complex pair).
    pub floquet_multiplier_critical: Option<[f64; 2]>,
    /// Period of the reported motion in forcing periods: 1 (period-1 steady state) or n
    /// (`subharmonic`); `None` otherwise.
    pub period_multiple: Option<u32>,
    /// Forcing periods over which the reported maxima are taken (1 for a period-1 steady
    /// state, n for a subharmonic, the stated window for `non_periodic`/`not_converged`).
    pub window_periods: Option<u32>,
    pub outcome: PointOutcome,
}

/// A turning point (saddle-node) of a response curve: where a sweep jumps.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Fold {
    pub frequency_hz: f64,
    pub response_amplitude_m: f64,
}

/// One point of a 6-DOF nonlinear transmissibility curve (base excitation in one DOF).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "wire::CurvePoint6", from = "wire::CurvePoint6")]
pub struct CurvePoint6 {
    pub frequency_hz: f64,
    /// Steady-state peak |q_i| of the absolute cabin motion per DOF over a period
    /// (m for surge/sway/heave, rad for roll/pitch/yaw); `None` when stroke exceeded.
    pub response_amplitude: Option<[f64; 6]>,
    /// `response_amplitude / A` per DOF (rotations in rad per m of base motion).
    pub transmissibility: Option<[f64; 6]>,
    /// Peak |x|, |y|, |z| of each named point's absolute translation [m], in the order of the result's `points` (the cabin's named points).
    pub point_amplitude_m: Option<Vec<[f64; 3]>>,
    /// Largest peak |relative vertical deflection| over the nonlinear elements [m].
    pub max_relative_stroke_m: Option<f64>,
    /// The mount whose element reached the stroke limit (or is closest to it).
    pub critical_mount: Option<String>,
    /// Floquet stability of the period-1 (or period-n) orbit: all multipliers |μ| < 1.
    /// Both methods compute it from the monodromy matrix of the variational equation
    /// along the orbit; `None` where there is no periodic orbit.
    pub stable: Option<bool>,
    /// Largest Floquet multiplier modulus |μ| behind `stable`.
    pub floquet_multiplier_max: Option<f64>,
    /// That multiplier as `[re, |im|]` (how it leaves the unit circle: +1, −1 or a complex pair).
    pub floquet_multiplier_critical: Option<[f64; 2]>,
    /// Period of the reported motion in forcing periods: 1 or n (`subharmonic`).
    pub period_multiple: Option<u32>,
    /// Forcing periods over which the reported maxima are taken.
    pub window_periods: Option<u32>,
    pub outcome: PointOutcome,
}

impl PointOutcome {
    /// Whether the point is a steady state whose numbers count (the only source of a point's
    /// `converged` flag).
    pub fn is_converged(self) -> bool {
        self == PointOutcome::Converged
    }
}

impl CurvePoint {
    /// `outcome == converged`.
    pub fn converged(&self) -> bool {
        self.outcome.is_converged()
    }
}

impl CurvePoint6 {
    /// `outcome == converged`.
    pub fn converged(&self) -> bool {
        self.outcome.is_converged()
    }
}

/// The serialised points: as the structs plus `converged`, derived from `outcome` so the two
/// can never disagree (and so the report JSON keeps the field its clients read). These are
/// also the points' OpenAPI schemas, so their docs stay word for word those of the structs.
pub mod wire {
    use super::PointOutcome;

    /// One point of a 1-DOF nonlinear transmissibility curve.
    #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
    #[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
    pub struct CurvePoint {
        pub frequency_hz: f64,
        /// Steady-state peak |z| of the absolute payload motion [m]; `None` when stroke exceeded.
        pub response_amplitude_m: Option<f64>,
        /// `response_amplitude_m / A` (thesis' normalised transmissibility); `None` when stroke exceeded.
        pub transmissibility: Option<f64>,
        /// Peak |z − z_b| over the period [m].
        pub relative_stroke_m: Option<f64>,
        /// Floquet stability of the period-1 (or period-n) orbit: all multipliers |μ| < 1. Both
        /// methods compute it from the monodromy matrix of the variational equation along the
        /// orbit; `None` where there is no periodic orbit (stroke, non-periodic, not converged).
        pub stable: Option<bool>,
        /// Largest Floquet multiplier modulus |μ| behind `stable`.
        pub floquet_multiplier_max: Option<f64>,
        /// That multiplier as `[re, |im|]` (how it leaves the unit circle: +1, −1 or a complex pair).
        pub floquet_multiplier_critical: Option<[f64; 2]>,
        /// Period of the reported motion in forcing periods: 1 (period-1 steady state) or n
        /// (`subharmonic`); `None` otherwise.
        pub period_multiple: Option<u32>,
        /// Forcing periods over which the reported maxima are taken (1 for a period-1 steady
        /// state, n for a subharmonic, the stated window for `non_periodic`/`not_converged`).
        pub window_periods: Option<u32>,
        pub converged: bool,
        pub outcome: PointOutcome,
    }

    /// One point of a 6-DOF nonlinear transmissibility curve (base excitation in one DOF).
    #[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
    #[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
    pub struct CurvePoint6 {
        pub frequency_hz: f64,
        /// Steady-state peak |q_i| of the absolute cabin motion per DOF over a period
        /// (m for surge/sway/heave, rad for roll/pitch/yaw); `None` when stroke exceeded.
        pub response_amplitude: Option<[f64; 6]>,
        /// `response_amplitude / A` per DOF (rotations in rad per m of base motion).
        pub transmissibility: Option<[f64; 6]>,
        /// Peak |x|, |y|, |z| of each named point's absolute translation [m], in the order of the result's `points` (the cabin's named points).
        pub point_amplitude_m: Option<Vec<[f64; 3]>>,
        /// Largest peak |relative vertical deflection| over the nonlinear elements [m].
        pub max_relative_stroke_m: Option<f64>,
        /// The mount whose element reached the stroke limit (or is closest to it).
        pub critical_mount: Option<String>,
        /// Floquet stability of the period-1 (or period-n) orbit: all multipliers |μ| < 1.
        /// Both methods compute it from the monodromy matrix of the variational equation
        /// along the orbit; `None` where there is no periodic orbit.
        pub stable: Option<bool>,
        /// Largest Floquet multiplier modulus |μ| behind `stable`.
        pub floquet_multiplier_max: Option<f64>,
        /// That multiplier as `[re, |im|]` (how it leaves the unit circle: +1, −1 or a complex pair).
        pub floquet_multiplier_critical: Option<[f64; 2]>,
        /// Period of the reported motion in forcing periods: 1 or n (`subharmonic`).
        pub period_multiple: Option<u32>,
        /// Forcing periods over which the reported maxima are taken.
        pub window_periods: Option<u32>,
        pub converged: bool,
        pub outcome: PointOutcome,
    }

    impl From<super::CurvePoint> for CurvePoint {
        fn from(p: super::CurvePoint) -> Self {
            CurvePoint {
                converged: p.converged(),
                frequency_hz: p.frequency_hz,
                response_amplitude_m: p.response_amplitude_m,
                transmissibility: p.transmissibility,
                relative_stroke_m: p.relative_stroke_m,
                stable: p.stable,
                floquet_multiplier_max: p.floquet_multiplier_max,
                floquet_multiplier_critical: p.floquet_multiplier_critical,
                period_multiple: p.period_multiple,
                window_periods: p.window_periods,
                outcome: p.outcome,
            }
        }
    }

    /// `converged` is not read back: `outcome` is the truth.
    impl From<CurvePoint> for super::CurvePoint {
        fn from(p: CurvePoint) -> Self {
            super::CurvePoint {
                frequency_hz: p.frequency_hz,
                response_amplitude_m: p.response_amplitude_m,
                transmissibility: p.transmissibility,
                relative_stroke_m: p.relative_stroke_m,
                stable: p.stable,
                floquet_multiplier_max: p.floquet_multiplier_max,
                floquet_multiplier_critical: p.floquet_multiplier_critical,
                period_multiple: p.period_multiple,
                window_periods: p.window_periods,
                outcome: p.outcome,
            }
        }
    }

    impl From<super::CurvePoint6> for CurvePoint6 {
        fn from(p: super::CurvePoint6) -> Self {
            CurvePoint6 {
                converged: p.converged(),
                frequency_hz: p.frequency_hz,
                response_amplitude: p.response_amplitude,
                transmissibility: p.transmissibility,
                point_amplitude_m: p.point_amplitude_m,
                max_relative_stroke_m: p.max_relative_stroke_m,
                critical_mount: p.critical_mount,
                stable: p.stable,
                floquet_multiplier_max: p.floquet_multiplier_max,
                floquet_multiplier_critical: p.floquet_multiplier_critical,
                period_multiple: p.period_multiple,
                window_periods: p.window_periods,
                outcome: p.outcome,
            }
        }
    }

    /// `converged` is not read back: `outcome` is the truth.
    impl From<CurvePoint6> for super::CurvePoint6 {
        fn from(p: CurvePoint6) -> Self {
            super::CurvePoint6 {
                frequency_hz: p.frequency_hz,
                response_amplitude: p.response_amplitude,
                transmissibility: p.transmissibility,
                point_amplitude_m: p.point_amplitude_m,
                max_relative_stroke_m: p.max_relative_stroke_m,
                critical_mount: p.critical_mount,
                stable: p.stable,
                floquet_multiplier_max: p.floquet_multiplier_max,
                floquet_multiplier_critical: p.floquet_multiplier_critical,
                period_multiple: p.period_multiple,
                window_periods: p.window_periods,
                outcome: p.outcome,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `converged` is written from `outcome` and never read back: a continuation point at the
    /// stroke limit (Newton converged there) is not a converged steady state.
    #[test]
    fn converged_is_derived_from_the_outcome() {
        let p = CurvePoint {
            frequency_hz: 1.0,
            response_amplitude_m: None,
            transmissibility: None,
            relative_stroke_m: Some(0.28),
            stable: None,
            floquet_multiplier_max: None,
            floquet_multiplier_critical: None,
            period_multiple: None,
            window_periods: None,
            outcome: PointOutcome::StrokeExceeded,
        };
        let v = serde_json::to_value(&p).unwrap();
        assert_eq!(v["converged"], false);
        assert_eq!(v["outcome"], "stroke_exceeded");
        let mut contradicting = v.clone();
        contradicting["converged"] = true.into();
        let back: CurvePoint = serde_json::from_value(contradicting).unwrap();
        assert_eq!(back, p);
        assert!(!back.converged());
        let p6 = CurvePoint6 {
            frequency_hz: 1.0,
            response_amplitude: Some([0.0, 0.0, 0.01, 0.0, 0.0, 0.0]),
            transmissibility: Some([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]),
            point_amplitude_m: Some(vec![[0.0, 0.0, 0.01]]),
            max_relative_stroke_m: Some(0.0),
            critical_mount: None,
            stable: Some(true),
            floquet_multiplier_max: Some(0.5),
            floquet_multiplier_critical: None,
            period_multiple: Some(1),
            window_periods: Some(1),
            outcome: PointOutcome::Converged,
        };
        let v6 = serde_json::to_value(&p6).unwrap();
        assert_eq!(v6["converged"], true);
        assert_eq!(serde_json::from_value::<CurvePoint6>(v6).unwrap(), p6);
    }
}
