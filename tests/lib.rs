//! Helpers of the end-to-end tests: a real server on port 0 with its own temp database, real
//! `deckvib-worker` processes, and HTTP through reqwest.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

/// A running server (in this process, on its own runtime task) over a temp database.
pub struct TestApp {
    pub base: String,
    pub client: reqwest::Client,
    pub store: store::Store,
    pub db_url: String,
    shutdown: Option<tokio::sync::oneshot::Sender<()>>,
    handle: Option<tokio::task::JoinHandle<anyhow::Result<()>>>,
    _dir: tempfile::TempDir,
}

impl TestApp {
    /// Server with `workers` in-process worker slots.
    pub async fn spawn(workers: usize) -> TestApp {
        Self::spawn_with(|c| c.workers = Some(workers)).await
    }

    pub async fn spawn_with(configure: impl FnOnce(&mut server::Config)) -> TestApp {
        let dir = tempfile::tempdir().expect("temp dir");
        let db_url = format!("sqlite://{}", dir.path().join("deckvib.db").display());
        let mut cfg = server::Config::for_database(&db_url);
        cfg.queue.poll_ms = 20;
        cfg.queue.rescue_ms = 200;
        configure(&mut cfg);
        let app = server::Application::build(cfg)
            .await
            .expect("server builds");
        let base = format!("http://127.0.0.1:{}", app.port());
        let store = app.store().clone();
        let (tx, rx) = tokio::sync::oneshot::channel::<()>();
        let handle = tokio::spawn(app.run_until(async move {
            let _ = rx.await;
        }));
        TestApp {
            base,
            client: reqwest::Client::builder()
                .pool_max_idle_per_host(64)
                .build()
                .unwrap(),
            store,
            db_url,
            shutdown: Some(tx),
            handle: Some(handle),
            _dir: dir,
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
        if let Some(tx) = self.shutdown.take() {
            let _ = tx.send(());
        }
        if let Some(h) = self.handle.take() {
            h.await.expect("server task").expect("server stops cleanly");
        }
    }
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
            .args([
                "--poll-ms",
                "20",
                "--rescue-ms",
                "200",
                "--retry-backoff-ms",
                "50",
            ])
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

/// The minimal valid cabin of the brief, with a chosen mass.
pub fn cabin(mass_kg: f64) -> Value {
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05});
    json!({
        "mass_kg": mass_kg,
        "cog_m": [0.0, 0.0, 1.2],
        "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("fl", 1.2, 1.0), mount("fr", 1.2, -1.0), mount("al", -1.2, 1.0), mount("ar", -1.2, -1.0)],
        "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]
    })
}

/// A real, long analysis (about 5 s in the dev profile): the 6-DOF nonlinear transmissibility of a cabin on NSM
/// mounts by time integration, progress reported per frequency point.
pub fn long_analysis(mass_kg: f64) -> Value {
    let k = (2.0 * std::f64::consts::PI).powi(2) * 1000.0;
    let nsm = json!({"main_stiffness_n_per_m": 2.0 * k, "secondary_stiffness_n_per_m": k * 0.3 / 2.0 / 0.1,
                     "bar_length_m": 0.3, "preload_compression_m": 0.1});
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [k, k, 0.0], "damping_ratio": 0.03, "nsm": nsm});
    json!({"kind": "nonlinear_transmissibility", "input": {
        "cabin": {"mass_kg": mass_kg, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
                  "mounts": [mount("fl", 1.2, 1.0), mount("fr", 1.2, -1.0), mount("al", -1.2, 1.0), mount("ar", -1.2, -1.0)],
                  "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]},
        "base_direction": "heave",
        "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": 2000},
        "base_amplitudes_m": [0.005, 0.01, 0.025],
        "sweep": "up",
        "method": "time_domain"
    }})
}

pub fn vessel(name: &str) -> Value {
    json!({"name": name, "vessel_type": "cutter_suction_dredger", "length_overall_m": 86.0,
           "beam_m": 17.0, "depth_m": 4.8, "draught_m": 3.2,
           "cutter": {"blades": 6, "rpm_min": 20.0, "rpm_max": 40.0}})
}
