//! The cabin's matrices: mass, stiffness `K = Σ Tᵀ diag(k) T` (with and without the NSMs,
//! and for the statics), damping; and the scaled copies of the robustness studies.

use super::{Cabin, Mount, MountStiffness};
use crate::dof::{Mat6, Vec6};

impl Cabin {
    /// `M = diag(m, m, m, J)` about the CoG (thesis eq. 44, 48).
    pub fn mass_matrix(&self) -> Mat6 {
        let mut m = Mat6::zeros();
        for i in 0..3 {
            m[(i, i)] = self.mass_kg;
        }
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.inertia_kg_m2);
        m
    }

    /// Frequency at which the modal analysis evaluates the mounts [Hz] (frequency-dependent
    /// mounts only; constant mounts do not depend on it).
    pub fn modal_frequency_hz(&self) -> f64 {
        self.reference_frequency_hz.unwrap_or(1.0)
    }

    /// Linear stiffness at the reference frequency, NSM mounts by their `k(0)`:
    /// `K = Σ Tᵀ diag(k) T` (docs/design.md, Modal analysis).
    pub fn stiffness_matrix(&self) -> Mat6 {
        let f = self.modal_frequency_hz();
        self.assemble(|m| m.stiffness_at(f).0)
    }

    /// As [`Cabin::stiffness_matrix`] but without the NSM's contribution (the nonlinear
    /// analyses add the mechanism's force themselves).
    pub fn stiffness_matrix_without_nsm(&self) -> Mat6 {
        let f = self.modal_frequency_hz();
        self.assemble(|m| m.linear_stiffness_at(f).0)
    }

    /// Stiffness for the statics under gravity: an NSM mount carries its load on the main
    /// spring k1 alone (the mechanism is set to zero force at the loaded position).
    pub fn static_stiffness_matrix(&self) -> Mat6 {
        let f = self.modal_frequency_hz();
        self.assemble(|m| m.static_stiffness(f))
    }

    /// Viscous damping `C = Σ Tᵀ diag(c) T` (without modal damping).
    pub fn damping_matrix(&self) -> Mat6 {
        self.assemble(|m| m.damping_n_s_per_m)
    }

    /// `Σ Tᵀ diag(d(mount)) T`.
    pub fn assemble(&self, d: impl Fn(&Mount) -> [f64; 3]) -> Mat6 {
        let mut k = Mat6::zeros();
        for m in &self.mounts {
            let v = d(m);
            for (axis, &kd) in v.iter().enumerate() {
                if kd != 0.0 {
                    let t: Vec6 = m.transform.row(axis).transpose();
                    k += (t * t.transpose()) * kd;
                }
            }
        }
        k
    }

    /// A copy with each mount's stiffness scaled per axis by `factors[mount]` (robustness
    /// studies; damping is kept as it was resolved). For an NSM mount the vertical factor
    /// scales its tuned `k(0)` (linear spring plus mechanism, thesis eq. 72), not k1: the
    /// preload is set on installation, and ±20 % on k1 would swing k(0) through zero.
    pub fn with_stiffness_factors(&self, factors: &[[f64; 3]]) -> Cabin {
        let mut c = self.clone();
        for (m, f) in c.mounts.iter_mut().zip(factors) {
            let k0 = m.nsm.map_or(0.0, |n| n.stiffness_at_zero_n_per_m());
            // k_lin' + k0 = f (k_lin + k0) for an NSM mount, k_lin' = f k_lin otherwise.
            let scale = |k: &mut [f64; 3]| {
                k[0] *= f[0];
                k[1] *= f[1];
                k[2] = f[2] * (k[2] + k0) - k0;
            };
            match &mut m.stiffness {
                MountStiffness::Constant(k) => scale(k),
                MountStiffness::Table(t) => t.stiffness_n_per_m.iter_mut().for_each(scale),
            }
        }
        c
    }

    /// A copy carrying `factor` × its payload — mass and inertia scaled about the same CoG
    /// (the change spread as the cabin's mass is) — with each mount's vertical stiffness
    /// raised by `dkz_n_per_m[mount]` (an NSM mount's tangent at its new equilibrium less its
    /// k(0): the mechanism is re-evaluated at the sampled payload, not kept at its design).
    pub fn with_payload(&self, factor: f64, dkz_n_per_m: &[f64]) -> Cabin {
        let mut c = self.clone();
        c.mass_kg *= factor;
        c.inertia_kg_m2 *= factor;
        for (m, d) in c.mounts.iter_mut().zip(dkz_n_per_m) {
            match &mut m.stiffness {
                MountStiffness::Constant(k) => k[2] += d,
                MountStiffness::Table(t) => t.stiffness_n_per_m.iter_mut().for_each(|k| k[2] += d),
            }
        }
        c
    }

    /// Whether any mount has a negative-stiffness mechanism.
    pub fn has_nsm_mounts(&self) -> bool {
        self.mounts.iter().any(|m| m.nsm.is_some())
    }

    /// Whether any mount's stiffness depends on frequency.
    pub fn has_dynamic_mounts(&self) -> bool {
        self.mounts
            .iter()
            .any(|m| matches!(m.stiffness, MountStiffness::Table(_)))
    }
}
