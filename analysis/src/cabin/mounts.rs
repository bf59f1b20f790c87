//! The validated mounts and named points; a mount's dynamic stiffness with its NSM's `k(0)`
//! added vertically, and its static stiffness with the NSM's main spring k1.

use nalgebra::Vector3;

use super::{DynamicTable, NsmParams};
use crate::dof::Mat3x6;

/// Stiffness of a mount, constant or tabulated over frequency.
#[derive(Debug, Clone, PartialEq)]
pub enum MountStiffness {
    /// `[kx, ky, kz]` [N/m], frequency independent.
    Constant([f64; 3]),
    /// Tabulated `k'(f)`, `η(f)`.
    Table(DynamicTable),
}

/// A validated mount.
#[derive(Debug, Clone, PartialEq)]
pub struct Mount {
    pub name: String,
    pub position_m: Vector3<f64>,
    /// `T = [I₃, −skew(p − cog)]`: mount deflection per cabin DOF.
    pub transform: Mat3x6,
    pub stiffness: MountStiffness,
    /// Viscous damping per axis, resolved from `damping_n_s_per_m` or `damping_ratio` [N·s/m].
    pub damping_n_s_per_m: [f64; 3],
    /// Constant hysteretic loss factor per axis (0 when none; tables carry their own).
    pub loss_factor: [f64; 3],
    pub nsm: Option<NsmParams>,
}

/// A validated named point.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    pub name: String,
    pub position_m: Vector3<f64>,
    /// `T = [I₃, −skew(p − cog)]`: translation of the point per cabin DOF.
    pub transform: Mat3x6,
}

impl Mount {
    /// Linear springs only (no NSM): `(k'(f), η(f), extrapolated)`.
    pub fn linear_stiffness_at(&self, f_hz: f64) -> ([f64; 3], [f64; 3], bool) {
        match &self.stiffness {
            MountStiffness::Constant(k) => (*k, self.loss_factor, false),
            MountStiffness::Table(t) => {
                let (k, eta, extra) = t.at(f_hz);
                (k, eta, extra)
            }
        }
    }

    /// Dynamic stiffness with an NSM's `k(0)` added vertically: `(k'(f), η(f), extrapolated)`.
    /// The loss factor acts on the linear springs only (the NSM is a steel mechanism), so the
    /// returned vertical η is scaled to give the same hysteretic part `k_lin η`.
    pub fn stiffness_at(&self, f_hz: f64) -> ([f64; 3], [f64; 3], bool) {
        let (mut k, mut eta, extra) = self.linear_stiffness_at(f_hz);
        if let Some(nsm) = &self.nsm {
            let k_lin = k[2];
            k[2] += nsm.stiffness_at_zero_n_per_m();
            eta[2] = if k[2] != 0.0 {
                eta[2] * k_lin / k[2]
            } else {
                0.0
            };
        }
        (k, eta, extra)
    }

    /// Static stiffness: linear springs at `f_hz`, an NSM by its main spring k1.
    pub fn static_stiffness(&self, f_hz: f64) -> [f64; 3] {
        let (mut k, _, _) = self.linear_stiffness_at(f_hz);
        if let Some(nsm) = &self.nsm {
            k[2] += nsm.main_stiffness_n_per_m;
        }
        k
    }
}
