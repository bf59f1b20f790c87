//! Damping ratios of the undamped modes: the modal projection `ζᵣ = φᵣᵀCφᵣ / (2ωᵣ)` where the
//! viscous damping is close enough to proportional, the damped eigenproblem where it is not.
//!
//! In mass-normalised modal coordinates the damped free vibration is
//! `(λ² I + λ D + Ω²) x = 0` with `D = ΦᵀCΦ` (thesis eq. 51–53 with damping). For proportional
//! damping (Rayleigh, classical modal damping, `C = αK` …) `D` is diagonal and the projection
//! is exact. Otherwise the off-diagonal `D_rs` shift each eigenvalue at second order (first-order
//! perturbation of `λᵣ` by a coupling that vanishes on the diagonal is zero):
//!
//! `Δλᵣ ≈ λᵣ² Σ_{s≠r} D_rs² / (pₛ(λᵣ) p′ᵣ(λᵣ))`, `pₛ(λ) = λ² + D_ss λ + ωₛ²`,
//!
//! which grows as two modes' frequencies approach each other (`pₛ(λᵣ) → 0`). The projection
//! is used where [`ESTIMATE_SAFETY`] × the change of ζ that shift makes is within
//! [`PROJECTION_TOLERANCE`] (1e-4, the last printed digit) for every mode and the modes barely
//! mix (first-order shape correction ≤ [`MIXING_LIMIT`], where the second-order term is a fair
//! estimate: on 400 random cabins the true error stayed within 4.1× it there). Otherwise the damped eigenproblem is solved: per mode by Newton's method on
//! `(λ² I + λ D + Ω²) x = 0` from the uncoupled eigenvalue ([`newton_ratios`], exact to
//! rounding), and where Newton does not settle on six distinct underdamped eigenvalues each
//! dominated by its own mode, by the 12×12 state-space eigenvalues ([`super::damping_ratios`]).

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use crate::dof::Mat6;

/// Largest error of a projected damping ratio (absolute, in ζ) accepted instead of the
/// damped eigenproblem: 1e-4, the last digit the mode table prints (0.01 % of critical), so
/// the choice moves a printed ratio by at most one unit there. It is checked against
/// [`ESTIMATE_SAFETY`] × the second-order estimate.
pub const PROJECTION_TOLERANCE: f64 = 1e-4;

/// How much larger than its second-order estimate the projection's error was seen to be
/// (4.1× at worst on 400 random cabins with mixing ≤ [`MIXING_LIMIT`], `tests/validation/
/// modal_damping.rs`), rounded up.
pub const ESTIMATE_SAFETY: f64 = 5.0;

/// Largest first-order shape correction `|λᵣ D_rs / pₛ(λᵣ)|` under which the second-order
/// estimate is trusted.
pub const MIXING_LIMIT: f64 = 0.1;

/// How the modes' damping ratios were computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum DampingMethod {
    /// `ζᵣ = φᵣᵀCφᵣ / (2ωᵣ)` on the undamped modes: exact for proportional damping, and within
    /// `projection_error_estimate` of the damped eigenproblem otherwise.
    ModalProjection,
    /// The eigenvalues of the 12×12 state-space matrix, each matched to an undamped mode by
    /// its shape: the damping is too far from proportional for the projection (or a mode is
    /// overdamped).
    DampedEigenproblem,
}

/// The damping ratios' method and how far the damping is from proportional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ModalDamping {
    pub method: DampingMethod,
    /// Coupling of the modes by the viscous damping, `max_{r≠s} |D_rs| / √(D_rr D_ss)` with
    /// `D = ΦᵀCΦ`: 0 for proportional damping, at most 1.
    pub non_proportionality: f64,
    /// Second-order estimate of the largest error of a projected ratio (absolute, in ζ: the
    /// change of `−Re λ / |λ|` when `λᵣ` moves by `Δλᵣ`); null where it cannot be formed (a
    /// mode critically or over-damped in projection). The projection is used where 5× it is
    /// at most 1e-4 (the mode table's last digit) and the modes barely mix.
    pub projection_error_estimate: Option<f64>,
}

/// The projected ratios and their assessment, from `D = ΦᵀCΦ` (`shapes` mass-normalised) and
/// the undamped `ω²`.
pub struct Projection {
    /// `D = ΦᵀCΦ`, the damping in mass-normalised modal coordinates.
    pub modal_damping: Mat6,
    pub ratios: [f64; 6],
    pub non_proportionality: f64,
    /// `None` where a mode is at least critically damped in projection (`D_rr ≥ 2ωᵣ`) or a
    /// frequency is zero: the perturbation series does not apply.
    pub error_estimate: Option<f64>,
    /// Largest first-order eigenvector correction `|λᵣ D_rs / pₛ(λᵣ)|`: how much of mode s the
    /// damped mode r takes on. The second-order estimate holds while this is small.
    pub mixing: f64,
}

