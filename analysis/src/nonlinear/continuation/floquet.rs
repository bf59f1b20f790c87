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

use super::hb::{omega_of, HbSystem};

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
    pub(crate) fn monodromy(&self, sys: &HbSystem, u: &[f64]) -> Option<Vec<f64>> {
        let nd = self.nd;
        let ns = 2 * nd;
        let nx = sys.nx();
        let omega = omega_of(u[nx]);
        let period_s = std::f64::consts::TAU / omega;
        let coefs = sys.all_element_coefficients(u);
        let mut buf = Vec::new();
        // Fastest linearised frequency along the orbit (Gershgorin bound on M⁻¹K_t).
        let mut kmax = vec![0.0_f64; sys.elements.len()];
        for (e, (el, ce)) in sys.elements.iter().zip(&coefs).enumerate() {
            sys.synthesize(ce, 64, &mut buf);
            for &y in &buf {
                let (_, k) = el.force_stiffness(y)?;
                kmax[e] = kmax[e].max(k.abs());
            }
        }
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
        // Element stiffness at the RK4 stage times t = m T / (2·steps).
        let nstage = 2 * steps;
        let mut kappa: Vec<Vec<f64>> = Vec::with_capacity(sys.elements.len());
        for (el, ce) in sys.elements.iter().zip(&coefs) {
            sys.synthesize(ce, nstage, &mut buf);
            let mut ks = Vec::with_capacity(nstage);
            for &y in &buf {
                ks.push(el.force_stiffness(y)?.1);
            }
            kappa.push(ks);
        }
        let h = period_s / steps as f64;
        let mut x = vec![0.0; ns * ns];
        for i in 0..ns {
            x[i * ns + i] = 1.0;
        }
        let mut k1 = vec![0.0; ns * ns];
        let mut k2 = vec![0.0; ns * ns];
        let mut k3 = vec![0.0; ns * ns];
        let mut k4 = vec![0.0; ns * ns];
        let mut tmp = vec![0.0; ns * ns];
        let mut ty = vec![0.0; ns];
        for s in 0..steps {
            let (m0, m1, m2) = (2 * s, 2 * s + 1, (2 * s + 2) % nstage);
            self.rhs(sys, &kappa, m0, &x, &mut k1, &mut ty);
            axpy_into(&mut tmp, &x, 0.5 * h, &k1);
            self.rhs(sys, &kappa, m1, &tmp, &mut k2, &mut ty);
            axpy_into(&mut tmp, &x, 0.5 * h, &k2);
            self.rhs(sys, &kappa, m1, &tmp, &mut k3, &mut ty);
            axpy_into(&mut tmp, &x, h, &k3);
            self.rhs(sys, &kappa, m2, &tmp, &mut k4, &mut ty);
            for idx in 0..ns * ns {
                x[idx] += h / 6.0 * (k1[idx] + 2.0 * (k2[idx] + k3[idx]) + k4[idx]);
            }
        }
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    /// `dX/dt` of the variational equation for the state matrix `X = [Y; V]`.
    fn rhs(
        &self,
        sys: &HbSystem,
        kappa: &[Vec<f64>],
        stage: usize,
        x: &[f64],
        dx: &mut [f64],
        ty: &mut [f64],
    ) {
        let nd = self.nd;
        let ns = 2 * nd;
        let (y, v) = x.split_at(nd * ns);
        let (dy, dv) = dx.split_at_mut(nd * ns);
        dy.copy_from_slice(v);
        for i in 0..nd {
            let row = &mut dv[i * ns..(i + 1) * ns];
            row.fill(0.0);
            for l in 0..nd {
                let (mk, mc) = (self.minv_k[i * nd + l], self.minv_c[i * nd + l]);
                let (yl, vl) = (&y[l * ns..(l + 1) * ns], &v[l * ns..(l + 1) * ns]);
                if mk != 0.0 || mc != 0.0 {
                    for c in 0..ns {
                        row[c] -= mk * yl[c] + mc * vl[c];
                    }
                }
            }
        }
        for (e, el) in sys.elements.iter().enumerate() {
            // tᵀ Y (a row of ns), then dV −= w κ (tᵀ Y).
            ty.fill(0.0);
            for (l, &tl) in el.t.iter().enumerate() {
                if tl != 0.0 {
                    for c in 0..ns {
                        ty[c] += tl * y[l * ns + c];
                    }
                }
            }
            let ke = kappa[e][stage];
            for i in 0..nd {
                let f = self.w[e][i] * ke;
                if f != 0.0 {
                    for c in 0..ns {
                        dv[i * ns + c] -= f * ty[c];
                    }
                }
            }
        }
    }

    /// Largest Floquet multiplier modulus; `None` if the orbit leaves the domain or the
    /// eigenvalues are not finite.
    pub(crate) fn max_multiplier(&self, sys: &HbSystem, u: &[f64]) -> Option<f64> {
        let phi = self.monodromy(sys, u)?;
        let ns = 2 * self.nd;
        let r = if ns == 2 {
            let tr = phi[0] + phi[3];
            let det = phi[0] * phi[3] - phi[1] * phi[2];
            let disc = 0.25 * tr * tr - det;
            if disc >= 0.0 {
                let sq = disc.sqrt();
                (0.5 * tr + sq).abs().max((0.5 * tr - sq).abs())
            } else {
                det.abs().sqrt()
            }
        } else {
            let m = DMatrix::from_row_slice(ns, ns, &phi);
            m.complex_eigenvalues()
                .iter()
                .fold(0.0_f64, |acc, z| acc.max(z.norm()))
        };
        r.is_finite().then_some(r)
    }
}

/// `out = x + a·k`.
fn axpy_into(out: &mut [f64], x: &[f64], a: f64, k: &[f64]) {
    for ((o, &xi), &ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + a * ki;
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
            let phi = fl.monodromy(&sys, &u).unwrap();
            let period = 1.0 / 0.7;
            let det = phi[0] * phi[3] - phi[1] * phi[2];
            let exact = (-c / m * period).exp();
            assert!(((det - exact) / exact).abs() < 1e-5, "det {det} vs {exact}");
            if k3 == 0.0 {
                let mu = fl.max_multiplier(&sys, &u).unwrap();
                let zeta_w0 = c / (2.0 * m);
                let exact = (-zeta_w0 * period).exp();
                assert!(((mu - exact) / exact).abs() < 1e-5, "{mu} vs {exact}");
            }
        }
    }
}
