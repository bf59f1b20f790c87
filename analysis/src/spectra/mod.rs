//! Excitation spectra of the vessel (thesis §3.2): sea states, conversions between quantities
//! and metrics, and spectral statistics. Pure numerics; the catalogue that stores them is
//! built on top.

pub mod bands;
pub mod convert;
pub mod entry;
pub mod measured;
pub mod moments;
pub mod rao;
pub mod sea;
pub mod spectrum;

pub use bands::{bands, sea_band, windows, Band, Origin, RotatingSource, SourceKind, Window};
pub use convert::{convert, parse_unit, ConvertError, Measure, Metric, Quantity, Unit};
pub use entry::{kind_fields, sea_state_ref, Condition, Provenance, SeaStateRef, SpectrumEntry};
#[cfg(feature = "openapi")]
pub use entry::{SpectrumKind, SpectrumSpec};
pub use measured::{parse_csv, CsvError, Measured, MeasuredError, Samples};
pub use moments::{band_rms, moments, Moments};
pub use rao::{response_psd, DofSampler, RaoSpec, RaoTable, RotationUnit};
pub use sea::{dnv_gamma, Normalisation, SeaState, SeaStateError};
pub use spectrum::{
    parse_sea_state, psd_between, Direction, SampleError, SampledSpectrum, Spectrum,
};