/// `D = ΦᵀCΦ`, the viscous damping in mass-normalised modal coordinates (`shapes` = Φ).
pub fn modal_damping(c: &Mat6, shapes: &Mat6) -> Mat6 {
    // Through CΦ once: D is symmetric, so the lower triangle is mirrored.
    let cphi = c * shapes;
    let mut d = Mat6::zeros();
    for i in 0..6 {
        for j in 0..=i {
            let v = shapes.column(i).dot(&cphi.column(j));
            d[(i, j)] = v;
            d[(j, i)] = v;
        }
    }
    d
}

/// `ζᵣ = D_rr / (2ωᵣ)` and the second-order error estimate of the module doc.
pub fn project(c: &Mat6, shapes: &Mat6, eigenvalues: &[f64; 6]) -> Projection {
    let d = modal_damping(c, shapes);
    let omega: [f64; 6] = eigenvalues.map(|l| l.max(0.0).sqrt());
    let ratios: [f64; 6] = std::array::from_fn(|r| {
        if omega[r] > 0.0 {
            d[(r, r)] / (2.0 * omega[r])
        } else {
            f64::INFINITY
        }
    });
    let mut non_proportionality = 0.0_f64;
    for r in 0..6 {
        for s in 0..r {
            let den = (d[(r, r)] * d[(s, s)]).max(0.0).sqrt();
            if d[(r, s)] != 0.0 {
                // D is positive semi-definite (dashpots), so |D_rs| ≤ √(D_rr D_ss); the min
                // keeps rounding from printing 1.0000000002.
                non_proportionality = non_proportionality.max((d[(r, s)].abs() / den).min(1.0));
            }
        }
    }
    let mut worst = 0.0_f64;
    let mut mixing_sq = 0.0_f64;
    for r in 0..6 {
        if ratios[r].is_nan() || ratios[r] >= 1.0 {
            return Projection {
                modal_damping: d,
                ratios,
                non_proportionality,
                error_estimate: None,
                mixing: f64::INFINITY,
            };
        }
        // The uncoupled eigenvalue λᵣ = ωᵣ(−ζ + i√(1 − ζ²)) and p′ᵣ(λᵣ) = 2λᵣ + D_rr.
        let z = ratios[r];
        let lambda = Complex::new(-z * omega[r], omega[r] * (1.0 - z * z).sqrt());
        let dp = lambda * 2.0 + d[(r, r)];
        let mut sum = Complex::new(0.0, 0.0);
        for s in (0..6).filter(|&s| s != r && d[(r, s)] != 0.0) {
            let ps = lambda * lambda + lambda * d[(s, s)] + eigenvalues[s];
            sum += d[(r, s)] * d[(r, s)] / ps;
            // Compared on squares (one square root at the end, no `hypot` per pair: the
            // mixing is only held against its limit, never printed).
            mixing_sq = mixing_sq.max((lambda * d[(r, s)] / ps).norm_sqr());
        }
        let moved = lambda + lambda * lambda * sum / dp;
        worst = worst.max((-moved.re / moved.norm() - z).abs());
    }
    Projection {
        modal_damping: d,
        ratios,
        non_proportionality,
        error_estimate: worst.is_finite().then_some(worst),
        mixing: mixing_sq.sqrt(),
    }
}

/// Whether the projection may stand in for the damped eigenproblem (see the module doc).
pub fn projection_suffices(p: &Projection) -> bool {
    p.mixing <= MIXING_LIMIT
        && p.error_estimate
            .is_some_and(|e| ESTIMATE_SAFETY * e <= PROJECTION_TOLERANCE)
}

/// Iteration cap of [`newton_ratios`]: from the uncoupled eigenvalue Newton converges
/// quadratically in 3–6 steps where the modes keep their identity; more means they do not.
const NEWTON_MAX_ITERATIONS: usize = 30;

/// Damping ratios from the damped eigenproblem `(λ² I + λ D + Ω²) x = 0` in mass-normalised
/// modal coordinates (`D = ΦᵀCΦ`; the same eigenvalues as the state-space matrix of thesis
/// eq. 51–53 with damping), each mode's eigenvalue found by Newton's method on `(x, λ)` with
/// `x_r = 1`, started from the uncoupled `λᵣ = ωᵣ(−ζᵣ + i√(1 − ζᵣ²))`. `None` (the caller
/// falls back to the 12×12 eigenvalues) unless every mode converges (relative step ≤ 1e-7,
/// leaving ~1e-14 by quadratic convergence) to an underdamped eigenvalue whose shape is dominated by its own mode (`|x_s| ≤ 1`) and the
/// six eigenvalues are distinct. `d` is `ΦᵀCΦ` ([`Projection::modal_damping`]).
pub fn newton_ratios(d: &Mat6, eigenvalues: &[f64; 6]) -> Option<[f64; 6]> {
    newton_modes(d, eigenvalues).map(|m| m.map(|(l, _)| -l.re / l.norm()))
}

