//! Builds the 6-DOF nonlinear model ([`Cabin6`]) from a validated [`Cabin`] (thesis §4.3:
//! the NSM acts in heave at each mount; horizontal springs stay linear).

use std::sync::Arc;

use super::model::{Cabin6, EndStop, VerticalElement};
use crate::cabin::Cabin;
use crate::dof::{Mat6, Vec6};
use crate::nsm::SpringPreloadedNsm;

impl Cabin6 {
    /// The cabin with every mount's `nsm` as a nonlinear vertical element, stroke limit 0.95 L,
    /// no end stops.
    pub fn from_cabin(cabin: &Cabin) -> Cabin6 {
        Cabin6::from_cabin_with(cabin, super::model::DEFAULT_STROKE_LIMIT_RATIO, None)
    }

    /// As [`Cabin6::from_cabin`] with the stroke limit `stroke_limit_ratio · L` per mount and
    /// optional end stops at every NSM mount.
    ///
    /// - `linear_stiffness` = `K` without the NSMs (their force is added by the solver:
    ///   `Σ t_z F(t_z·(q − q_b))`, t_z = row z of the mount's `T`);
    /// - `damping` = the mounts' viscous `C`, plus the cabin's classical modal damping
    ///   `M Φ diag(2ζω) Φᵀ M` on the linearised (k(0)) modes when it asks for it, as the
    ///   linear transfer functions do, so both analyses see the same damping.
    pub fn from_cabin_with(
        cabin: &Cabin,
        stroke_limit_ratio: f64,
        end_stop: Option<EndStop>,
    ) -> Cabin6 {
        let mass = cabin.mass_matrix();
        let mut damping = cabin.damping_matrix();
        if let Some(zeta) = cabin.modal_damping_ratio().filter(|z| *z > 0.0) {
            if let Ok(sol) = crate::modal::solve(&mass, &cabin.stiffness_matrix()) {
                let mut d = Mat6::zeros();
                for i in 0..6 {
                    d[(i, i)] = 2.0 * zeta * sol.eigenvalues[i].max(0.0).sqrt();
                }
                let mp = mass * sol.shapes;
                damping += mp * d * mp.transpose();
            }
        }
        let vertical_elements = cabin
            .mounts()
            .iter()
            .filter_map(|m| {
                let p = m.nsm.as_ref()?;
                let t_z: Vec6 = m.transform.row(2).transpose();
                Some(VerticalElement {
                    mount_name: m.name.clone(),
                    t_z,
                    element: Arc::new(SpringPreloadedNsm::from(p)),
                    stroke_limit_m: stroke_limit_ratio * p.bar_length_m,
                    end_stop,
                })
            })
            .collect();
        Cabin6 {
            mass,
            damping,
            linear_stiffness: cabin.stiffness_matrix_without_nsm(),
            vertical_elements,
            points: cabin
                .points()
                .iter()
                .map(|p| (p.name.clone(), p.transform))
                .collect(),
        }
    }

    /// Stiffness linearised about the loaded position: `K_lin + Σ k_e(0) t_z t_zᵀ`.
    pub fn stiffness_at_zero(&self) -> Mat6 {
        let mut k = self.linear_stiffness;
        for e in &self.vertical_elements {
            k += (e.t_z * e.t_z.transpose()) * e.element.stiffness_n_per_m(0.0).unwrap_or(0.0);
        }
        k
    }
}
