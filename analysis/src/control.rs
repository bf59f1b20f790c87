//! Progress and cancellation, passed into long analyses.
//!
//! The queue implements this over the job row; tests and the CLI use [`NoControl`]. An
//! analysis reports progress per frequency point and checks `is_cancelled` between points,
//! so a cancelled job stops within one point.

/// Progress sink and cancellation flag of one running analysis.
pub trait Control: Sync {
    /// Fraction done, 0–1, monotone. Cheap to call; the implementor rate-limits writes.
    fn progress(&self, _fraction: f64) {}
    /// True once the caller wants the analysis to stop ([`crate::AnalysisError::Cancelled`]).
    fn is_cancelled(&self) -> bool {
        false
    }
}

/// No progress reporting, never cancelled.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoControl;

impl Control for NoControl {}
