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
//! 4. with `--round-trips N`, the latency of one job alone: N sequential POST → report
//!    readable round trips of distinct modal jobs from one client (p50, p90, p99, max);
//! 5. RSS after the load, and again idle.
//!
//! Run: `cargo build --release -p deckvib-server -p deckvib-bench && target/release/deckvib-bench`
//! (the server is a separate process so that its RSS is its own; it is found next to this
//! binary, hence built by the same command).
//!
//! Scale-out: `--worker-processes N` runs the analyses in N `deckvib-worker`
//! processes instead of the server (build `-p deckvib-worker` too), and `--postgres URL` puts
//! the database on that PostgreSQL server (a fresh database, dropped afterwards) instead of a
//! SQLite file. The workers log their claim latency at shutdown; it is reported per worker.

use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::Parser;
use deckvib_tests::cabin;

mod profile;
mod round_trip;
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
    /// In-process worker slots of the server (default: its default, the cores; 0 when
    /// `--worker-processes` is given).
    #[arg(long)]
    workers: Option<usize>,
    /// `deckvib-worker` processes running the analyses beside the server.
    #[arg(long, default_value_t = 0)]
    worker_processes: usize,
    /// Analysis slots of each worker process.
    #[arg(long, default_value_t = 1)]
    worker_slots: usize,
    /// `--prefetch` of each worker process (claimed-but-waiting jobs per slot; default: the
    /// worker's).
    #[arg(long)]
    worker_prefetch: Option<usize>,
    /// A PostgreSQL server (e.g. `postgres://postgres@127.0.0.1:5432/postgres`): the run gets
    /// a fresh database on it instead of a SQLite file.
    #[arg(long)]
    postgres: Option<String>,
    /// `--db-connections` of the server (default: its default).
    #[arg(long)]
    server_connections: Option<u32>,
    /// `--db-connections` of each worker process (default: its default).
    #[arg(long)]
    worker_connections: Option<u32>,
    /// Sequential round trips after the other runs: one client POSTs a distinct modal job and
    /// asks for its report with `wait_ms` until it is readable, N times (0: none).
    #[arg(long, default_value_t = 0)]
    round_trips: usize,
}

/// A worker process and the file its log goes to.
struct WorkerProc {
    child: Child,
    log: std::path::PathBuf,
}

/// `key=value` of a tracing line (ANSI colours stripped), as a number.
fn field(line: &str, key: &str) -> Option<u64> {
    let mut plain = String::with_capacity(line.len());
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        if c == '\x1b' {
            for c in chars.by_ref() {
                if c == 'm' {
                    break;
                }
            }
        } else {
            plain.push(c);
        }
    }
    let at = plain.find(&format!("{key}="))? + key.len() + 1;
    plain[at..]
        .split(|c: char| !c.is_ascii_digit())
        .next()?
        .parse()
        .ok()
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

/// CPU ticks of the server, the worker processes, this process, and the machine (busy,
/// total), read together before and after the job run.
type CpuTicks = (u64, u64, u64, Option<(u64, u64)>);

/// The wait-event sampler of the job run: its stop flag and its counts per state.
type Waits = (
    Arc<std::sync::atomic::AtomicBool>,
    Arc<std::sync::Mutex<std::collections::HashMap<String, u64>>>,
);

/// A statement of `pg_stat_statements`: calls, mean ms, rows, text.
type Statement = (i64, f64, i64, String);

/// The figures of the job run.
struct JobRun {
    ids: Vec<String>,
    posted: Duration,
    elapsed: Duration,
    cpu_before: CpuTicks,
    cpu_after: CpuTicks,
    pg_before: Option<profile::PgCounters>,
    pg_at_end: Option<profile::PgCounters>,
    pg_after: Option<(profile::PgCounters, Vec<Statement>)>,
    waits: Option<Waits>,
    rss_after_jobs: u64,
}

/// The GET latency run: each request's latency, and when the run started.
struct GetRun {
    lat: Vec<Duration>,
    started: Instant,
}

