//! One analysis kind = one folder here behind [`AnalysisKind`], plus its line in
//! [`for_each_kind!`](crate::for_each_kind).
//!
//! A kind publishes, from its folder: its request (the wire type, with its OpenAPI schema
//! under the `openapi` feature), parsed into its validated input (the only place input is
//! checked, so the service, the queue and the CLI reject the same inputs); the stored things
//! its request may reference ([`Reference`]); its numbers (its result type); and its summary,
//! plots and warnings. The registry line generates [`Kind`] (with `ALL`), the [`KindResult`]
//! variant and every dispatch over kinds (here, in `crate::run`, in the printable page and
//! in the server's contract), each an exhaustive `match`: a kind left out of one does not
//! compile.
//!
//! Module graph: `kinds` may import the numerics modules (`cabin`, `modal`, `frf`, `nsm`,
//! `nonlinear`, …) and `plot`; the numerics modules never import `kinds`, `plot` or `report`.

pub mod approval_check;
pub mod modal;
pub mod nonlinear;
pub mod nsm_sizing;
pub mod response;
pub mod transmissibility;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::error::from_value;
use crate::plot::Plot;
use crate::{AnalysisError, Control, InputError};

/// The registry: one line per analysis kind, `Variant = "name" => KindType`. Every dispatch
/// over kinds is generated from it by a callback macro (`for_each_kind!(my_macro)` expands
/// to `my_macro! { Modal = "modal" => $crate::kinds::modal::ModalKind, … }`), inside this
/// crate (`Kind`, `KindResult`, `run`, `validate`, `run_json`) and outside it (the printable
/// page's sections, the OpenAPI document's schemas).
#[macro_export]
macro_rules! for_each_kind {
    ($callback:ident) => {
        $callback! {
            Modal = "modal" => $crate::kinds::modal::ModalKind,
            Transmissibility = "transmissibility" => $crate::kinds::transmissibility::TransmissibilityKind,
            NonlinearTransmissibility = "nonlinear_transmissibility" => $crate::kinds::nonlinear::NonlinearTransmissibilityKind,
            NsmSizing = "nsm_sizing" => $crate::kinds::nsm_sizing::NsmSizingKind,
            Response = "response" => $crate::kinds::response::ResponseKind,
            ApprovalCheck = "approval_check" => $crate::kinds::approval_check::ApprovalCheckKind,
        }
    };
}

/// With the `openapi` feature, the bound "has an OpenAPI schema" (`utoipa::ToSchema`);
/// without it, no bound. The kinds' request and result types carry their schemas, so the
/// server's document is built from them and never from a twin.
#[cfg(feature = "openapi")]
pub trait Schema: utoipa::ToSchema {}
#[cfg(feature = "openapi")]
impl<T: utoipa::ToSchema> Schema for T {}
/// With the `openapi` feature, the bound "has an OpenAPI schema"; without it, none.
#[cfg(not(feature = "openapi"))]
pub trait Schema {}
#[cfg(not(feature = "openapi"))]
impl<T> Schema for T {}

/// A stored thing a kind's request may name by id instead of giving it inline. The service
/// resolves each one the kind lists (in this order: a vessel's spectra need the vessel) in
/// the caller's scope before the kind's parser sees the input, and records the revision used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Reference {
    /// `cabin_id` (+ `cabin_revision`) instead of an inline `cabin`.
    Cabin,
    /// `vessel_id` (+ `vessel_revision`) instead of an inline `vessel`.
    Vessel,
    /// `spectrum_ids` (and a vessel's own `spectrum_ids`), resolved into `spectra`.
    Spectra,
}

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

