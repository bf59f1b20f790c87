//! The analysis kinds by name (a leaf, so the kinds and the registry in `run` can both name
//! them).

use crate::error::InputError;

/// Analysis kinds (every one is available in this version; `crate::is_available` says so).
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
}
