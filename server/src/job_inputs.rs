//! The input schemas of the kinds whose parsers read a private raw shape (modal,
//! transmissibility, response, approval_check). Schema only: never deserialised — the kind's
//! own `parse` is the one reader (`analysis::validate`), so these structs describe exactly
//! its fields. `nsm_sizing` and `nonlinear_transmissibility` publish their input schemas
//! themselves (`NsmSizingInput`, `NonlinearInput`). The stored-spec references (`cabin_id`
//! with `cabin_revision`, `vessel_id` with `vessel_revision`) are added to every input with
//! an inline `cabin` / `vessel` by [`crate::contract::typed_jobs`], as the server resolves
//! them for every kind.
//!
//! An optional field the parser reads as a list or an object (not `Option`) is
//! `nullable = false`: absent is fine, `null` is a 422.

#![allow(dead_code)] // schema-only types: read by utoipa, never constructed

use utoipa::ToSchema;

use analysis::cabin::CabinSpec;
use analysis::grid::GridSpec;
use analysis::kinds::approval_check::{Rules, Use};
use analysis::vessel::VesselSpec;

use crate::views::SpectrumSpec;

/// Input of `modal`: the cabin (inline, or `cabin_id`). Its mounts must restrain all six DOFs.
#[derive(ToSchema)]
pub struct ModalInput {
    #[schema(nullable = false)]
    pub cabin: Option<CabinSpec>,
}

/// Input of `transmissibility`: the cabin and the frequencies of the transfer functions.
#[derive(ToSchema)]
pub struct TransmissibilityInput {
    #[schema(nullable = false)]
    pub cabin: Option<CabinSpec>,
    /// Frequencies [Hz]: a list, or `{start, stop, points, spacing}`.
    pub frequencies_hz: GridSpec,
}

/// One spectrum given inline: a catalogue body (a vessel response with its sea state inline).
#[derive(ToSchema)]
pub struct InlineSpectrum {
    /// Catalogue id it was read from (informative).
    #[schema(format = "uuid")]
    pub id: Option<String>,
    #[schema(minimum = 1)]
    pub revision: Option<i64>,
    pub spectrum: SpectrumSpec,
}

/// Input of `response`: the cabin's response on deck to a vessel's sources and spectra.
#[derive(ToSchema)]
pub struct ResponseInput {
    #[schema(nullable = false)]
    pub cabin: Option<CabinSpec>,
    /// The vessel whose sources (and `spectrum_ids`) excite the deck.
    #[schema(nullable = false)]
    pub vessel: Option<VesselSpec>,
    /// Spectra given inline.
    #[schema(nullable = false)]
    pub spectra: Option<Vec<InlineSpectrum>>,
    /// Stored spectra, read at their latest revisions.
    #[schema(nullable = false)]
    pub spectrum_ids: Option<Vec<String>>,
    /// Deck position of the cabin's coordinate origin [m] (default `[0, 0, 0]`).
    #[schema(min_items = 3, max_items = 3)]
    pub cabin_origin_m: Option<[f64; 3]>,
    /// Grid of the broadband responses [Hz] (default 2,000 log-spaced points 0.02–100 Hz).
    pub frequencies_hz: Option<GridSpec>,
}

/// Input of `approval_check`: the response's input plus the cabin's use and the rules.
#[derive(ToSchema)]
pub struct ApprovalCheckInput {
    #[schema(nullable = false)]
    pub cabin: Option<CabinSpec>,
    /// The vessel (inline, or `vessel_id`): required.
    #[schema(nullable = false)]
    pub vessel: Option<VesselSpec>,
    #[schema(nullable = false)]
    pub spectra: Option<Vec<InlineSpectrum>>,
    #[schema(nullable = false)]
    pub spectrum_ids: Option<Vec<String>>,
    #[schema(min_items = 3, max_items = 3)]
    pub cabin_origin_m: Option<[f64; 3]>,
    pub frequencies_hz: Option<GridSpec>,
    #[schema(rename = "use")]
    pub use_: Use,
    #[schema(nullable = false)]
    pub rules: Option<Rules>,
}
