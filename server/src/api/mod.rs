//! Routers of the resources, one module each.

pub mod excitation;
pub mod jobs;
pub mod specs;
pub mod spectra;