/// One analysis kind. Naming, for a kind `foo_bar`: `FooBarKind` (this trait),
/// `FooBarRequest` (the wire type), `FooBarInput` (validated), `FooBarResult` (the report's
/// `result`).
pub trait AnalysisKind {
    /// The request as it arrives (`deny_unknown_fields`; its schema is the OpenAPI
    /// document's input schema of the kind, so it must describe exactly what is read).
    type Request: DeserializeOwned + Schema;
    /// The validated input: only [`AnalysisKind::parse`] builds one, so `compute` never
    /// re-checks.
    type Input: Send + Sync;
    /// The kind's numbers as computed: its JSON is the report's `result`, byte for byte (the
    /// report's writer serialises it from here, see [`crate::run::present_to_json`]).
    type Output: Serialize + Sync;
    /// The report's `result` as typed data (what the printable page reads back):
    /// `Output` itself for most kinds.
    type Result: From<Self::Output> + Serialize + DeserializeOwned + Schema + Clone + PartialEq;
    /// The stored things the request may reference by id (resolved by the service).
    const REFERENCES: &'static [Reference];
    /// The default wall-clock budget of one job of this kind [s] (a worker may set its own):
    /// past it the analysis stops at its next checkpoint and the job fails as
    /// `budget-exceeded`. About a hundred times what the largest example of the kind takes
    /// in the dev profile, so it stops runaway inputs, never honest ones.
    const DEFAULT_BUDGET_S: u64 = 600;
    /// Whether the report's writer presents and writes `result` on two rayon threads
    /// ([`crate::run::present_to_json`]). Worth it where either half takes milliseconds; a
    /// kind whose whole report is written in microseconds sets it `false`, since handing the
    /// half to another thread (waking it, and the caller waiting for it) costs more than
    /// the half itself.
    const PRESENT_IN_PARALLEL: bool = true;
    /// Validates the request; every error names its JSON pointer (relative to the input).
    fn parse(request: Self::Request) -> Result<Self::Input, InputError>;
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

/// The registry's half of a kind, generated by [`for_each_kind!`](crate::for_each_kind): its
/// [`Kind`] (so the name exists once, in the registry line).
pub trait Registered: AnalysisKind {
    const KIND: Kind;
}

/// The submitted JSON read into the kind's request (errors name the pointer) and parsed.
pub fn parse_input<K: AnalysisKind>(input: &serde_json::Value) -> Result<K::Input, InputError> {
    K::parse(from_value(input, "")?)
}

/// Generates [`Kind`], [`KindResult`] and their per-kind tables from the registry.
macro_rules! define_kinds {
    ( $( $variant:ident = $name:literal => $k:path, )* ) => {
        /// Analysis kinds: every kind this version runs.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
        #[serde(rename_all = "snake_case")]
        pub enum Kind {
            $( $variant, )*
        }

        $( impl Registered for $k { const KIND: Kind = Kind::$variant; } )*

        impl Kind {
            /// Every kind, in the registry's order.
            pub const ALL: [Kind; [$( $name ),*].len()] = [$( Kind::$variant ),*];

            /// The kind's name in the API (`snake_case`).
            pub fn as_str(self) -> &'static str {
                match self {
                    $( Kind::$variant => $name, )*
                }
            }

            /// The stored things this kind's request may reference by id.
            pub fn references(self) -> &'static [Reference] {
                match self {
                    $( Kind::$variant => <$k as AnalysisKind>::REFERENCES, )*
                }
            }

            /// The default wall-clock budget of one job of this kind [s].
            pub fn default_budget_s(self) -> u64 {
                match self {
                    $( Kind::$variant => <$k as AnalysisKind>::DEFAULT_BUDGET_S, )*
                }
            }
        }

        /// The `result` of a report, one variant per kind. Serialised untagged: the JSON is
        /// the kind's result itself, and the report's `kind` says which one it is.
        #[derive(Debug, Clone, PartialEq, Serialize)]
        #[serde(untagged)]
        #[allow(clippy::large_enum_variant)] // one per report, moved once
        pub enum KindResult {
            $( $variant(<$k as AnalysisKind>::Result), )*
        }

        impl KindResult {
            /// The kind whose result this is.
            pub fn kind(&self) -> Kind {
                match self {
                    $( KindResult::$variant(_) => Kind::$variant, )*
                }
            }

            /// Reads a stored result back into its kind's type (the JSON is untagged, so the
            /// kind says which).
            pub fn deserialize_as<'de, D: serde::Deserializer<'de>>(
                kind: Kind,
                d: D,
            ) -> Result<KindResult, D::Error> {
                Ok(match kind {
                    $( Kind::$variant => KindResult::$variant(
                        <<$k as AnalysisKind>::Result as Deserialize>::deserialize(d)?,
                    ), )*
                })
            }
        }
    };
}

crate::for_each_kind!(define_kinds);

impl Kind {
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

impl KindResult {
    /// The result as the report's JSON shows it.
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("finite numbers serialise")
    }
}

/// Appends `v` as compact JSON, as `serde_json::to_vec` writes it.
pub(crate) fn put_json<T: Serialize + ?Sized>(out: &mut Vec<u8>, v: &T) {
    serde_json::to_writer(out, v).expect("report fields always serialise");
}
