//! Stability of a harmonic-balance solution by its Floquet multipliers: the monodromy matrix
//! of the variational equation integrated over one period along the HB orbit.
//!
//! Variational equation of `M ÿ + C ẏ + K y + Σ t_e F_e(t_eᵀ y) = f(t)` about the periodic
//! `y*(t)`: `M δÿ + C δẏ + (K + Σ t_e t_eᵀ F_e'(t_eᵀ y*(t))) δy = 0`, state `(δy, δẏ)`,
//! `Φ(0) = I`, multipliers `μ = eig Φ(T)`; the orbit is asymptotically stable iff every
//! `|μ| < 1` (Nayfeh & Balachandran, *Applied Nonlinear Dynamics*, 1995, §3.4 / §7.1).
//! Chosen over Hill's method because the HB eigenproblem of size `2·ndof·(2H+1)` costs far
//! more than `ndof` monodromy columns over one period, and needs no sorting of spurious
//! eigenvalues. Integrator: classical RK4 with a step count tied to the fastest linearised
//! natural frequency along the orbit (Gershgorin bound), at least `min_steps` per period.
//! Liouville's formula `det Φ(T) = exp(−tr(M⁻¹C) T)` checks it (unit test).

use nalgebra::DMatrix;

use crate::numerics::monodromy::{rk4_dynamic, rk4_fixed};

use super::hb::{omega_of, HbSystem, Workspace};

/// Precomputed `M⁻¹K`, `M⁻¹C`, `M⁻¹ t_e` of one system.
#[derive(Debug, Clone)]
pub(crate) struct Floquet {
    nd: usize,
    minv_k: Vec<f64>,
    minv_c: Vec<f64>,
    w: Vec<Vec<f64>>,
    min_steps: usize,
    steps_per_natural_period: usize,
    max_steps: usize,
}

impl Floquet {
    /// `None` when M is singular.
    pub(crate) fn new(
        sys: &HbSystem,
        min_steps: usize,
        steps_per_natural_period: usize,
        max_steps: usize,
    ) -> Option<Self> {
        let nd = sys.ndof;
        let m = DMatrix::from_row_slice(nd, nd, &sys.mass);
        let minv = m.try_inverse()?;
        let prod = |a: &[f64]| {
            let b = &minv * DMatrix::from_row_slice(nd, nd, a);
            (0..nd * nd)
                .map(|k| b[(k / nd, k % nd)])
                .collect::<Vec<_>>()
        };
        let w = sys
            .elements
            .iter()
            .map(|e| {
                (0..nd)
                    .map(|i| (0..nd).map(|l| minv[(i, l)] * e.t[l]).sum())
                    .collect()
            })
            .collect();
        Some(Self {
            nd,
            minv_k: prod(&sys.stiffness),
            minv_c: prod(&sys.damping),
            w,
            min_steps: min_steps.max(8),
            steps_per_natural_period: steps_per_natural_period.max(8),
            max_steps: max_steps.max(min_steps),
        })
    }

    /// Monodromy matrix `Φ(T)` (row-major `2nd×2nd`, state `(δy, δẏ)`), or `None` when the
    /// orbit leaves the elements' domain.
    pub(crate) fn monodromy(
        &self,
        sys: &HbSystem,
        u: &[f64],
        ws: &mut Workspace,
    ) -> Option<Vec<f64>> {
        let nd = self.nd;
        let nx = sys.nx();
        let omega = omega_of(u[nx]);
        let period_s = std::f64::consts::TAU / omega;
        // Fastest linearised frequency along the orbit (Gershgorin bound on M⁻¹K_t, from the
        // tangent stiffness at the AFT samples) plus the damping rate bound.
        let kmax = sys.element_max_stiffness(u, ws)?;
        let mut w2 = 0.0_f64;
        let mut rate = 0.0_f64;
        for i in 0..nd {
            let mut row = (0..nd).map(|l| self.minv_k[i * nd + l].abs()).sum::<f64>();
            for (e, el) in sys.elements.iter().enumerate() {
                row += kmax[e] * self.w[e][i].abs() * el.t.iter().map(|t| t.abs()).sum::<f64>();
            }
            w2 = w2.max(row);
            rate = rate.max((0..nd).map(|l| self.minv_c[i * nd + l].abs()).sum::<f64>());
        }
        let omega_max = w2.sqrt() + rate;
        let wanted = (self.steps_per_natural_period as f64 * omega_max * period_s
            / std::f64::consts::TAU)
            .ceil();
        let steps = if wanted.is_finite() {
            (wanted as usize).clamp(self.min_steps, self.max_steps)
        } else {
            self.max_steps
        };
        // K_eff(t) = M⁻¹(K + Σ t_e t_eᵀ k_e(t)) at the RK4 stage times t = m T / (2·steps).
        let nstage = 2 * steps;
        let mut keff = vec![0.0; nstage * nd * nd];
        for blk in keff.chunks_exact_mut(nd * nd) {
            blk.copy_from_slice(&self.minv_k);
        }
        let mut buf = Vec::with_capacity(nstage);
        for (e, (el, ce)) in sys
            .elements
            .iter()
            .zip(sys.all_element_coefficients(u))
            .enumerate()
        {
            sys.synthesize(&ce, nstage, &mut buf);
            for (m, &y) in buf.iter().enumerate() {
                let k = el.stiffness(y)?;
                let blk = &mut keff[m * nd * nd..(m + 1) * nd * nd];
                for i in 0..nd {
                    let wi = self.w[e][i] * k;
                    if wi != 0.0 {
                        for (l, &tl) in el.t.iter().enumerate() {
                            blk[i * nd + l] += wi * tl;
                        }
                    }
                }
            }
        }
        let h = period_s / steps as f64;
        let phi = match nd {
            1 => rk4_fixed::<1, 2>(&keff, &self.minv_c, h, steps),
            6 => rk4_fixed::<6, 12>(&keff, &self.minv_c, h, steps),
            _ => rk4_dynamic(nd, &keff, &self.minv_c, h, steps),
        };
        phi.iter().all(|v| v.is_finite()).then_some(phi)
    }

