//! `LISTEN deckvib_jobs`: wake-ups of idle workers on PostgreSQL.

use sqlx::postgres::PgListener;

use crate::db::Pools;
use crate::error::Result;
use crate::Store;

impl Store {
    /// Wake-ups for an idle worker: on PostgreSQL a `LISTEN deckvib_jobs` connection of its
    /// own (every enqueue and release notifies on commit), `None` on SQLite (the worker polls;
    /// in-process enqueues wake the server's own pool directly).
    pub async fn job_wakeups(&self) -> Result<Option<JobWakeups>> {
        match &self.pools {
            Pools::Sqlite { .. } => Ok(None),
            Pools::Postgres { pool, .. } => {
                let mut listener = PgListener::connect_with(pool).await?;
                listener.listen(NOTIFY_CHANNEL).await?;
                Ok(Some(JobWakeups {
                    listener,
                    failures: 0,
                }))
            }
        }
    }
}

/// The channel of [`Store::job_wakeups`] (`queue_notify.sql` notifies it).
const NOTIFY_CHANNEL: &str = "deckvib_jobs";

/// A `LISTEN` connection that tells an idle worker when to claim (see [`Store::job_wakeups`]).
pub struct JobWakeups {
    listener: PgListener,
    failures: u32,
}

impl std::fmt::Debug for JobWakeups {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JobWakeups")
            .field("failures", &self.failures)
            .finish()
    }
}

impl JobWakeups {
    /// Resolves when a job may be due: a notification arrived, or the listening connection
    /// was lost (a notification may have been missed while it was down; sqlx reconnects and
    /// listens again on the next call). While the database cannot be reached it retries with
    /// backoff (up to 5 s) and never returns an error: polling covers that time.
    pub async fn wait(&mut self) {
        loop {
            match self.listener.try_recv().await {
                Ok(Some(_)) => {
                    self.failures = 0;
                    return;
                }
                Ok(None) => {
                    tracing::warn!("job notifications: connection lost; listening again");
                    return;
                }
                Err(e) => {
                    self.failures += 1;
                    let delay = (50u64 << self.failures.min(7)).min(5_000);
                    tracing::warn!(
                        failures = self.failures,
                        "job notifications unavailable, retrying in {delay} ms: {e}"
                    );
                    tokio::time::sleep(std::time::Duration::from_millis(delay)).await;
                }
            }
        }
    }
}
