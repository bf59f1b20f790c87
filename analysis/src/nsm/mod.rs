//! Negative stiffness mechanism (thesis §4.1): force law, sizing. (being written)
use crate::{AnalysisError, Control, InputError, Report};
pub fn run_report(_input: &serde_json::Value, _ctl: &dyn Control) -> Result<Report, AnalysisError> {
    Err(InputError::new("/kind", "nsm_sizing is not available yet").into())
}
