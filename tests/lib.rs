//! Helpers of the end-to-end tests: a real server on port 0 with its own scratch database, real
//! `deckvib-worker` processes, and HTTP through reqwest.
//!
//! The backend: SQLite (a temp file per test) unless `DECKVIB_TEST_POSTGRES_URL` names a
//! PostgreSQL server, then a fresh database on it per test, dropped afterwards
//! ([`store::TestDatabase`]). `scripts/test.sh` runs the suite once each way.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

pub mod fixtures;
pub use fixtures::{cabin, long_analysis, vessel};

/// A running server (in this process, on its own runtime task) over a temp database.
pub struct TestApp {
    pub base: String,
    pub client: reqwest::Client,
    pub store: store::Store,
    pub db_url: String,
    cfg: server::Config,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
    handle: Option<tokio::task::JoinHandle<anyhow::Result<()>>>,
    // Last: dropped after the store's pools are.
    db: store::TestDatabase,
}

type Running = (
    String,
    store::Store,
    tokio::sync::oneshot::Sender<()>,
    tokio::task::JoinHandle<anyhow::Result<()>>,
);

async fn start(cfg: server::Config) -> Running {
    let app = server::Application::build(cfg)
        .await
        .expect("server builds");
    let base = format!("http://127.0.0.1:{}", app.port());
    let store = app.store().clone();
    let (tx, rx) = tokio::sync::oneshot::channel::<()>();
    let handle = tokio::spawn(app.run_until(async move {
        let _ = rx.await;
    }));
    (base, store, tx, handle)
}

/// The server settings of the tests: fast polling and rescue.
fn test_config(db_url: &str) -> server::Config {
    let mut cfg = server::Config::for_database(db_url);
    cfg.queue.poll_ms = 20;
    cfg.queue.rescue_ms = 200;
    cfg
}

impl TestApp {
    /// Server with `workers` in-process worker slots.
    pub async fn spawn(workers: usize) -> TestApp {
        Self::spawn_with(|c| c.workers = Some(workers)).await
    }

    pub async fn spawn_with(configure: impl FnOnce(&mut server::Config)) -> TestApp {
        Self::start_on(store::TestDatabase::create().await, configure).await
    }

    /// Starts the server on `db` (which a test may have seeded) with the test settings.
    async fn start_on(
        db: store::TestDatabase,
        configure: impl FnOnce(&mut server::Config),
    ) -> TestApp {
        let db_url = db.url.clone();
        let mut cfg = test_config(&db_url);
        configure(&mut cfg);
        let (base, store, tx, handle) = start(cfg.clone()).await;
        TestApp {
            base,
            client: reqwest::Client::builder()
                .pool_max_idle_per_host(64)
                .build()
                .unwrap(),
            store,
            db_url,
            cfg,
            shutdown: Some(tx),
            handle: Some(handle),
            db,
        }
    }

    /// A server that requires API keys: before it starts, its database gets two supplier
    /// organisations and a key for each role ([`Keys`]); requests then name their key
    /// ([`as_key`](Self::as_key)).
    pub async fn spawn_keyed(workers: usize) -> (TestApp, Keys) {
        let db = store::TestDatabase::create().await;
        let seed = store::Store::open(&db.url).await.expect("store opens");
        let org_a = seed.create_organisation("supplier A").await.unwrap().id;
        let org_b = seed.create_organisation("supplier B").await.unwrap().id;
        let key = |name: &str, role: store::Role, org: store::OrgId| {
            let seed = seed.clone();
            let name = name.to_string();
            async move {
                server::auth::create_key(
                    &seed,
                    &store::NewKey {
                        name,
                        role,
                        organisation_id: org,
                    },
                )
                .await
                .expect("key")
                .1
            }
        };
        let keys = Keys {
            admin: key("admin", store::Role::Admin, store::YARD).await,
            engineer: key("yard engineer", store::Role::Engineer, store::YARD).await,
            supplier_a: key("A integration", store::Role::Supplier, org_a).await,
            supplier_b: key("B integration", store::Role::Supplier, org_b).await,
            org_a: org_a.to_string(),
            org_b: org_b.to_string(),
        };
        seed.close().await;
        let app = Self::start_on(db, |c| c.workers = Some(workers)).await;
        (app, keys)
    }

