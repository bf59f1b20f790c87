//! Routers of the resources, one module each.

pub mod access;
pub mod excitation;
pub mod jobs;
pub mod report_html;
pub mod shares;
pub mod specs;
pub mod spectra;
