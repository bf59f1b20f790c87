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

pub use crate::numerics::{Dense, Dopri5, ForcedSystem, StepFailure};

mod one_dof;
mod options;
mod poincare;
mod scan;
mod six_dof;
mod steady_state;
mod sweep;

pub use one_dof::{
    oscillator_with_damping_ratio, periodic_response_1dof, sweep_1dof, sweep_1dof_with,
    PeriodicResponse1,
};
pub use options::{SweepDirection, TimeDomainOptions};
pub use six_dof::{slowest_decay_rate_per_s, sweep_6dof, sweep_6dof_with};
pub(crate) use steady_state::{steady_state, BaseExcited, Signal, Steady};
pub use steady_state::{MAX_PERIOD_MULTIPLE, NON_PERIODIC_WINDOW_PERIODS};
pub(crate) use sweep::Swept;
pub use sweep::{MAX_SUBSTEP_CHANGE, MAX_SUBSTEP_LN_F, MIN_SUBSTEP_LN_F};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
