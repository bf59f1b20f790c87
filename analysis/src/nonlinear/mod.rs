//! Nonlinear transfer functions (thesis §4.2.3, §4.3.5). (being written)
pub mod model;
use crate::{AnalysisError, Control, InputError, Report};
pub fn run_report(_input: &serde_json::Value, _ctl: &dyn Control) -> Result<Report, AnalysisError> {
    Err(InputError::new("/kind", "nonlinear_transmissibility is not available yet").into())
}
