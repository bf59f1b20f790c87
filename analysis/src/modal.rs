//! (being written)
use crate::{InputError, Report};
pub fn run_report(_input: &serde_json::Value) -> Result<Report, InputError> {
    Err(InputError::new("/kind", "modal analysis is not available yet"))
}
