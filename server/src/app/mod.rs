//! The application layer: what a request means, apart from HTTP. Resolving spec references,
//! validating with the analysis crate before anything is written, idempotency and report
//! reuse, and the domain answers (not found, conflict) as [`AppError`]. Handlers in
//! [`crate::api`] only extract, call one function here and map the result to a response.

use analysis::{Kind, Reference};
use store::{
    CancelOutcome, Collection, Enqueued, JobFilter, JobId, JobRecord, NewJob, OrgId,
    OrganisationRecord, RevisionRecord, Scope, ShareRefused, SpecId, SpecRecord, Store, StoreError,
};

use std::sync::Arc;

use crate::spectrum_cache::SpectrumCache;
use crate::views::JobRequest;
use store::Author;

mod excitation;
mod jobs;
mod references;
mod specs;
mod spectra;
pub use excitation::*;
pub use jobs::*;
use references::*;
pub use specs::*;
pub use spectra::*;

/// Failures of an application operation; [`crate::error::ApiError`] maps them to statuses.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The request or its input broke a rule (the pointers name the fields).
    #[error(transparent)]
    Invalid(#[from] analysis::InputError),
    #[error("{0}")]
    NotFound(String),
    /// A state rule refuses the operation (archived spec, finished job, reused key).
    #[error("{0}")]
    Conflict(String),
    /// The job exists but has no report (it has not succeeded, or not yet).
    #[error("{detail}")]
    ReportNotReady {
        detail: String,
        status: store::JobStatus,
    },
    /// The database failed: not the client's business.
    #[error(transparent)]
    Store(StoreError),
}

impl From<StoreError> for AppError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::NotFound => AppError::NotFound("not found".into()),
            StoreError::Conflict(m) => AppError::Conflict(m),
            StoreError::Invalid(m) => AppError::Invalid(analysis::InputError::new("", m)),
            other => AppError::Store(other),
        }
    }
}

pub type AppResult<T> = Result<T, AppError>;

pub(super) fn invalid(pointer: &str, detail: impl Into<String>) -> AppError {
    AppError::Invalid(analysis::InputError::new(pointer, detail))
}