/// A damped eigenpair `(λ, x)` of `(λ²I + λD + Ω²)x = 0`, x in modal coordinates.
pub type DampedMode = (Complex<f64>, [Complex<f64>; 6]);

/// The damped eigenpairs `(λᵣ, xᵣ)` (Im λ > 0, `xᵣ` in modal coordinates with `x_r = 1`) that
/// [`newton_ratios`] finds, or `None` where it falls back.
pub fn newton_modes(d: &Mat6, eigenvalues: &[f64; 6]) -> Option<[DampedMode; 6]> {
    let rows: [[f64; 6]; 6] = std::array::from_fn(|i| std::array::from_fn(|j| d[(i, j)]));
    let mut found: [DampedMode; 6] = [(Complex::new(0.0, 0.0), [Complex::new(0.0, 0.0); 6]); 6];
    for r in 0..6 {
        let w = eigenvalues[r].max(0.0).sqrt();
        let z = d[(r, r)] / (2.0 * w);
        if z.is_nan() || z >= 1.0 {
            return None;
        }
        // Start from the perturbation solution (module doc): first-order shape, second-order
        // eigenvalue, so Newton begins with errors of O(mixing²) and needs two or three steps.
        let lambda0 = Complex::new(-z * w, w * (1.0 - z * z).sqrt());
        let mut x = [Complex::new(0.0, 0.0); 6];
        x[r] = Complex::new(1.0, 0.0);
        let mut sum = Complex::new(0.0, 0.0);
        for s in (0..6).filter(|&s| s != r) {
            let ps = lambda0 * lambda0 + lambda0 * d[(s, s)] + eigenvalues[s];
            x[s] = -lambda0 * d[(s, r)] / ps;
            sum += d[(r, s)] * d[(r, s)] / ps;
        }
        let mut lambda = lambda0 + lambda0 * lambda0 * sum / (lambda0 * 2.0 + d[(r, r)]);
        let mut converged = false;
        for _ in 0..NEWTON_MAX_ITERATIONS {
            let step = newton_step(&rows, eigenvalues, r, lambda, &x)?;
            lambda += step[r];
            let mut dx = 0.0_f64;
            for s in (0..6).filter(|&s| s != r) {
                x[s] += step[s];
                dx = dx.max(step[s].norm());
            }
            // Quadratic convergence: after a relative step of 1e-7 the error left is of the
            // order of 1e-14, rounding, so a further step would change nothing.
            if step[r].norm() <= 1e-7 * lambda.norm() && dx <= 1e-7 {
                converged = true;
                break;
            }
        }
        let own = x.iter().all(|v| v.norm() <= 1.0 + 1e-12);
        if !converged || !own || lambda.im.is_nan() || lambda.im <= 0.0 {
            return None;
        }
        found[r] = (lambda, x);
    }
    for r in 0..6 {
        for s in 0..r {
            if (found[r].0 - found[s].0).norm() <= 1e-8 * found[r].0.norm() {
                return None;
            }
        }
    }
    Some(found)
}

/// One Newton step for mode `r`: solves `J δ = −Q(λ) x`, where `J` is `Q(λ) = λ² I + λ D + Ω²`
/// with column r replaced by `Q′(λ) x = (2λ I + D) x` (`x_r = 1` fixed, `δ_r` the step of λ),
/// by the FRF's pivoted elimination ([`crate::numerics::complex_solve::solve_columns`]). `None` on an exactly zero
/// pivot or a non-finite step.
#[inline]
fn newton_step(
    d: &[[f64; 6]; 6],
    eigenvalues: &[f64; 6],
    r: usize,
    lambda: Complex<f64>,
    x: &[Complex<f64>; 6],
) -> Option<[Complex<f64>; 6]> {
    let mut q = crate::numerics::complex_solve::CMat6::from_fn(|i, j| lambda * d[i][j]);
    for i in 0..6 {
        q[(i, i)] += lambda * lambda + eigenvalues[i];
    }
    let f: [Complex<f64>; 6] =
        std::array::from_fn(|i| -(0..6).map(|j| q[(i, j)] * x[j]).sum::<Complex<f64>>());
    for i in 0..6 {
        q[(i, r)] = lambda * 2.0 * x[i] + (0..6).map(|j| x[j] * d[i][j]).sum::<Complex<f64>>();
    }
    let [step] = crate::numerics::complex_solve::solve_columns(&q, [f])?;
    Some(step)
}