/// The server's RSS at the four readings, KiB.
struct Rss {
    idle: u64,
    after_jobs: u64,
    after_gets: u64,
    idle_after: u64,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let args = Args::parse();
    let exe = std::env::current_exe()?;
    let server_bin = sibling(&exe, "deckvib-server", "-p deckvib-server -p deckvib-bench")?;
    let dir = std::env::temp_dir().join(format!("deckvib-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let pg = match &args.postgres {
        Some(server) => Some(store::TestDatabase::create_postgres(server).await),
        None => None,
    };
    let db_url = match &pg {
        Some(db) => db.url.clone(),
        None => format!("sqlite://{}", dir.join("bench.db").display()),
    };
    let backend = if pg.is_some() { "PostgreSQL" } else { "SQLite" };
    let (server, base, client) = start_server(&args, &server_bin, &db_url).await?;
    let pid = server.0.id();
    let workers = start_workers(&args, &exe, &dir, &db_url)?;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let rss_idle = rss_kib(pid);

    // The probe lives to the end of the run (past the scratch database's drop).
    let mut probe = match &pg {
        Some(db) => Some(profile::PgProbe::connect(&db.url).await?),
        None => None,
    };
    let jobs = job_run(&args, &client, &base, pid, &workers, probe.as_mut()).await?;
    let mut gets = get_run(&args, &client, &base, &jobs.ids).await?;
    let lat_elapsed = gets.started.elapsed();
    let trips = match args.round_trips {
        0 => None,
        n => Some(round_trip::run(&client, &base, n).await?),
    };
    let claims = stop_workers(workers);
    gets.lat.sort();
    let rss_after_gets = rss_kib(pid);
    tokio::time::sleep(Duration::from_secs(2)).await;
    let rss_idle_after = rss_kib(pid);
    drop(server);
    drop(pg);
    let _ = std::fs::remove_dir_all(&dir);

    print_runs(&args, backend, &jobs, &gets.lat, lat_elapsed, &claims);
    if let Some(trips) = &trips {
        print_round_trips(&args, backend, trips);
    }
    print_cost(&args, &jobs);
    print_rss(&Rss {
        idle: rss_idle,
        after_jobs: jobs.rss_after_jobs,
        after_gets: rss_after_gets,
        idle_after: rss_idle_after,
    });
    Ok(())
}

/// The binary `name` next to this one, or an error naming the build that makes it.
fn sibling(
    exe: &std::path::Path,
    name: &str,
    packages: &str,
) -> anyhow::Result<std::path::PathBuf> {
    let bin = exe.with_file_name(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    anyhow::ensure!(
        bin.exists(),
        "{} not built: `cargo build --release {packages}`",
        bin.display()
    );
    Ok(bin)
}

/// Starts the server on a free loopback port and waits for its `/health` (20 s at most);
/// its base URL and the client every run uses.
async fn start_server(
    args: &Args,
    server_bin: &std::path::Path,
    db_url: &str,
) -> anyhow::Result<(Server, String, reqwest::Client)> {
    let port = std::net::TcpListener::bind("127.0.0.1:0")?
        .local_addr()?
        .port();
    let mut cmd = Command::new(server_bin);
    cmd.arg("--database-url")
        .arg(db_url)
        .arg("--bind")
        .arg(format!("127.0.0.1:{port}"))
        .env("DECKVIB_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::null());
    let in_process = args.workers.or((args.worker_processes > 0).then_some(0));
    if let Some(w) = in_process {
        cmd.arg("--workers").arg(w.to_string());
    }
    if let Some(n) = args.server_connections {
        cmd.arg("--db-connections").arg(n.to_string());
    }
    let server = Server(cmd.spawn()?);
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
    Ok((server, base, client))
}

/// The `--worker-processes` worker processes, each logging to a file of `dir` (none when
/// the server runs the analyses itself).
fn start_workers(
    args: &Args,
    exe: &std::path::Path,
    dir: &std::path::Path,
    db_url: &str,
) -> anyhow::Result<Vec<WorkerProc>> {
    let mut workers = Vec::new();
    if args.worker_processes > 0 {
        let worker_bin = sibling(exe, "deckvib-worker", "-p deckvib-worker")?;
        for n in 0..args.worker_processes {
            let log = dir.join(format!("worker-{n}.log"));
            let child = Command::new(&worker_bin)
                .args([
                    "--database-url",
                    db_url,
                    "--worker-id",
                    &format!("bench-w{n}"),
                ])
                .args(["--workers", &args.worker_slots.to_string()])
                .args(
                    args.worker_prefetch
                        .map(|p| vec!["--prefetch".to_string(), p.to_string()])
                        .unwrap_or_default(),
                )
                .args(
                    args.worker_connections
                        .map(|n| vec!["--db-connections".to_string(), n.to_string()])
                        .unwrap_or_default(),
                )
                .env("DECKVIB_LOG", "warn,worker::pool=info")
                .env("NO_COLOR", "1")
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(std::fs::File::create(&log)?)
                .spawn()?;
            workers.push(WorkerProc { child, log });
        }
    }
    Ok(workers)
}

/// CPU ticks of the processes `pids`, summed.
fn ticks(pids: &[u32]) -> u64 {
    pids.iter().filter_map(|p| profile::cpu_ticks(*p)).sum()
}

/// One reading of [`CpuTicks`].
fn cpu_ticks(pid: u32, worker_pids: &[u32], self_pid: u32) -> CpuTicks {
    (
        ticks(&[pid]),
        ticks(worker_pids),
        ticks(&[self_pid]),
        profile::machine_ticks(),
    )
}

/// The throughput run: `--jobs` modal jobs posted by `--clients` clients until every one
/// has succeeded, with the CPU, PostgreSQL and RSS readings around it.
async fn job_run(
    args: &Args,
    client: &reqwest::Client,
    base: &str,
    pid: u32,
    workers: &[WorkerProc],
    mut probe: Option<&mut profile::PgProbe>,
) -> anyhow::Result<JobRun> {
    let pg_before = match probe.as_mut() {
        Some(p) => Some(p.counters().await?),
        None => None,
    };
    let waits = probe
        .as_ref()
        .map(|p| p.sample_waits(Duration::from_millis(10)));
    let worker_pids: Vec<u32> = workers.iter().map(|w| w.child.id()).collect();
    let self_pid = std::process::id();
    let cpu_before = cpu_ticks(pid, &worker_pids, self_pid);
    let started = Instant::now();
    let ids = post_jobs(args, client, base).await?;
    let posted = started.elapsed();
    wait_until_done(client, base, started).await?;
    let elapsed = started.elapsed();
    let cpu_after = cpu_ticks(pid, &worker_pids, self_pid);
    if let Some((stop, _)) = &waits {
        stop.store(true, Ordering::Relaxed);
    }
    let pg_at_end = match probe.as_mut() {
        Some(p) => Some(p.counters().await?),
        None => None,
    };
    let succeeded = count_succeeded(client, base).await?;
    anyhow::ensure!(
        succeeded == args.jobs,
        "{succeeded} of {} succeeded",
        args.jobs
    );
    let rss_after_jobs = rss_kib(pid);
    // The backends publish their transaction counts within a second or two of going idle.
    let pg_after = match probe.as_mut() {
        Some(p) => {
            tokio::time::sleep(Duration::from_secs(2)).await;
            Some((p.counters().await?, p.statements().await?))
        }
        None => None,
    };
    Ok(JobRun {
        ids,
        posted,
        elapsed,
        cpu_before,
        cpu_after,
        pg_before,
        pg_at_end,
        pg_after,
        waits,
        rss_after_jobs,
    })
}

/// POSTs the `--jobs` distinct modal jobs from `--clients` concurrent clients; their ids.
async fn post_jobs(
    args: &Args,
    client: &reqwest::Client,
    base: &str,
) -> anyhow::Result<Vec<String>> {
    let next = Arc::new(AtomicUsize::new(0));
    let mut tasks = Vec::new();
    for _ in 0..args.clients {
        let (client, next, base) = (client.clone(), next.clone(), base.to_string());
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
    Ok(ids)
}

/// Polls until nothing is queued or running any more (600 s after `started` at most).
async fn wait_until_done(
    client: &reqwest::Client,
    base: &str,
    started: Instant,
) -> anyhow::Result<()> {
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
    Ok(())
}

/// The succeeded jobs, counted over every page of the list.
async fn count_succeeded(client: &reqwest::Client, base: &str) -> anyhow::Result<usize> {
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
    Ok(succeeded)
}

/// The GET latency run: `--requests` `GET /api/v1/jobs/{id}` over the job ids from
/// `--connections` concurrent connections.
async fn get_run(
    args: &Args,
    client: &reqwest::Client,
    base: &str,
    ids: &[String],
) -> anyhow::Result<GetRun> {
    let urls: Arc<Vec<reqwest::Url>> = Arc::new(
        ids.iter()
            .map(|id| reqwest::Url::parse(&format!("{base}/api/v1/jobs/{id}")))
            .collect::<Result<_, _>>()?,
    );
    let per_conn = args.requests.div_ceil(args.connections.max(1));
    let started = Instant::now();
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
    Ok(GetRun { lat, started })
}

/// Stops the worker processes (SIGTERM: they log their claim latency on the way out); per
/// worker that logged it, (claims, p50, p99, max) in µs.
fn stop_workers(workers: Vec<WorkerProc>) -> Vec<(u64, u64, u64, u64)> {
    let mut claims = Vec::new();
    for mut w in workers {
        let _ = Command::new("kill")
            .args(["-TERM", &w.child.id().to_string()])
            .status();
        let _ = w.child.wait();
        let text = std::fs::read_to_string(&w.log).unwrap_or_default();
        if let Some(line) = text.lines().find(|l| l.contains("claim latency")) {
            claims.push((
                field(line, "claims").unwrap_or(0),
                field(line, "p50_us").unwrap_or(0),
                field(line, "p99_us").unwrap_or(0),
                field(line, "max_us").unwrap_or(0),
            ));
        }
    }
    claims
}

/// The table's head and the rows of the runs: jobs/s, GET latency, claim latency per worker.
fn print_runs(
    args: &Args,
    backend: &str,
    jobs: &JobRun,
    lat: &[Duration],
    lat_elapsed: Duration,
    claims: &[(u64, u64, u64, u64)],
) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("| measurement | figure |");
    println!("| --- | --- |");
    let runners = runners(args);
    println!(
        "| modal jobs end to end ({} jobs, {} clients, {backend}, {runners}) | **{:.0} jobs/s** (all posted in {:.2} s, all succeeded after {:.2} s) |",
        args.jobs,
        args.clients,
        args.jobs as f64 / jobs.elapsed.as_secs_f64(),
        jobs.posted.as_secs_f64(),
        jobs.elapsed.as_secs_f64()
    );
    if !lat.is_empty() {
        println!(
        "| `GET /api/v1/jobs/{{id}}`, {} connections, {} requests | p50 **{:.2} ms**, p99 **{:.2} ms**, max {:.2} ms ({:.0} req/s) |",
        args.connections,
        lat.len(),
        ms(percentile(lat, 0.50)),
        ms(percentile(lat, 0.99)),
        ms(*lat.last().unwrap_or(&Duration::ZERO)),
        lat.len() as f64 / lat_elapsed.as_secs_f64()
    );
    }
    for (i, (n, p50, p99, max)) in claims.iter().enumerate() {
        println!(
            "| claim latency, worker process {i} ({n} claims) | p50 **{:.2} ms**, p99 **{:.2} ms**, max {:.2} ms |",
            *p50 as f64 / 1e3,
            *p99 as f64 / 1e3,
            *max as f64 / 1e3
        );
    }
}

/// The round-trip row: p50, p90, p99 and max of POST → report readable, and the POST's part.
fn print_round_trips(args: &Args, backend: &str, trips: &round_trip::RoundTrips) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let (t, p) = (&trips.total, &trips.post);
    println!(
        "| round trip POST modal job → report readable ({} sequential jobs, 1 client, {backend}, {}) | p50 **{:.2} ms**, p90 **{:.2} ms**, p99 **{:.2} ms**, max {:.2} ms (the POST's answer: p50 {:.2} ms, p99 {:.2} ms; {:.1} report GETs per trip) |",
        t.len(),
        runners(args),
        ms(percentile(t, 0.50)),
        ms(percentile(t, 0.90)),
        ms(percentile(t, 0.99)),
        ms(*t.last().unwrap_or(&Duration::ZERO)),
        ms(percentile(p, 0.50)),
        ms(percentile(p, 0.99)),
        trips.polls as f64 / t.len().max(1) as f64
    );
}

/// Who runs the analyses, as the rows name it.
fn runners(args: &Args) -> String {
    if args.worker_processes > 0 {
        format!(
            "{} worker processes × {} slot(s)",
            args.worker_processes, args.worker_slots
        )
    } else {
        "in-process pool".to_string()
    }
}

/// What the job run cost per job: CPU per process kind, and with PostgreSQL its counters,
/// statements and the backends' sampled states.
fn print_cost(args: &Args, run: &JobRun) {
    let jobs = args.jobs as f64;
    let (cpu_before, cpu_after) = (&run.cpu_before, &run.cpu_after);
    let per_job = |b: u64, a: u64| profile::ticks_ms(b, a) * 1e3 / jobs;
    let mut cpu = format!(
        "server {:.0} µs, workers {:.0} µs, bench client {:.0} µs",
        per_job(cpu_before.0, cpu_after.0),
        per_job(cpu_before.1, cpu_after.1),
        per_job(cpu_before.2, cpu_after.2),
    );
    if let (Some(b), Some(a)) = (&run.pg_before, &run.pg_at_end) {
        // Backends that existed at both readings, plus those born during the run (from 0).
        let t: u64 = a
            .backend_ticks
            .iter()
            .map(|(p, t)| t.saturating_sub(*b.backend_ticks.get(p).unwrap_or(&0)))
            .sum();
        cpu.push_str(&format!(
            ", PostgreSQL backends {:.0} µs ({} backends)",
            t as f64 * 1e3 * 1e3 / 100.0 / jobs,
            a.backend_ticks.len()
        ));
    }
    if let (Some((bb, bt)), Some((ab, at))) = (cpu_before.3, cpu_after.3) {
        cpu.push_str(&format!(
            "; the machine was busy {:.0} % of its cores' time",
            100.0 * (ab - bb) as f64 / (at - bt).max(1) as f64
        ));
    }
    println!("| CPU per job (user + system, during the job run) | {cpu} |");
    if let (Some(b), Some((a, statements))) = (&run.pg_before, &run.pg_after) {
        println!(
            "| PostgreSQL per job (run's database; WAL: whole server) | {:.2} commits, {:.3} rollbacks, {:.2} WAL records, {:.3} WAL writes, {:.3} WAL flushes (fsync) |",
            (a.xact_commit - b.xact_commit) as f64 / jobs,
            (a.xact_rollback - b.xact_rollback) as f64 / jobs,
            (a.wal_records - b.wal_records) as f64 / jobs,
            (a.wal_write - b.wal_write) as f64 / jobs,
            (a.wal_sync - b.wal_sync) as f64 / jobs,
        );
        for (calls, mean_ms, rows, query) in statements {
            let text: String = query
                .split_whitespace()
                .filter(|w| !w.starts_with("--"))
                .collect::<Vec<_>>()
                .join(" ");
            let text: String = text.chars().take(90).collect();
            println!(
                "| statement: {:.3} per job, {mean_ms:.3} ms mean, {rows} rows | `{}` |",
                *calls as f64 / jobs,
                text.replace('|', "\\|")
            );
        }
    }
    if let Some((_, counts)) = &run.waits {
        let counts = counts.lock().unwrap();
        let total: u64 = counts.values().sum();
        let mut v: Vec<_> = counts.iter().collect();
        v.sort_by(|a, b| b.1.cmp(a.1));
        let shown: Vec<String> = v
            .iter()
            .take(8)
            .map(|(k, n)| format!("{k} {:.1} %", 100.0 * **n as f64 / total.max(1) as f64))
            .collect();
        println!(
            "| PostgreSQL backends' state, sampled every 10 ms ({total} samples) | {} |",
            shown.join("; ")
        );
    }
}

/// The server's RSS rows.
fn print_rss(rss: &Rss) {
    println!(
        "| server RSS idle after start-up | **{:.1} MB** |",
        rss.idle as f64 / 1024.0
    );
    println!(
        "| server RSS after the job run / after the GET run / idle again | {:.1} / {:.1} / {:.1} MB |",
        rss.after_jobs as f64 / 1024.0,
        rss.after_gets as f64 / 1024.0,
        rss.idle_after as f64 / 1024.0
    );
}
