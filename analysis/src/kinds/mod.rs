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
    /// The kind's numbers: its JSON is the report's `result`, byte for byte (the report's
    /// writer serialises it from here, see [`crate::run::present_to_json`]).
    type Output: Serialize + Sync;
    /// Parses and validates the submitted JSON; every error names its JSON pointer.
    fn parse(input: &serde_json::Value) -> Result<Self::Input, InputError>;
    /// Computes the numbers. Pure and deterministic; reports progress and honours
    /// cancellation through `ctl`.
    fn compute(input: &Self::Input, ctl: &dyn Control) -> Result<Self::Output, AnalysisError>;
    /// Summary, plots and warnings from the input and the numbers.
    fn present(input: &Self::Input, output: &Self::Output) -> Presentation;
    /// The report's `result` as JSON: `serde_json::to_vec(output)`. A kind whose result is
    /// large may write it in parts on rayon threads; the bytes stay the same (a test holds
    /// every kind to the derived serialisation).
    fn result_json(output: &Self::Output) -> Vec<u8> {
        serde_json::to_vec(output).expect("a kind's result always serialises")
    }
}

/// Appends `v` as compact JSON, as `serde_json::to_vec` writes it.
pub(crate) fn put_json<T: Serialize + ?Sized>(out: &mut Vec<u8>, v: &T) {
    serde_json::to_writer(out, v).expect("report fields always serialise");
}
