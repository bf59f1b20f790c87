//! The cabin specification and its validated model: a rigid body on mounts.
//!
//! "Parse, don't validate": [`Cabin::from_json`] is the only way to build a [`Cabin`], and it
//! checks every rule once, naming the field (JSON pointer) and the rule. The analyses take a
//! `&Cabin` and never re-check.
//!
//! Model (thesis §2.1.4, docs/design.md): 6 DOF about the CoG in deck axes. A mount at
//! `r = p − cog` deflects `u = T q`, `T = [I₃, −skew(r)]`; it is three independent springs
//! (and dampers) along the deck axes, so `K = Σ Tᵀ diag(k) T`, `C = Σ Tᵀ diag(c) T`.
//!
//! The parts: `spec` the serde shapes ([`CabinSpec`] and friends), `parse` the validation
//! that builds a [`Cabin`], `mounts` the validated mounts and points (with their NSM's
//! contribution), `dynamic` the frequency-dependent mount tables ([`DynamicTable`]), and
//! `matrices` the mass, stiffness and damping matrices. `Cabin` is defined here so that its fields stay private to
//! this module (and so to its parser) while every part reads them.

use nalgebra::{Matrix3, Vector3};

use crate::dof::DOF_NAMES;

pub mod bounds;
mod dynamic;
mod matrices;
mod mounts;
mod parse;
mod spec;

pub use dynamic::DynamicTable;
pub use mounts::{Mount, MountStiffness, NamedPoint};
pub use spec::{
    CabinSpec, DynamicStiffnessSpec, InertiaConvention, InertiaSpec, MountSpec, NsmParams, PerAxis,
    PointSpec,
};

/// A validated cabin: only [`Cabin::from_json`] builds one, and its fields are read through
/// the accessors of the same names, so a `Cabin` stays what was validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Cabin {
    name: Option<String>,
    mass_kg: f64,
    cog_m: Vector3<f64>,
    /// Inertia tensor about the CoG in deck axes (off-diagonals = −products) [kg·m²].
    inertia_kg_m2: Matrix3<f64>,
    mounts: Vec<Mount>,
    points: Vec<NamedPoint>,
    reference_frequency_hz: Option<f64>,
    modal_damping_ratio: Option<f64>,
    /// Notes for the report (e.g. extrapolated mount data at the reference frequency).
    warnings: Vec<String>,
}

impl Cabin {
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// Total mass [kg], > 0.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Centre of gravity in deck axes [m].
    pub fn cog_m(&self) -> Vector3<f64> {
        self.cog_m
    }

    /// Inertia tensor about the CoG in deck axes (off-diagonals = −products) [kg·m²];
    /// positive definite.
    pub fn inertia_kg_m2(&self) -> Matrix3<f64> {
        self.inertia_kg_m2
    }

    /// At least one mount, names unique.
    pub fn mounts(&self) -> &[Mount] {
        &self.mounts
    }

    pub fn points(&self) -> &[NamedPoint] {
        &self.points
    }

    pub fn reference_frequency_hz(&self) -> Option<f64> {
        self.reference_frequency_hz
    }

    /// Classical modal damping ratio in [0, 1), if given.
    pub fn modal_damping_ratio(&self) -> Option<f64> {
        self.modal_damping_ratio
    }

    /// Notes for the report (e.g. extrapolated mount data at the reference frequency).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
}

/// Names the DOF with the largest entry of `v` (by magnitude).
pub fn dominant_dof_name(v: &[f64; 6]) -> &'static str {
    let mut best = 0;
    for i in 1..6 {
        if v[i].abs() > v[best].abs() {
            best = i;
        }
    }
    DOF_NAMES[best]
}
