//! Persistence of deckvib (sqlx over SQLite): specs with immutable revisions, the job queue
//! and the reports. All SQL of the project lives in `store/sql/*.sql` and is bound at run time
//! (`sqlx::query(include_str!(..))`), so a second engine is one more module, not a rewrite.
//!
//! - [`db`]: opening the database (WAL, one writer connection, a reader pool, migrations).
//! - [`error`]: [`StoreError`] and the busy/locked retry.
//! - [`records`]: the typed rows ([`JobId`], [`SpecId`], [`JobStatus`], [`JobRecord`], …).
//! - [`specs`], [`jobs`]: the repositories the API uses; [`queue`]: the worker side.
//! - `diag`: counts for the end-to-end tests (feature `test-diagnostics`).

pub mod db;
#[cfg(any(test, feature = "test-diagnostics"))]
pub mod diag;
pub mod error;
pub mod jobs;
pub mod queue;
pub mod records;
pub mod specs;

pub use db::{now_ms, Store, StoreOptions, MIGRATOR};
#[cfg(any(test, feature = "test-diagnostics"))]
pub use diag::Counts;
pub use error::{is_busy, Result, StoreError};
pub use queue::{Claimed, Heartbeat, Lease, Outcome, RescueSettings};
pub use records::{
    CancelOutcome, Collection, Enqueued, JobFilter, JobId, JobRecord, JobStatus, NewJob, SpecId,
    SpecRecord,
};
