//! deckvib's engineering core: the rigid cabin on its mounts and everything computed from it.
//!
//! Pure by construction: no I/O, no async, no database, no HTTP. Every analysis is a function
//! `input JSON -> Report` (see [`run`]), deterministic bit for bit, so reports can be cached
//! by [`report::input_hash`] and tests can compare exact numbers.
//!
//! Conventions: SI units, unit in the field name; DOF order
//! `[surge x, sway y, heave z, roll rx, pitch ry, yaw rz]` about the CoG in deck axes
//! (x forward, y port, z up); harmonic convention `e^{+iΩt}` so a phase lag is negative.

pub mod cabin;
pub mod control;
pub mod criteria;
pub mod dof;
pub mod error;
pub mod excitation;
pub mod frf;
pub mod grid;
pub mod kinds;
pub mod modal;
pub mod nonlinear;
pub mod nsm;
pub mod numerics;
pub mod plot;
pub mod report;
pub mod response;
pub mod restoring;
pub mod run;
pub mod spectra;
pub mod stats;
pub mod vessel;

pub use control::{Control, NoControl};
pub use error::{AnalysisError, FieldError, InputError};
pub use kinds::{AnalysisKind, Kind, KindResult, Reference};
pub use plot::Plot;
pub use run::{present_to_json, run, run_json, validate, Report, ReportJson};

/// Standard gravity [m/s²] (ISO 80000-3), used for all static deflections.
pub const STANDARD_GRAVITY_M_PER_S2: f64 = 9.80665;