    /// A request with `Authorization: Bearer <key>` (and a JSON body when given).
    pub async fn as_key(
        &self,
        method: &str,
        path: &str,
        key: &str,
        body: Option<&Value>,
    ) -> reqwest::Response {
        let method = reqwest::Method::from_bytes(method.as_bytes()).expect("method");
        let mut req = self.client.request(method, self.url(path)).bearer_auth(key);
        if let Some(b) = body {
            req = req.json(b);
        }
        req.send().await.expect("request")
    }

    /// [`as_key`](Self::as_key), expecting `status`; returns the JSON body (null when empty).
    pub async fn as_key_ok(
        &self,
        method: &str,
        path: &str,
        key: &str,
        body: Option<&Value>,
        status: u16,
    ) -> Value {
        let res = self.as_key(method, path, key, body).await;
        let got = res.status().as_u16();
        let text = res.text().await.unwrap();
        assert_eq!(got, status, "{method} {path}: {text}");
        if text.is_empty() {
            Value::Null
        } else {
            serde_json::from_str(&text).unwrap()
        }
    }

    /// How many items the first page of a list (`GET path`, as the yard) holds: what a test
    /// of "nothing stored" counts.
    pub async fn count(&self, path: &str) -> usize {
        self.get_json(path).await["items"]
            .as_array()
            .map_or(0, Vec::len)
    }

    /// Every job of the database, as the yard sees them (the queue tests' census).
    pub async fn all_jobs(&self) -> Vec<store::JobRecord> {
        self.store
            .list_jobs(&store::JobFilter {
                limit: 10_000,
                ..Default::default()
            })
            .await
            .expect("jobs list")
    }

    /// Whether this test runs on PostgreSQL (see the module docs).
    pub fn is_postgres(&self) -> bool {
        self.db.is_postgres()
    }

    /// Stops the server gracefully and starts it again on the same database and settings (a
    /// new port: [`url`](Self::url) follows).
    pub async fn restart(&mut self) {
        self.halt().await;
        let (base, store, tx, handle) = start(self.cfg.clone()).await;
        self.base = base;
        self.store = store;
        self.shutdown = Some(tx);
        self.handle = Some(handle);
    }

    async fn halt(&mut self) {
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
        if let Some(h) = self.handle.take() {
            h.await.expect("server task").expect("server stops cleanly");
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.base)
    }

    pub async fn post(&self, path: &str, body: &Value) -> reqwest::Response {
        self.client
            .post(self.url(path))
            .json(body)
            .send()
            .await
            .expect("request")
    }

    /// POST without a body (the job actions, e.g. `/cancel`).
    pub async fn post_empty(&self, path: &str) -> reqwest::Response {
        self.client
            .post(self.url(path))
            .send()
            .await
            .expect("request")
    }

    pub async fn put(&self, path: &str, body: &Value) -> reqwest::Response {
        self.client
            .put(self.url(path))
            .json(body)
            .send()
            .await
            .expect("request")
    }

    pub async fn delete(&self, path: &str) -> reqwest::Response {
        self.client
            .delete(self.url(path))
            .send()
            .await
            .expect("request")
    }

    pub async fn get(&self, path: &str) -> reqwest::Response {
        self.client
            .get(self.url(path))
            .send()
            .await
            .expect("request")
    }

    /// POST and expect `status`; returns the JSON body.
    pub async fn post_ok(&self, path: &str, body: &Value, status: u16) -> Value {
        let res = self.post(path, body).await;
        let got = res.status().as_u16();
        let text = res.text().await.unwrap();
        assert_eq!(got, status, "POST {path}: {text}");
        serde_json::from_str(&text).unwrap()
    }

