//! Parsed spectra and the latest revision of each, per application (so two servers in one
//! test process, each with its own database, never see each other's entries).
//!
//! A revision's body never changes and a vessel response's sea state is pinned to a
//! revision, so a parsed entry by `(id, revision)` is exact for as long as it lives. The
//! *latest* revision of an id is remembered for [`LATEST_TTL`]: a revision written through
//! this process replaces it at once, one written by another process (a second server on the
//! same database) is seen within the TTL. That saves the database round trip of a samples
//! request, the largest cost of one (a hand-off to the SQLite connection thread and back);
//! the response's `ETag` names the revision sampled, and `revision=N` is always exact.

use std::collections::HashMap;
use std::sync::{Arc, RwLock};
use std::time::{Duration, Instant};

use analysis::spectra::Spectrum;

/// How long the latest revision of a spectrum is taken as known without asking the database.
pub const LATEST_TTL: Duration = Duration::from_secs(1);

/// Bounded: each map is cleared when full (entries are cheap to rebuild).
const CAPACITY: usize = 1_000;

#[derive(Default)]
pub struct SpectrumCache {
    parsed: RwLock<HashMap<(String, i64), Arc<Spectrum>>>,
    latest: RwLock<HashMap<String, (i64, Instant)>>,
}

impl SpectrumCache {
    /// The parsed spectrum of `id` at `revision`, if parsed before.
    pub fn parsed(&self, id: &str, revision: i64) -> Option<Arc<Spectrum>> {
        self.parsed
            .read()
            .ok()?
            .get(&(id.to_string(), revision))
            .cloned()
    }

    pub fn put_parsed(&self, id: &str, revision: i64, s: Arc<Spectrum>) {
        if let Ok(mut m) = self.parsed.write() {
            if m.len() >= CAPACITY {
                m.clear();
            }
            m.insert((id.to_string(), revision), s);
        }
    }

    /// The latest revision of `id` if it was learnt less than [`LATEST_TTL`] ago.
    pub fn latest(&self, id: &str) -> Option<i64> {
        let m = self.latest.read().ok()?;
        let (rev, at) = m.get(id)?;
        (at.elapsed() < LATEST_TTL).then_some(*rev)
    }

    /// Records `revision` as the latest of `id`, read from the database or written by this
    /// process; an older revision never replaces a newer one learnt meanwhile.
    pub fn put_latest(&self, id: &str, revision: i64) {
        if let Ok(mut m) = self.latest.write() {
            if m.len() >= CAPACITY {
                m.clear();
            }
            let now = Instant::now();
            let e = m.entry(id.to_string()).or_insert((revision, now));
            if revision >= e.0 {
                *e = (revision, now);
            }
        }
    }

    /// The latest parsed spectrum of `id` without a database read, when both are known.
    pub fn latest_parsed(&self, id: &str) -> Option<(i64, Arc<Spectrum>)> {
        let rev = self.latest(id)?;
        Some((rev, self.parsed(id, rev)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat() -> Arc<Spectrum> {
        let body =
            serde_json::json!({"name": "s", "kind": "pierson_moskowitz", "hs_m": 1.0, "tp_s": 8.0});
        Arc::new(
            analysis::spectra::SpectrumEntry::from_json(&body)
                .unwrap()
                .spectrum,
        )
    }

    #[test]
    fn latest_needs_both_the_revision_and_its_parse() {
        let c = SpectrumCache::default();
        assert!(c.latest_parsed("a").is_none());
        c.put_latest("a", 2);
        assert!(c.latest_parsed("a").is_none(), "revision 2 not parsed yet");
        c.put_parsed("a", 2, flat());
        assert_eq!(c.latest_parsed("a").map(|(r, _)| r), Some(2));
    }

    #[test]
    fn an_older_revision_never_replaces_a_newer_one() {
        let c = SpectrumCache::default();
        c.put_latest("a", 3);
        c.put_latest("a", 2);
        assert_eq!(c.latest("a"), Some(3));
        c.put_latest("a", 4);
        assert_eq!(c.latest("a"), Some(4));
    }
}
