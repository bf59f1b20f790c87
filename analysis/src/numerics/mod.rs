//! Numerical methods that know nothing of cabins or isolators: a leaf of the module graph, so
//! every solver above it can share them.
pub mod complex_solve;
pub mod dopri5;
pub mod eigen;
pub mod monodromy;
pub mod peak;

pub use dopri5::{Dense, Dopri5, ForcedSystem, StepFailure};