    pub async fn get_json(&self, path: &str) -> Value {
        let res = self.get(path).await;
        let got = res.status().as_u16();
        let text = res.text().await.unwrap();
        assert_eq!(got, 200, "GET {path}: {text}");
        serde_json::from_str(&text).unwrap()
    }

    /// Polls `GET /api/v1/jobs/{id}` until the job is terminal.
    pub async fn wait_job(&self, id: &str, timeout: Duration) -> Value {
        self.wait_job_until(id, timeout, |j| {
            matches!(
                j["status"].as_str(),
                Some("succeeded" | "failed" | "cancelled")
            )
        })
        .await
    }

    pub async fn wait_job_until(
        &self,
        id: &str,
        timeout: Duration,
        done: impl Fn(&Value) -> bool,
    ) -> Value {
        let start = Instant::now();
        loop {
            let j = self.get_json(&format!("/api/v1/jobs/{id}")).await;
            if done(&j) {
                return j;
            }
            assert!(
                start.elapsed() < timeout,
                "job {id} not done within {timeout:?}: {j}"
            );
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    /// Stops the server gracefully and waits for it.
    pub async fn stop(mut self) {
        self.halt().await;
    }
}

/// The tokens of [`TestApp::spawn_keyed`]: one key per role, suppliers in two organisations.
pub struct Keys {
    pub admin: String,
    pub engineer: String,
    pub supplier_a: String,
    pub supplier_b: String,
    pub org_a: String,
    pub org_b: String,
}

/// Path of the built `deckvib-worker` binary (next to this test's `deps/` directory; the
/// worker package's own integration test makes `cargo test --workspace` build it).
pub fn worker_bin() -> PathBuf {
    let exe = std::env::current_exe().expect("current exe");
    let dir = exe.parent().and_then(|d| d.parent()).expect("target dir");
    let bin = dir.join(format!("deckvib-worker{}", std::env::consts::EXE_SUFFIX));
    assert!(
        bin.exists(),
        "{} is missing: run `cargo build -p deckvib-worker` (cargo test --workspace builds it)",
        bin.display()
    );
    bin
}

/// A `deckvib-worker` process; killed (SIGKILL) when dropped.
pub struct WorkerProcess {
    pub child: Child,
    pub id: String,
}

impl WorkerProcess {
    pub fn spawn(db_url: &str, id: &str, slots: usize, extra: &[&str]) -> WorkerProcess {
        let child = Command::new(worker_bin())
            .args([
                "--database-url",
                db_url,
                "--workers",
                &slots.to_string(),
                "--worker-id",
                id,
            ])
            // Test defaults, unless `extra` sets the flag itself (clap refuses a flag twice).
            .args(
                [
                    ("--poll-ms", "20"),
                    ("--rescue-ms", "200"),
                    ("--retry-backoff-ms", "50"),
                ]
                .into_iter()
                .filter(|(flag, _)| !extra.contains(flag))
                .flat_map(|(flag, value)| [flag, value]),
            )
            .args(extra)
            .env("DECKVIB_LOG", "warn")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("spawn deckvib-worker");
        WorkerProcess {
            child,
            id: id.to_string(),
        }
    }

    /// SIGKILL (no chance to release anything) and reap.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// SIGSTOP: the process stays, holding its leases and connections, but sends nothing more.
    pub fn freeze(&self) {
        self.signal("-STOP");
    }

    /// SIGCONT after [`WorkerProcess::freeze`].
    pub fn thaw(&self) {
        self.signal("-CONT");
    }

    fn signal(&self, sig: &str) {
        let ok = Command::new("kill")
            .args([sig, &self.child.id().to_string()])
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "kill {sig} {}", self.id);
    }

    /// SIGTERM and wait for the exit status.
    pub fn terminate(&mut self) -> std::process::ExitStatus {
        let _ = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status();
        self.child.wait().expect("wait for worker")
    }
}

impl Drop for WorkerProcess {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            self.kill();
        }
    }
}
