//! Diagnostics for the end-to-end tests (row counts, the exactly-once check). Compiled only
//! with the `test-diagnostics` feature (and in this crate's own tests): no service needs them.

use sqlx::Row;

use crate::error::Result;
use crate::records::JobId;
use crate::Store;

/// Row counts, for tests and diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Counts {
    pub specs: i64,
    pub spec_revisions: i64,
    pub jobs: i64,
    pub reports: i64,
    pub job_events: i64,
}

impl Store {
    pub async fn counts(&self) -> Result<Counts> {
        let row = sqlx::query(include_str!("../sql/diag_counts.sql"))
            .fetch_one(&self.writer)
            .await?;
        Ok(Counts {
            specs: row.try_get("specs")?,
            spec_revisions: row.try_get("spec_revisions")?,
            jobs: row.try_get("jobs")?,
            reports: row.try_get("reports")?,
            job_events: row.try_get("job_events")?,
        })
    }

    /// Per job: `(job_id, completions, reports)` — the exactly-once check of the tests.
    pub async fn completions(&self) -> Result<Vec<(JobId, i64, i64)>> {
        let rows = sqlx::query(include_str!("../sql/diag_completions.sql"))
            .fetch_all(&self.writer)
            .await?;
        rows.iter()
            .map(|r| {
                Ok((
                    r.try_get("job_id")?,
                    r.try_get("completions")?,
                    r.try_get("reports")?,
                ))
            })
            .collect()
    }
}
