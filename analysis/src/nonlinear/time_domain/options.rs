//! The options of the time-domain solver: tolerances, budgets and the sweep direction.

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
    /// (the peaks themselves are located on the dense output, see [`steady_state`](fn@super::steady_state)).
    pub samples_per_period: usize,
    /// Accelerate the decay of the transient by minimal-polynomial extrapolation of the
    /// period-to-period (Poincaré) map — see [`steady_state`](fn@super::steady_state). Off: plain integration.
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
