//! Diagnostics for the tests (row counts, the exactly-once check) and their scratch
//! databases. Compiled only with the `test-diagnostics` feature (and in this crate's own
//! tests): no service needs them.

use std::str::FromStr;

use sqlx::postgres::PgConnectOptions;
use sqlx::{ConnectOptions, Connection};

use crate::db::on_pool;
use crate::error::Result;
use crate::records::{JobId, StoreRow};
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
        on_pool!(self, writer, |pool, sql| {
            let row = sqlx::query(sql.diag_counts).fetch_one(pool).await?;
            Ok(Counts {
                specs: row.col("specs")?,
                spec_revisions: row.col("spec_revisions")?,
                jobs: row.col("jobs")?,
                reports: row.col("reports")?,
                job_events: row.col("job_events")?,
            })
        })
    }

    /// Per job: `(job_id, completions, reports)` — the exactly-once check of the tests.
    pub async fn completions(&self) -> Result<Vec<(JobId, i64, i64)>> {
        on_pool!(self, writer, |pool, sql| {
            let rows = sqlx::query(sql.diag_completions).fetch_all(pool).await?;
            rows.iter()
                .map(|r| Ok((r.col("job_id")?, r.col("completions")?, r.col("reports")?)))
                .collect()
        })
    }
}

impl Store {
    /// PostgreSQL: terminates one connection of the client whose `application_name` is
    /// `application` (`pg_terminate_backend`); false when it has none. Not on SQLite.
    pub async fn terminate_a_connection(&self, application: &str) -> Result<bool> {
        match &self.pools {
            crate::db::Pools::Postgres { pool, .. } => {
                let done: Option<bool> =
                    sqlx::query_scalar(include_str!("../sql/postgres/diag_terminate.sql"))
                        .bind(application)
                        .fetch_optional(pool)
                        .await?;
                Ok(done.unwrap_or(false))
            }
            crate::db::Pools::Sqlite { .. } => Err(crate::StoreError::Conflict(
                "SQLite has no connections to cut".into(),
            )),
        }
    }
}

/// The environment variable that selects PostgreSQL for the tests: a URL of a server where
/// the role may create databases (e.g. `postgres://postgres@127.0.0.1:5432/postgres`).
/// `scripts/test.sh` sets it for its second pass; unset, the tests run on SQLite.
pub const TEST_POSTGRES_ENV: &str = "DECKVIB_TEST_POSTGRES_URL";

/// The PostgreSQL server the tests should use, if the environment names one.
pub fn test_postgres_url() -> Option<String> {
    std::env::var(TEST_POSTGRES_ENV)
        .ok()
        .filter(|u| !u.trim().is_empty())
}

/// A scratch database for one test: a new SQLite file in a temp directory, or (when
/// [`TEST_POSTGRES_ENV`] is set) a new PostgreSQL database, dropped with this value.
pub struct TestDatabase {
    /// The URL to open (nothing is migrated until a store opens it).
    pub url: String,
    /// The PostgreSQL server's URL and the database's name, to drop it.
    postgres: Option<(String, String)>,
    _dir: Option<tempfile::TempDir>,
}

impl std::fmt::Debug for TestDatabase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TestDatabase")
            .field("url", &self.url)
            .finish()
    }
}

impl TestDatabase {
    /// A new, empty database of the backend the environment selects.
    pub async fn create() -> TestDatabase {
        match test_postgres_url() {
            Some(server) => Self::create_postgres(&server).await,
            None => Self::create_sqlite(),
        }
    }

    /// A new SQLite database file (not created until opened).
    pub fn create_sqlite() -> TestDatabase {
        let dir = tempfile::tempdir().expect("temp dir");
        TestDatabase {
            url: format!("sqlite://{}", dir.path().join("deckvib.db").display()),
            postgres: None,
            _dir: Some(dir),
        }
    }

    /// A new database on the PostgreSQL server at `server` (panics when it cannot be made:
    /// a PostgreSQL pass without PostgreSQL fails loudly).
    pub async fn create_postgres(server: &str) -> TestDatabase {
        let name = format!("deckvib_test_{}", uuid::Uuid::new_v4().simple());
        let opts = PgConnectOptions::from_str(server)
            .unwrap_or_else(|e| panic!("{TEST_POSTGRES_ENV}={server}: {e}"));
        let mut conn = opts.connect().await.unwrap_or_else(|e| {
            panic!("{TEST_POSTGRES_ENV}={server}: cannot connect to PostgreSQL: {e}")
        });
        sqlx::query(&format!("CREATE DATABASE {name}"))
            .execute(&mut conn)
            .await
            .unwrap_or_else(|e| panic!("CREATE DATABASE {name}: {e}"));
        let _ = conn.close().await;
        let url = opts.database(&name).to_url_lossy().to_string();
        TestDatabase {
            url,
            postgres: Some((server.to_string(), name)),
            _dir: None,
        }
    }

    /// [`create`](Self::create) and open it (migrations applied).
    pub async fn open() -> (Store, TestDatabase) {
        let db = Self::create().await;
        let store = Store::open(&db.url).await.expect("the store opens");
        (store, db)
    }

    /// Whether this is a PostgreSQL database.
    pub fn is_postgres(&self) -> bool {
        self.postgres.is_some()
    }
}

impl Drop for TestDatabase {
    fn drop(&mut self) {
        let Some((server, name)) = self.postgres.take() else {
            return;
        };
        // Drop may run inside a runtime: a thread of its own with its own runtime. FORCE
        // ends the connections still open (pools of stores, killed workers' sessions).
        let done = std::thread::spawn(move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .expect("runtime");
            rt.block_on(async {
                let mut conn = PgConnectOptions::from_str(&server)?.connect().await?;
                sqlx::query(&format!("DROP DATABASE IF EXISTS {name} WITH (FORCE)"))
                    .execute(&mut conn)
                    .await?;
                conn.close().await
            })
        })
        .join();
        if let Ok(Err(e)) = done {
            eprintln!("could not drop the test database: {e}");
        }
    }
}
