//! `deckvib-bench`: end-to-end figures of the service on this machine (loopback only, bounded).
//!
//! Starts the `deckvib-server` binary next to this one on a temp database (in-process worker
//! pool, default size), then measures
//! 1. idle RSS of the server process (`/proc/<pid>/status` VmRSS) after start-up;
//! 2. modal jobs per second end to end: `--jobs` distinct modal jobs POSTed by `--clients`
//!    concurrent clients, until every one has succeeded (HTTP + validation + queue + analysis
//!    + report commit);
//! 3. latency of `GET /api/v1/jobs/{id}` with `--connections` concurrent connections
//!    (`--requests` in all): p50, p99, max;
//! 4. RSS after the load, and again idle.
//!
//! Run: `cargo build --release -p deckvib-server -p deckvib-bench && target/release/deckvib-bench`
//! (the server is a separate process so that its RSS is its own; it is found next to this
//! binary, hence built by the same command).

use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Parser;
use deckvib_tests::cabin;
use serde_json::{json, Value};

#[derive(Parser)]
#[command(name = "deckvib-bench")]
struct Args {
    /// Modal jobs for the throughput run.
    #[arg(long, default_value_t = 5000)]
    jobs: usize,
    /// Concurrent clients posting them.
    #[arg(long, default_value_t = 64)]
    clients: usize,
    /// Concurrent connections of the GET latency run.
    #[arg(long, default_value_t = 200)]
    connections: usize,
    /// GET requests in all.
    #[arg(long, default_value_t = 40_000)]
    requests: usize,
    /// In-process worker slots of the server (default: its default, the cores).
    #[arg(long)]
    workers: Option<usize>,
}

struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.0.id().to_string()])
            .status();
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            if let Ok(Some(_)) = self.0.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn rss_kib(pid: u32) -> u64 {
    std::fs::read_to_string(format!("/proc/{pid}/status"))
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|n| n.parse().ok()))
        })
        .unwrap_or(0)
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let exe = std::env::current_exe()?;
    let server_bin = exe.with_file_name(format!("deckvib-server{}", std::env::consts::EXE_SUFFIX));
    anyhow::ensure!(
        server_bin.exists(),
        "{} not built: `cargo build --release -p deckvib-server -p deckvib-bench`",
        server_bin.display()
    );
    let dir = std::env::temp_dir().join(format!("deckvib-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let port = std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port();
    let mut cmd = Command::new(&server_bin);
    cmd.arg("--database-url")
        .arg(format!("sqlite://{}", dir.join("bench.db").display()))
        .arg("--bind")
        .arg(format!("127.0.0.1:{port}"))
        .env("DECKVIB_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::null());
    if let Some(w) = args.workers {
        cmd.arg("--workers").arg(w.to_string());
    }
    let server = Server(cmd.spawn()?);
    let pid = server.0.id();
    let base = format!("http://127.0.0.1:{port}");
    let client = reqwest::Client::builder()
        .pool_max_idle_per_host(args.connections.max(args.clients))
        .timeout(Duration::from_secs(30))
        .build()?;
    let t0 = Instant::now();
    loop {
        if let Ok(r) = client.get(format!("{base}/health")).send().await {
            if r.status().is_success() {
                break;
            }
        }
        anyhow::ensure!(
            t0.elapsed() < Duration::from_secs(20),
            "server did not start"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let rss_idle = rss_kib(pid);

    // ---- throughput ----------------------------------------------------------------------
    let next = Arc::new(AtomicUsize::new(0));
    let started = Instant::now();
    let mut tasks = Vec::new();
    for _ in 0..args.clients {
        let (client, next, base) = (client.clone(), next.clone(), base.clone());
        let total = args.jobs;
        tasks.push(tokio::spawn(async move {
            let mut ids = Vec::new();
            loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= total {
                    break;
                }
                let body =
                    json!({"kind": "modal", "input": {"cabin": cabin(3000.0 + i as f64 * 0.5)}});
                let res = client
                    .post(format!("{base}/api/v1/jobs"))
                    .json(&body)
                    .send()
                    .await?;
                anyhow::ensure!(res.status() == 202, "POST: {}", res.text().await?);
                let job: Value = res.json().await?;
                ids.push(job["id"].as_str().unwrap_or_default().to_string());
            }
            Ok::<_, anyhow::Error>(ids)
        }));
    }
    let mut ids = Vec::with_capacity(args.jobs);
    for t in tasks {
        ids.extend(t.await??);
    }
    let posted = started.elapsed();
    // Done when nothing is queued or running any more.
    loop {
        let mut open = 0;
        for status in ["queued", "running"] {
            let page: Value = client
                .get(format!("{base}/api/v1/jobs?status={status}&limit=1"))
                .send()
                .await?
                .json()
                .await?;
            open += page["items"].as_array().map_or(0, |a| a.len());
        }
        if open == 0 {
            break;
        }
        anyhow::ensure!(
            started.elapsed() < Duration::from_secs(600),
            "jobs did not finish"
        );
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    let elapsed = started.elapsed();
    let mut succeeded = 0usize;
    let mut cursor: Option<String> = None;
    loop {
        let url = match &cursor {
            Some(c) => format!("{base}/api/v1/jobs?status=succeeded&limit=500&cursor={c}"),
            None => format!("{base}/api/v1/jobs?status=succeeded&limit=500"),
        };
        let page: Value = client.get(url).send().await?.json().await?;
        succeeded += page["items"].as_array().map_or(0, |a| a.len());
        match page["next_cursor"].as_str() {
            Some(c) => cursor = Some(c.to_string()),
            None => break,
        }
    }
    anyhow::ensure!(
        succeeded == args.jobs,
        "{succeeded} of {} succeeded",
        args.jobs
    );
    let rss_after_jobs = rss_kib(pid);

    // ---- GET latency ---------------------------------------------------------------------
    let urls: Arc<Vec<reqwest::Url>> = Arc::new(
        ids.iter()
            .map(|id| reqwest::Url::parse(&format!("{base}/api/v1/jobs/{id}")))
            .collect::<Result<_, _>>()?,
    );
    let per_conn = args.requests.div_ceil(args.connections);
    let lat_start = Instant::now();
    let mut tasks = Vec::new();
    for c in 0..args.connections {
        let (client, urls) = (client.clone(), urls.clone());
        tasks.push(tokio::spawn(async move {
            let mut lat = Vec::with_capacity(per_conn);
            for k in 0..per_conn {
                let url = urls[(c * per_conn + k) % urls.len()].clone();
                let t = Instant::now();
                let res = client.get(url).send().await?;
                anyhow::ensure!(res.status() == 200, "GET {}", res.status());
                let _ = res.bytes().await?;
                lat.push(t.elapsed());
            }
            Ok::<_, anyhow::Error>(lat)
        }));
    }
    let mut lat = Vec::with_capacity(args.requests);
    for t in tasks {
        lat.extend(t.await??);
    }
    let lat_elapsed = lat_start.elapsed();
    lat.sort();
    let rss_after_gets = rss_kib(pid);
    tokio::time::sleep(Duration::from_secs(2)).await;
    let rss_idle_after = rss_kib(pid);
    drop(server);
    let _ = std::fs::remove_dir_all(&dir);

    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("| measurement | figure |");
    println!("| --- | --- |");
    println!(
        "| modal jobs end to end ({} jobs, {} clients) | **{:.0} jobs/s** (all posted in {:.2} s, all succeeded after {:.2} s) |",
        args.jobs,
        args.clients,
        args.jobs as f64 / elapsed.as_secs_f64(),
        posted.as_secs_f64(),
        elapsed.as_secs_f64()
    );
    println!(
        "| `GET /api/v1/jobs/{{id}}`, {} connections, {} requests | p50 **{:.2} ms**, p99 **{:.2} ms**, max {:.2} ms ({:.0} req/s) |",
        args.connections,
        lat.len(),
        ms(percentile(&lat, 0.50)),
        ms(percentile(&lat, 0.99)),
        ms(*lat.last().unwrap_or(&Duration::ZERO)),
        lat.len() as f64 / lat_elapsed.as_secs_f64()
    );
    println!(
        "| server RSS idle after start-up | **{:.1} MB** |",
        rss_idle as f64 / 1024.0
    );
    println!(
        "| server RSS after the job run / after the GET run / idle again | {:.1} / {:.1} / {:.1} MB |",
        rss_after_jobs as f64 / 1024.0,
        rss_after_gets as f64 / 1024.0,
        rss_idle_after as f64 / 1024.0
    );
    Ok(())
}
