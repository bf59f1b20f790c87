//! Nonlinear transfer functions (thesis §4.2.3, §4.3.5): steady-state response of the NSM
//! isolator (1 DOF) and of the cabin with NSMs as the vertical elements of its mounts (6 DOF)
//! to harmonic base motion, by time integration ([`time_domain`]) or by continuation
//! ([`continuation`]). The `nonlinear_transmissibility` kind built on them is
//! `crate::kinds::nonlinear`.
pub mod continuation;
pub mod model;
pub mod time_domain;

mod cabin6;

pub use model::Cabin6;