    /// The Floquet multiplier of largest modulus as `(re, |im|)`; `None` if the orbit leaves
    /// the domain or the eigenvalues are not finite.
    pub(crate) fn max_multiplier(
        &self,
        sys: &HbSystem,
        u: &[f64],
        ws: &mut Workspace,
    ) -> Option<(f64, f64)> {
        let phi = self.monodromy(sys, u, ws)?;
        crate::numerics::monodromy::critical_multiplier(&phi, 2 * self.nd)
            .map(|(_, re, im)| (re, im))
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::nonlinear::continuation::hb::Element;
    use crate::nonlinear::model::DuffingSpring;

    /// Liouville: `det Φ(T) = exp(−(c/m) T)` for any orbit, and for the linear oscillator the
    /// multipliers are exactly `exp(λ T)` with `λ = −ζω₀ ± iω_d` (|μ| = exp(−ζω₀T)).
    /// Tolerance 1e-5: RK4 at 40 steps per natural period has a global error of a few 1e-6
    /// over one period (measured 2.4e-6); stability only needs |μ| vs 1 away from folds.
    #[test]
    fn monodromy_satisfies_liouville_and_the_linear_closed_form() {
        let (m, c, k) = (1000.0, 400.0, 4.0e4);
        for k3 in [0.0, 3.0e8] {
            let sys = HbSystem::new(
                1,
                5,
                32,
                vec![m],
                vec![c],
                vec![0.0],
                0,
                0.01,
                vec![Element {
                    t: vec![1.0],
                    law: Arc::new(DuffingSpring {
                        linear_stiffness_n_per_m: k,
                        cubic_stiffness_n_per_m3: k3,
                    }),
                    stroke_limit_m: f64::INFINITY,
                    end_stop: None,
                }],
                256,
            );
            let fl = Floquet::new(&sys, 64, 40, 20_000).unwrap();
            let mut u = vec![0.0; sys.nx() + 1];
            u[1] = 2.0;
            u[2] = -1.0;
            u[5] = 0.1;
            u[sys.nx()] = 0.7_f64.ln();
            let mut ws = sys.workspace();
            let phi = fl.monodromy(&sys, &u, &mut ws).unwrap();
            let period = 1.0 / 0.7;
            let det = phi[0] * phi[3] - phi[1] * phi[2];
            let exact = (-c / m * period).exp();
            assert!(((det - exact) / exact).abs() < 1e-5, "det {det} vs {exact}");
            if k3 == 0.0 {
                let (re, im) = fl.max_multiplier(&sys, &u, &mut ws).unwrap();
                let mu = re.hypot(im);
                let zeta_w0 = c / (2.0 * m);
                let exact = (-zeta_w0 * period).exp();
                assert!(((mu - exact) / exact).abs() < 1e-5, "{mu} vs {exact}");
            }
        }
    }

    /// The heap-matrix integrator (any DOF count) reproduces the fixed-size one.
    #[test]
    fn dynamic_and_fixed_integrators_agree() {
        let nd = 2;
        let steps = 50;
        let keff: Vec<f64> = (0..2 * steps)
            .flat_map(|m| {
                let k = 40.0 + 10.0 * (m as f64 * 0.1).sin();
                [k, -3.0, -3.0, 25.0]
            })
            .collect();
        let mc = [0.4, 0.05, 0.05, 0.3];
        let a = rk4_dynamic(nd, &keff, &mc, 0.01, steps);
        let b = rk4_fixed::<2, 4>(&keff, &mc, 0.01, steps);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-13 * (1.0 + y.abs()));
        }
    }
}
