//! One entry point for every analysis kind: `run(kind, input, control) -> Report`.
//! The CLI (`deckvib-worker analyze`) and the job queue both call exactly this.
//!
//! Every kind is registered once in the `registry!` invocation below; that one line gives its
//! `validate` and `run` arms and its [`KindResult`] variant.

use serde::Serialize;
use serde_json::Value;

use crate::kinds::{self, AnalysisKind, Presentation};
use crate::plot::Plot;
use crate::{AnalysisError, Control, InputError};

pub use crate::kind::Kind;

/// A finished analysis: what the queue stores and `GET /jobs/{id}/report` returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Report {
    /// Analysis kind, e.g. `modal`.
    pub kind: Kind,
    /// SHA-256 (hex) of the kind and the canonical JSON of the input: equal inputs, equal hash.
    pub input_hash: String,
    /// One paragraph an engineer reads first.
    pub summary: String,
    /// The kind's numbers; which ones `kind` says.
    pub result: KindResult,
    /// Vega-Lite v5 specifications with their data inline.
    pub plots: Vec<Plot>,
    /// What the numbers depend on: non-convergence, extrapolated mount data, coupling…
    pub warnings: Vec<String>,
}

/// The error for a kind this build names but cannot run ([`is_available`] is false).
fn unavailable(kind: Kind) -> InputError {
    InputError::new(
        "/kind",
        format!(
            "analysis kind `{}` is not available in this version",
            kind.as_str()
        ),
    )
}

/// The one place a report gets its `kind` and `input_hash`.
fn assemble(kind: Kind, input: &Value, p: Presentation, result: KindResult) -> Report {
    Report {
        kind,
        input_hash: crate::report::input_hash(kind.as_str(), input),
        summary: p.summary,
        result,
        plots: p.plots,
        warnings: p.warnings,
    }
}

/// Parse, compute, present: every trait kind runs through here.
fn run_kind<K: AnalysisKind>(
    input: &Value,
    ctl: &dyn Control,
    wrap: impl FnOnce(K::Output) -> KindResult,
) -> Result<Report, AnalysisError> {
    let parsed = K::parse(input)?;
    let output = K::compute(&parsed, ctl)?;
    let presentation = K::present(&parsed, &output);
    Ok(assemble(K::KIND, input, presentation, wrap(output)))
}

/// A finished analysis as the queue stores it: the report's JSON text and its input hash.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportJson {
    pub input_hash: String,
    /// Exactly `serde_json::to_string` of the [`Report`] that [`run`] gives.
    pub json: String,
}

/// Presents a computed analysis and writes its report's JSON: the same text as
/// `serde_json::to_string` of [`run`]'s [`Report`], byte for byte, but faster where a second
/// core is free: the kind's `result` — most of the bytes (a 1,000-frequency transmissibility
/// report holds 216,000 numbers there, ~85 % of the serialisation time) — is serialised on
/// another rayon thread while the summary, warnings and plots are built and written. With one
/// thread (a rayon pool of one, as a one-slot worker has) the two halves run one after the
/// other, as before.
pub fn present_to_json<K: AnalysisKind>(
    raw_input: &Value,
    parsed: &K::Input,
    output: &K::Output,
) -> ReportJson {
    let ((input_hash, (head, tail)), result) = rayon::join(
        || {
            let p = K::present(parsed, output);
            let input_hash = crate::report::input_hash(K::KIND.as_str(), raw_input);
            let parts = head_and_tail(K::KIND, &input_hash, &p);
            (input_hash, parts)
        },
        || K::result_json(output),
    );
    let mut json = head;
    json.reserve_exact(result.len() + tail.len());
    json.extend_from_slice(&result);
    json.extend_from_slice(&tail);
    ReportJson {
        input_hash,
        // serde_json writes UTF-8 only, and each part is whole values and punctuation.
        json: String::from_utf8(json).expect("serde_json writes UTF-8"),
    }
}

