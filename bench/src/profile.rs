//! What a throughput run cost, per job: CPU of each process (server, workers, the bench
//! itself and, on PostgreSQL, the database backends of the run), and on PostgreSQL the
//! transactions, statements, WAL flushes and wait events of the run's database.
//!
//! CPU is read from `/proc/<pid>/stat` (user + system ticks) before and after the run, so a
//! figure is that process's own, whatever else the machine runs. The WAL counters
//! (`pg_stat_wal`) are the whole PostgreSQL server's: other databases' writes in the same
//! seconds are counted too (the report says so).

use std::collections::HashMap;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use sqlx::postgres::{PgConnectOptions, PgConnection};
use sqlx::{ConnectOptions, Connection, Row};

/// Clock ticks of a process (utime + stime), `None` when it is gone.
pub fn cpu_ticks(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces: the fields after it start after ')'.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // Fields 14 and 15 of the whole line are the 12th and 13th after the name.
    Some(f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?)
}

/// Busy and total ticks of the whole machine (`/proc/stat`, first line).
pub fn machine_ticks() -> Option<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let line = stat.lines().next()?;
    let v: Vec<u64> = line
        .split_whitespace()
        .skip(1)
        .filter_map(|x| x.parse().ok())
        .collect();
    let total: u64 = v.iter().sum();
    // idle + iowait are not busy.
    let idle = v.get(3).copied().unwrap_or(0) + v.get(4).copied().unwrap_or(0);
    Some((total - idle, total))
}

/// Ticks per second of `/proc` CPU figures (USER_HZ: 100 on Linux).
const HZ: f64 = 100.0;

/// CPU milliseconds between two tick readings.
pub fn ticks_ms(before: u64, after: u64) -> f64 {
    after.saturating_sub(before) as f64 * 1e3 / HZ
}

/// Counters of one PostgreSQL database and of the server's WAL.
#[derive(Debug, Clone, Default)]
pub struct PgCounters {
    pub xact_commit: i64,
    pub xact_rollback: i64,
    pub wal_records: i64,
    pub wal_write: i64,
    pub wal_sync: i64,
    /// `pid` → CPU ticks of the run's backends.
    pub backend_ticks: HashMap<u32, u64>,
}

/// A connection to the run's database for the figures (its own statements are excluded
/// where the view allows: `pg_backend_pid()`).
pub struct PgProbe {
    conn: PgConnection,
    url: String,
    /// Whether `pg_stat_statements` is loaded (`shared_preload_libraries`) and installed here.
    pub statements: bool,
}

impl PgProbe {
    pub async fn connect(url: &str) -> anyhow::Result<PgProbe> {
        let opts: PgConnectOptions = url.parse()?;
        let mut conn = opts.connect().await?;
        // Needs the library preloaded; without it the statement counts are left out.
        let statements = sqlx::query("CREATE EXTENSION IF NOT EXISTS pg_stat_statements")
            .execute(&mut conn)
            .await
            .is_ok()
            && sqlx::query("SELECT pg_stat_statements_reset()")
                .execute(&mut conn)
                .await
                .is_ok();
        Ok(PgProbe {
            conn,
            url: url.to_string(),
            statements,
        })
    }

    pub async fn counters(&mut self) -> anyhow::Result<PgCounters> {
        // Backends publish their counters at most once a second, and at the end of a
        // transaction only when they have not sent any for that long: clear the snapshot
        // of this session so that the read is fresh.
        sqlx::query("SELECT pg_stat_clear_snapshot()")
            .execute(&mut self.conn)
            .await?;
        let db = sqlx::query(
            "SELECT xact_commit, xact_rollback FROM pg_stat_database WHERE datname = current_database()",
        )
        .fetch_one(&mut self.conn)
        .await?;
        let wal = sqlx::query("SELECT wal_records, wal_write, wal_sync FROM pg_stat_wal")
            .fetch_one(&mut self.conn)
            .await?;
        let pids: Vec<i32> = sqlx::query_scalar(
            "SELECT pid FROM pg_stat_activity WHERE datname = current_database() AND pid <> pg_backend_pid()",
        )
        .fetch_all(&mut self.conn)
        .await?;
        Ok(PgCounters {
            xact_commit: db.try_get(0)?,
            xact_rollback: db.try_get(1)?,
            wal_records: wal.try_get(0)?,
            wal_write: wal.try_get(1)?,
            wal_sync: wal.try_get(2)?,
            backend_ticks: pids
                .into_iter()
                .filter_map(|p| Some((p as u32, cpu_ticks(p as u32)?)))
                .collect(),
        })
    }

    /// The statements of the run's database, most called first: (calls, mean ms, rows, text).
    pub async fn statements(&mut self) -> anyhow::Result<Vec<(i64, f64, i64, String)>> {
        if !self.statements {
            return Ok(Vec::new());
        }
        let rows = sqlx::query(
            "SELECT calls, mean_exec_time, rows, query FROM pg_stat_statements \
             WHERE dbid = (SELECT oid FROM pg_database WHERE datname = current_database()) \
             AND query NOT LIKE '%pg_stat%' ORDER BY calls DESC LIMIT 12",
        )
        .fetch_all(&mut self.conn)
        .await?;
        rows.iter()
            .map(|r| Ok((r.try_get(0)?, r.try_get(1)?, r.try_get(2)?, r.try_get(3)?)))
            .collect()
    }

    /// Samples the wait events of the run's backends every `every` until the returned flag
    /// is set; the counts come back through the returned map.
    pub fn sample_waits(
        &self,
        every: Duration,
    ) -> (
        Arc<std::sync::atomic::AtomicBool>,
        Arc<Mutex<HashMap<String, u64>>>,
    ) {
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let counts = Arc::new(Mutex::new(HashMap::new()));
        let (url, s, c) = (self.url.clone(), stop.clone(), counts.clone());
        tokio::spawn(async move {
            let Ok(opts) = url.parse::<PgConnectOptions>() else {
                return;
            };
            let Ok(mut conn) = opts.connect().await else {
                return;
            };
            while !s.load(std::sync::atomic::Ordering::Relaxed) {
                let rows = sqlx::query(
                    "SELECT state, wait_event_type, wait_event FROM pg_stat_activity \
                     WHERE datname = current_database() AND pid <> pg_backend_pid() \
                     AND backend_type = 'client backend'",
                )
                .fetch_all(&mut conn)
                .await
                .unwrap_or_default();
                {
                    let mut map = c.lock().unwrap();
                    for r in rows {
                        let state: Option<String> = r.try_get(0).ok().flatten();
                        let kind: Option<String> = r.try_get(1).ok().flatten();
                        let event: Option<String> = r.try_get(2).ok().flatten();
                        let key = match (state.as_deref(), kind, event) {
                            (Some("active"), None, _) => "active: on CPU".to_string(),
                            (Some(st), Some(k), Some(e)) => format!("{st}: {k}/{e}"),
                            (st, _, _) => st.unwrap_or("?").to_string(),
                        };
                        *map.entry(key).or_default() += 1;
                    }
                }
                tokio::time::sleep(every).await;
            }
            let _ = conn.close().await;
        });
        (stop, counts)
    }
}
