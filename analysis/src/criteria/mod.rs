//! Comfort criteria: the frequency weightings of ISO 2631 and ISO 6954. Pure numerics; the
//! response and approval kinds are built on top.

pub mod weighting;

pub use weighting::{wm_velocity_gain, Weighting};