/// The report's JSON before `result` (`{"kind":…,"input_hash":…,"summary":…,"result":`) and
/// after it (`,"plots":[…],"warnings":[…]}`), in [`Report`]'s field order as its derived
/// `Serialize` writes them (compact). A test holds this writer to the derived one's bytes.
fn head_and_tail(kind: Kind, input_hash: &str, p: &Presentation) -> (Vec<u8>, Vec<u8>) {
    use kinds::put_json as put;
    let mut head = Vec::with_capacity(256 + p.summary.len());
    head.extend_from_slice(b"{\"kind\":");
    put(&mut head, &kind);
    head.extend_from_slice(b",\"input_hash\":");
    put(&mut head, input_hash);
    head.extend_from_slice(b",\"summary\":");
    put(&mut head, &p.summary);
    head.extend_from_slice(b",\"result\":");
    let mut tail = Vec::with_capacity(1 << 16);
    tail.extend_from_slice(b",\"plots\":");
    put(&mut tail, &p.plots);
    tail.extend_from_slice(b",\"warnings\":");
    put(&mut tail, &p.warnings);
    tail.push(b'}');
    (head, tail)
}

/// Parse, compute, and write the report's JSON ([`present_to_json`]).
fn run_kind_json<K: AnalysisKind>(
    input: &Value,
    ctl: &dyn Control,
) -> Result<ReportJson, AnalysisError> {
    let parsed = K::parse(input)?;
    let output = K::compute(&parsed, ctl)?;
    Ok(present_to_json::<K>(input, &parsed, &output))
}

/// `Kind => Variant(KindType, ResultType)` per kind; the report's `result` is `ResultType`,
/// built from the kind's `Output` by `From` (identity for most kinds).
macro_rules! registry {
    ( $( $kind:ident => $variant:ident($k:ty, $out:ty), )* ) => {
        /// The `result` of a report, one variant per kind. Serialised untagged: the JSON is
        /// the kind's result itself, and the report's `kind` says which one it is.
        #[derive(Debug, Clone, PartialEq, Serialize)]
        #[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
        #[serde(untagged)]
        #[allow(clippy::large_enum_variant)] // one per report, moved once
        pub enum KindResult {
            $( $variant($out), )*
        }

        /// Whether this build can run `kind`: it has a line in the registry below.
        pub fn is_available(kind: Kind) -> bool {
            matches!(kind, $( Kind::$kind )|*)
        }

        /// Checks `input` for `kind` without computing anything (the kind's `parse` only):
        /// what the service calls before it stores a job, so bad input is a 4xx and nothing
        /// is written.
        pub fn validate(kind: Kind, input: &Value) -> Result<(), InputError> {
            match kind {
                $( Kind::$kind => <$k as AnalysisKind>::parse(input).map(|_| ()), )*
                #[allow(unreachable_patterns)]
                _ => Err(unavailable(kind)),
            }
        }

        /// Runs one analysis. Pure: the same `(kind, input)` gives the same report, bit for
        /// bit.
        pub fn run(kind: Kind, input: &Value, ctl: &dyn Control) -> Result<Report, AnalysisError> {
            match kind {
                $( Kind::$kind => run_kind::<$k>(input, ctl, |o| KindResult::$variant(o.into())), )*
                #[allow(unreachable_patterns)]
                _ => Err(unavailable(kind).into()),
            }
        }

        /// [`run`], with the report written as JSON ([`present_to_json`]): what the queue
        /// stores, the same text as `serde_json::to_string(&run(..)?)`.
        pub fn run_json(
            kind: Kind,
            input: &Value,
            ctl: &dyn Control,
        ) -> Result<ReportJson, AnalysisError> {
            match kind {
                $( Kind::$kind => run_kind_json::<$k>(input, ctl), )*
                #[allow(unreachable_patterns)]
                _ => Err(unavailable(kind).into()),
            }
        }
    };
}

registry! {
    Modal => Modal(kinds::modal::ModalKind, crate::modal::ModalResult),
    Transmissibility => Transmissibility(
        kinds::transmissibility::TransmissibilityKind,
        crate::frf::TransmissibilityResult
    ),
    Response => Response(kinds::response::ResponseKind, kinds::response::ResponseResult),
    ApprovalCheck => ApprovalCheck(
        kinds::approval_check::ApprovalCheckKind,
        kinds::approval_check::ApprovalResult
    ),
    NonlinearTransmissibility => Nonlinear(
        kinds::nonlinear::NonlinearTransmissibility,
        kinds::nonlinear::NonlinearResult
    ),
    NsmSizing => NsmSizing(kinds::nsm_sizing::NsmSizingKind, kinds::nsm_sizing::NsmSizingResult),
}

impl KindResult {
    /// The result as the report's JSON shows it.
    pub fn to_value(&self) -> Value {
        serde_json::to_value(self).expect("finite numbers serialise")
    }
}
