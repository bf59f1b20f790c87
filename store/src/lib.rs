//! Persistence of deckvib (sqlx over SQLite, the default, or PostgreSQL, chosen by the URL):
//! specs with immutable revisions, the job queue and the reports. All SQL of the project lives
//! in `store/sql/`: one file per statement where both backends run it as written
//! (`store/sql/<name>.sql`, `$n` placeholders), one per backend where the dialects differ
//! (`store/sql/sqlite/`, `store/sql/postgres/`; the list and the reasons are in `sql.rs`),
//! bound at run time (`sqlx::query(include_str!(..))`); the logic around the statements is
//! written once for both ([`db`]'s `on_pool!`), and every statement runs in the tests of each
//! backend (`scripts/test.sh` runs them twice).
//!
//! - [`db`]: opening the database (the backend by URL; on SQLite WAL, one writer connection,
//!   a reader pool; on PostgreSQL one pool; migrations).
//! - [`error`]: [`StoreError`] and the busy/locked retry.
//! - [`records`]: the typed rows ([`JobId`], [`SpecId`], [`JobStatus`], [`JobRecord`],
//!   [`OrgId`], [`Role`], [`Scope`], [`Author`], …).
//! - [`specs`], [`jobs`]: the repositories the API uses; [`queue`]: the worker side.
//! - [`access`]: organisations (the yard, fixed id [`YARD`], and its suppliers), API keys
//!   (the secret's hash, role, organisation, last use, revocation) and shares of specs with
//!   suppliers. Every spec and job has an owning organisation and every revision its
//!   [`Author`]; spec and job reads and writes take a [`Scope`] whose filter is part of each
//!   statement (one parameter, NULL for the yard), so a supplier's pages are full and what
//!   it may not see answers exactly as what does not exist.
//! - `diag`: counts for the end-to-end tests (feature `test-diagnostics`).

pub mod access;
pub mod db;
#[cfg(any(test, feature = "test-diagnostics"))]
pub mod diag;
pub mod error;
pub mod jobs;
pub mod queue;
pub mod records;
pub mod specs;
mod sql;

pub use access::ShareRefused;
pub use db::{now_ms, Backend, Store, StoreOptions, MIGRATOR, PG_MIGRATOR};
#[cfg(any(test, feature = "test-diagnostics"))]
pub use diag::{test_postgres_url, Counts, TestDatabase, TEST_POSTGRES_ENV};
pub use error::{is_busy, Result, StoreError};
pub use queue::{Claimed, Heartbeat, JobWakeups, Lease, Outcome, RescueSettings};
pub use records::{
    Author, CancelOutcome, Collection, Enqueued, JobFilter, JobId, JobRecord, JobStatus, KeyId,
    KeyRecord, KindName, NewJob, NewKey, OrgId, OrgKind, OrganisationRecord, RevisionRecord, Role,
    Scope, SpecId, SpecRecord, YARD,
};
