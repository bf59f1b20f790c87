//! One entry point for every analysis kind: `run(kind, input, control) -> Report`.
//! The CLI (`deckvib-worker analyze`) and the job queue both call exactly this.

use crate::{AnalysisError, Control, InputError, Report};

/// Analysis kinds of DESIGN.md. `response` and `approval_check` are named so that clients see
/// the whole vocabulary, but [`Kind::is_available`] is false until they are built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    Modal,
    Transmissibility,
    NonlinearTransmissibility,
    NsmSizing,
    Response,
    ApprovalCheck,
}

impl Kind {
    pub const ALL: [Kind; 6] = [
        Kind::Modal,
        Kind::Transmissibility,
        Kind::NonlinearTransmissibility,
        Kind::NsmSizing,
        Kind::Response,
        Kind::ApprovalCheck,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Modal => "modal",
            Kind::Transmissibility => "transmissibility",
            Kind::NonlinearTransmissibility => "nonlinear_transmissibility",
            Kind::NsmSizing => "nsm_sizing",
            Kind::Response => "response",
            Kind::ApprovalCheck => "approval_check",
        }
    }

    /// Parses a kind name; the error names the accepted values.
    pub fn parse(s: &str) -> Result<Kind, InputError> {
        Kind::ALL
            .iter()
            .copied()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| {
                InputError::new(
                    "/kind",
                    format!(
                        "unknown analysis kind `{s}`; expected one of: {}",
                        Kind::ALL.map(|k| k.as_str()).join(", ")
                    ),
                )
            })
    }

    /// Whether this build can run the kind.
    pub fn is_available(self) -> bool {
        matches!(
            self,
            Kind::Modal
                | Kind::Transmissibility
                | Kind::NsmSizing
                | Kind::NonlinearTransmissibility
        )
    }
}

/// The error for a kind this build names but cannot run ([`Kind::is_available`] is false).
fn unavailable(kind: Kind) -> InputError {
    InputError::new(
        "/kind",
        format!(
            "analysis kind `{}` is not available in this version",
            kind.as_str()
        ),
    )
}

/// Checks `input` for `kind` without computing anything (parse only): what the service calls
/// before it stores a job, so bad input is a 4xx and nothing is written.
pub fn validate(kind: Kind, input: &serde_json::Value) -> Result<(), InputError> {
    match kind {
        Kind::Modal => crate::modal::parse_input(input).map(|_| ()),
        Kind::Transmissibility => crate::frf::parse_input(input).map(|_| ()),
        Kind::NsmSizing => crate::nsm::validate(input),
        Kind::NonlinearTransmissibility => crate::kinds::nonlinear::validate(input),
        Kind::Response | Kind::ApprovalCheck => Err(unavailable(kind)),
    }
}

/// Runs one analysis. Pure: the same `(kind, input)` gives the same report, bit for bit.
pub fn run(
    kind: Kind,
    input: &serde_json::Value,
    ctl: &dyn Control,
) -> Result<Report, AnalysisError> {
    let hash = crate::report::input_hash(kind.as_str(), input);
    let mut report = match kind {
        Kind::Modal => crate::modal::run_report(input)?,
        Kind::Transmissibility => crate::frf::run_report(input, ctl)?,
        Kind::NsmSizing => crate::nsm::run_report(input, ctl)?,
        Kind::NonlinearTransmissibility => crate::kinds::nonlinear::run_report(input, ctl)?,
        Kind::Response | Kind::ApprovalCheck => return Err(unavailable(kind).into()),
    };
    report.kind = kind.as_str().to_string();
    report.input_hash = hash;
    Ok(report)
}
