//! (being written)
use crate::{AnalysisError, Control, InputError, Report};
pub fn run_report(_input: &serde_json::Value, _ctl: &dyn Control) -> Result<Report, AnalysisError> {
    Err(InputError::new("/kind", "transmissibility is not available yet").into())
}
