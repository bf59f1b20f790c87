//! One analysis kind = one module behind [`AnalysisKind`].
//!
//! A kind parses its input into a validated value (the only place input is checked, so the
//! service, the queue and the CLI reject the same inputs), computes its numbers from that
//! value, and presents them (summary, plots, warnings). `crate::run` dispatches through this
//! trait; adding a kind means one module here and one registration line.
//!
//! Module graph: `kinds` may import the numerics modules (`cabin`, `modal`, `frf`, `nsm`,
//! `nonlinear`, …) and `plot`; the numerics modules never import `kinds`, `plot` or `report`.

pub mod approval_check;
pub mod modal;
pub mod nonlinear;
pub mod nsm_sizing;
pub mod response;
pub mod transmissibility;

use serde::Serialize;

use crate::plot::Plot;
use crate::{AnalysisError, Control, InputError, Kind};

/// What a kind shows besides its numbers.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Presentation {
    /// One paragraph an engineer reads first.
    pub summary: String,
    /// Vega-Lite v5 specifications with their data inline.
    pub plots: Vec<Plot>,
    /// What the numbers depend on: non-convergence, extrapolated mount data, coupling…
    pub warnings: Vec<String>,
}

/// One analysis kind.
pub trait AnalysisKind {
    /// The kind's name in the API.
    const KIND: Kind;
    /// The validated input: only [`AnalysisKind::parse`] builds one, so `compute` never
    /// re-checks.
    type Input: Send + Sync;
    /// The kind's numbers (`result` of the report).
    type Output: Serialize;
    /// Parses and validates the submitted JSON; every error names its JSON pointer.
    fn parse(input: &serde_json::Value) -> Result<Self::Input, InputError>;
    /// Computes the numbers. Pure and deterministic; reports progress and honours
    /// cancellation through `ctl`.
    fn compute(input: &Self::Input, ctl: &dyn Control) -> Result<Self::Output, AnalysisError>;
    /// Summary, plots and warnings from the input and the numbers.
    fn present(input: &Self::Input, output: &Self::Output) -> Presentation;
}
