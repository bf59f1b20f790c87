//! Nonlinear transfer functions (thesis §4.2.3, §4.3.5; DESIGN.md analysis 4): steady-state
//! response of the NSM isolator (1 DOF) and of the cabin with NSMs as the vertical elements of
//! its mounts (6 DOF) to harmonic base motion, by time integration (this crate's
//! [`time_domain`]) or by continuation (part B's `continuation`, when present).
pub mod continuation;
pub mod model;
pub mod time_domain;

mod cabin6;
pub mod job;

pub use job::{run_report, validate};
pub use model::Cabin6;
