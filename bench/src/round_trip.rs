//! The round-trip run (`--round-trips N`): one client, one job at a time. Each round trip
//! POSTs a distinct modal job and asks for `GET /api/v1/jobs/{id}/report?wait_ms=10000`, the
//! way a client follows a job (the server answers as the job is committed), again on a 409
//! until it answers 200 with the report; the time from sending the POST to the report's last
//! byte is one round trip. The POST's own answer time is kept too, to tell the enqueue from
//! the rest, and the GETs, to show the wait answered in one.

use std::time::{Duration, Instant};

use deckvib_tests::cabin;
use serde_json::{json, Value};

/// The latencies of the round-trip run, sorted, and the GETs it took.
pub struct RoundTrips {
    /// POST sent → report read, per job.
    pub total: Vec<Duration>,
    /// POST sent → its 202 read, per job.
    pub post: Vec<Duration>,
    /// Report GETs sent in all (the last of each trip answered 200).
    pub polls: usize,
}

/// `n` sequential round trips. The cabins' masses (3000.25 + 0.5 i kg) differ from every job
/// of the throughput run (3000 + 0.5 i), so no report is reused and each job runs.
pub async fn run(client: &reqwest::Client, base: &str, n: usize) -> anyhow::Result<RoundTrips> {
    let mut total = Vec::with_capacity(n);
    let mut post = Vec::with_capacity(n);
    let mut polls = 0;
    for i in 0..n {
        let body = json!({"kind": "modal", "input": {"cabin": cabin(3000.25 + i as f64 * 0.5)}});
        let t0 = Instant::now();
        let res = client
            .post(format!("{base}/api/v1/jobs"))
            .json(&body)
            .send()
            .await?;
        anyhow::ensure!(res.status() == 202, "POST: {}", res.text().await?);
        let job: Value = res.json().await?;
        post.push(t0.elapsed());
        let id = job["id"].as_str().unwrap_or_default();
        let url = reqwest::Url::parse(&format!("{base}/api/v1/jobs/{id}/report?wait_ms=10000"))?;
        loop {
            polls += 1;
            let res = client.get(url.clone()).send().await?;
            let status = res.status();
            let bytes = res.bytes().await?;
            if status == 200 {
                break;
            }
            anyhow::ensure!(
                status == 409,
                "GET report: {status} {}",
                String::from_utf8_lossy(&bytes)
            );
            anyhow::ensure!(
                t0.elapsed() < Duration::from_secs(60),
                "job {id} not done after 60 s"
            );
        }
        total.push(t0.elapsed());
    }
    total.sort();
    post.sort();
    Ok(RoundTrips { total, post, polls })
}
