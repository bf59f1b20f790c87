//! Request and response bodies of the API (the OpenAPI schemas).

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// RFC 3339 (UTC, milliseconds) of an epoch-milliseconds time.
pub fn rfc3339(ms: i64) -> String {
    chrono::DateTime::from_timestamp_millis(ms)
        .unwrap_or_default()
        .to_rfc3339_opts(chrono::SecondsFormat::Millis, true)
}

fn example_cabin() -> serde_json::Value {
    let mount = |name: &str, x: f64, y: f64| {
        serde_json::json!({"name": name, "position_m": [x, y, 0.0],
            "stiffness_n_per_m": [4.0e5, 4.0e5, 1.0e6], "damping_ratio": 0.05})
    };
    serde_json::json!({
        "mass_kg": 4000.0,
        "cog_m": [0.0, 0.0, 1.2],
        "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("fl", 1.2, 1.0), mount("fr", 1.2, -1.0), mount("al", -1.2, 1.0), mount("ar", -1.2, -1.0)],
        "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]
    })
}

macro_rules! spec_resource {
    ($name:ident, $page:ident, $spec:ty, $what:literal, $example:expr) => {
        #[doc = concat!("A stored ", $what, " at one revision. Revisions are immutable; a PUT adds one.")]
        #[derive(Debug, Serialize, ToSchema)]
        #[schema(example = json!({
            "id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11",
            "revision": 2, "latest_revision": 2,
            "created_at": "2026-12-14T09:30:00.000Z", "updated_at": "2026-12-14T10:05:12.345Z",
            "revision_created_at": "2026-12-14T10:05:12.345Z",
            "archived": false, "archived_at": null,
            "organisation_id": "00000000-0000-7000-8000-000000000001",
            "revision_author": {"name": "hull design office", "role": "engineer",
                "organisation_id": "00000000-0000-7000-8000-000000000001",
                "key_id": "01937c1d-0a11-7b22-8c33-4d5e6f708192"},
            "spec": $example
        }))]
        pub struct $name {
            #[schema(format = "uuid")]
            pub id: String,
            /// Revision shown (1, 2, …).
            #[schema(minimum = 1)]
            pub revision: i64,
            #[schema(minimum = 1)]
            pub latest_revision: i64,
            #[schema(format = DateTime)]
            pub created_at: String,
            #[schema(format = DateTime)]
            pub updated_at: String,
            /// When this revision was stored.
            #[schema(format = DateTime)]
            pub revision_created_at: String,
            /// Archived (DELETE): still readable, not listed by default, takes no new revisions.
            pub archived: bool,
            #[schema(format = DateTime)]
            pub archived_at: Option<String>,
            /// The organisation that owns it (the yard, or the supplier that created it).
            #[schema(format = "uuid")]
            pub organisation_id: String,
            /// Who stored the revision shown.
            pub revision_author: RevisionAuthor,
            #[schema(value_type = $spec)]
            pub spec: serde_json::Value,
        }

        impl From<store::SpecRecord> for $name {
            fn from(r: store::SpecRecord) -> Self {
                Self {
                    id: r.id.to_string(),
                    revision: r.revision,
                    latest_revision: r.latest_revision,
                    created_at: rfc3339(r.created_at),
                    updated_at: rfc3339(r.updated_at),
                    revision_created_at: rfc3339(r.revision_created_at),
                    archived: r.archived_at.is_some(),
                    archived_at: r.archived_at.map(rfc3339),
                    organisation_id: r.organisation_id.to_string(),
                    revision_author: r.author.into(),
                    spec: r.body,
                }
            }
        }

        #[doc = concat!("A page of ", $what, "s in creation order.")]
        #[derive(Debug, Serialize, ToSchema)]
        pub struct $page {
            pub items: Vec<$name>,
            /// Pass as `cursor` to get the next page; null on the last page.
            pub next_cursor: Option<String>,
        }
    };
}

spec_resource!(
    CabinResource,
    CabinPage,
    analysis::cabin::CabinSpec,
    "cabin",
    example_cabin()
);
spec_resource!(
    VesselResource,
    VesselPage,
    analysis::vessel::VesselSpec,
    "vessel",
    serde_json::json!({"name": "Shanti Sagar XVI", "vessel_type": "cutter_suction_dredger",
           "length_overall_m": 86.0, "beam_m": 17.0, "depth_m": 4.8, "draught_m": 3.2,
           "cutter": {"blades": 6, "rpm_min": 20.0, "rpm_max": 40.0}})
);

/// Who stored a revision: recorded when it was written, so it stands after the key is
/// revoked or renamed.
#[derive(Debug, Serialize, ToSchema)]
pub struct RevisionAuthor {
    /// The key's name; `local engineer` for a keyless local server, `migration` for the
    /// seeded catalogue.
    pub name: String,
    pub role: store::Role,
    #[schema(format = "uuid")]
    pub organisation_id: String,
    /// The key used (null without one).
    #[schema(format = "uuid")]
    pub key_id: Option<String>,
}

impl From<store::Author> for RevisionAuthor {
    fn from(a: store::Author) -> Self {
        RevisionAuthor {
            name: a.name,
            role: a.role,
            organisation_id: a.organisation_id.to_string(),
            key_id: a.key_id.map(|k| k.to_string()),
        }
    }
}

/// One revision of a spec and who made it.
#[derive(Debug, Serialize, ToSchema)]
pub struct Revision {
    #[schema(minimum = 1)]
    pub revision: i64,
    #[schema(format = DateTime)]
    pub created_at: String,
    pub author: RevisionAuthor,
}

/// Every revision of a spec, oldest first.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"items": [
    {"revision": 1, "created_at": "2026-12-14T09:30:00.000Z",
     "author": {"name": "Trelleborg proposals", "role": "supplier",
                "organisation_id": "01937c1d-0000-7b22-8c33-4d5e6f708192",
                "key_id": "01937c1d-0a11-7b22-8c33-4d5e6f708192"}}]}))]
pub struct RevisionPage {
    pub items: Vec<Revision>,
}

impl From<Vec<store::RevisionRecord>> for RevisionPage {
    fn from(v: Vec<store::RevisionRecord>) -> Self {
        RevisionPage {
            items: v
                .into_iter()
                .map(|r| Revision {
                    revision: r.revision,
                    created_at: rfc3339(r.created_at),
                    author: r.author.into(),
                })
                .collect(),
        }
    }
}

/// An organisation: the yard (the operator of this deployment) or a supplier.
#[derive(Debug, Serialize, ToSchema)]
pub struct Organisation {
    #[schema(format = "uuid")]
    pub id: String,
    pub name: String,
    pub kind: store::OrgKind,
    #[schema(format = DateTime)]
    pub created_at: String,
}

impl From<store::OrganisationRecord> for Organisation {
    fn from(o: store::OrganisationRecord) -> Self {
        Organisation {
            id: o.id.to_string(),
            name: o.name,
            kind: o.kind,
            created_at: rfc3339(o.created_at),
        }
    }
}

/// Organisations, oldest first.
#[derive(Debug, Serialize, ToSchema)]
pub struct OrganisationPage {
    pub items: Vec<Organisation>,
}

impl From<Vec<store::OrganisationRecord>> for OrganisationPage {
    fn from(v: Vec<store::OrganisationRecord>) -> Self {
        OrganisationPage {
            items: v.into_iter().map(Into::into).collect(),
        }
    }
}

/// `POST /api/v1/organisations`: a supplier organisation.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "Trelleborg proposals"}))]
pub struct NewOrganisation {
    /// 1–100 characters, unique.
    #[schema(min_length = 1, max_length = 100)]
    pub name: String,
}

/// An API key as listed (its secret is never shown again after creation).
#[derive(Debug, Serialize, ToSchema)]
pub struct ApiKey {
    #[schema(format = "uuid")]
    pub id: String,
    pub name: String,
    pub role: store::Role,
    #[schema(format = "uuid")]
    pub organisation_id: String,
    #[schema(format = DateTime)]
    pub created_at: String,
    /// Last request made with it (recorded to the minute).
    #[schema(format = DateTime)]
    pub last_used_at: Option<String>,
    pub revoked: bool,
    #[schema(format = DateTime)]
    pub revoked_at: Option<String>,
}

impl From<store::KeyRecord> for ApiKey {
    fn from(k: store::KeyRecord) -> Self {
        ApiKey {
            id: k.id.to_string(),
            name: k.name,
            role: k.role,
            organisation_id: k.organisation_id.to_string(),
            created_at: rfc3339(k.created_at),
            last_used_at: k.last_used_at.map(rfc3339),
            revoked: k.revoked_at.is_some(),
            revoked_at: k.revoked_at.map(rfc3339),
        }
    }
}

/// API keys, oldest first.
#[derive(Debug, Serialize, ToSchema)]
pub struct ApiKeyPage {
    pub items: Vec<ApiKey>,
}

/// `POST /api/v1/keys`.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "hull design office", "role": "engineer"}))]
pub struct NewApiKey {
    /// Who or what uses it: 1–100 characters. Revisions made with it record this name.
    #[schema(min_length = 1, max_length = 100)]
    pub name: String,
    pub role: store::Role,
    /// Required for a supplier key (a supplier organisation); admin and engineer keys belong
    /// to the yard (the default).
    #[schema(format = "uuid")]
    pub organisation_id: Option<String>,
}

/// A new key with its token: the only time the token is shown. Send it as
/// `Authorization: Bearer <token>`.
#[derive(Debug, Serialize, ToSchema)]
pub struct CreatedApiKey {
    pub key: ApiKey,
    #[schema(example = "dvk_0193a0b2c3d47e5f8a9b0c1d2e3f4a5b_3f0c…")]
    pub token: String,
}

/// `GET /api/v1/me`: who the server takes the caller for.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"name": "local engineer", "role": "engineer",
    "organisation_id": "00000000-0000-7000-8000-000000000001", "key_id": null, "mode": "local"}))]
pub struct Me {
    pub name: String,
    pub role: store::Role,
    #[schema(format = "uuid")]
    pub organisation_id: String,
    #[schema(format = "uuid")]
    pub key_id: Option<String>,
    /// `local`: a keyless loopback server (requests without a key are the local engineer);
    /// `keys`: every request needs a key.
    #[schema(pattern = "^(local|keys)$")]
    pub mode: String,
}

/// The job status of the store is the schema (same names on the wire and in the database).
pub use store::JobStatus;

/// `POST /api/v1/jobs`: an analysis to run.
#[derive(Debug, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"kind": "modal", "input": {"cabin_id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11"}}))]
pub struct JobRequest {
    /// Analysis kind.
    #[schema(value_type = analysis::Kind)]
    pub kind: String,
    /// The kind's input. Modal: `{"cabin": {…}}`; transmissibility: `{"cabin": {…},
    /// "frequencies_hz": [..] | {"start", "stop", "points", "spacing"}}`. Instead of `cabin`,
    /// `cabin_id` (+ optional `cabin_revision`, default the latest) refers to a stored cabin;
    /// the server resolves it before enqueuing and records the revision in the job.
    #[schema(value_type = Object, example = json!({"cabin_id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11", "cabin_revision": 1}))]
    pub input: serde_json::Value,
    /// Lower runs first (default 0), within -1000 … 1000. A supplier's job may not be more
    /// urgent than the server's `--supplier-min-priority` (default 0, also its default).
    #[serde(default)]
    #[schema(minimum = -1000, maximum = 1000)]
    pub priority: Option<i64>,
}

/// A job of the queue.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({
    "id": "01937c20-1b4e-7d2a-8f11-6a0c3d9e2f70", "kind": "modal", "status": "succeeded",
    "attempt": 1, "max_attempts": 3, "progress": 1.0, "error": null, "cancel_requested": false,
    "priority": 0, "input_hash": "5f1c0e1f1d2a3b4c5d6e7f8091a2b3c4d5e6f708192a3b4c5d6e7f8091a2b3c4",
    "cabin_id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11", "cabin_revision": 1,
    "reused_report_of": null, "worker": "w-3f2a9c",
    "organisation_id": "00000000-0000-7000-8000-000000000001",
    "created_at": "2026-12-14T10:06:00.000Z", "started_at": "2026-12-14T10:06:00.004Z",
    "finished_at": "2026-12-14T10:06:00.009Z"
}))]
pub struct Job {
    #[schema(format = "uuid")]
    pub id: String,
    // As stored (the store keeps kinds as text); the server only writes parsed ones.
    #[schema(value_type = analysis::Kind)]
    pub kind: String,
    pub status: JobStatus,
    /// Attempts started so far (a rescued or retried job counts each).
    pub attempt: i64,
    pub max_attempts: i64,
    /// 0–1.
    #[schema(minimum = 0.0, maximum = 1.0)]
    pub progress: f64,
    /// Why the job failed or was cancelled (or why the previous attempt ended, while it is
    /// queued for a retry).
    pub error: Option<String>,
    pub cancel_requested: bool,
    pub priority: i64,
    /// SHA-256 of kind + canonical input (identical inputs, identical hash).
    pub input_hash: String,
    /// The stored cabin the input referred to, and the revision used.
    #[schema(format = "uuid")]
    pub cabin_id: Option<String>,
    #[schema(minimum = 1)]
    pub cabin_revision: Option<i64>,
    /// Set when the report was reused from an earlier job with the same input hash.
    #[schema(format = "uuid")]
    pub reused_report_of: Option<String>,
    /// Worker that holds or held the job.
    pub worker: Option<String>,
    /// The organisation that submitted it (a supplier sees only its own jobs).
    #[schema(format = "uuid")]
    pub organisation_id: String,
    #[schema(format = DateTime)]
    pub created_at: String,
    #[schema(format = DateTime)]
    pub started_at: Option<String>,
    #[schema(format = DateTime)]
    pub finished_at: Option<String>,
}

impl From<store::JobRecord> for Job {
    fn from(j: store::JobRecord) -> Self {
        Job {
            id: j.id.to_string(),
            kind: j.kind.into(),
            status: j.status,
            attempt: j.attempt,
            max_attempts: j.max_attempts,
            progress: j.progress,
            error: j.error,
            cancel_requested: j.cancel_requested,
            priority: j.priority,
            input_hash: j.input_hash,
            cabin_id: j.cabin_id.map(String::from),
            cabin_revision: j.cabin_revision,
            reused_report_of: j.report_job_id.map(String::from),
            worker: j.locked_by,
            organisation_id: j.organisation_id.to_string(),
            created_at: rfc3339(j.created_at),
            started_at: j.started_at.map(rfc3339),
            finished_at: j.finished_at.map(rfc3339),
        }
    }
}

/// A page of jobs in creation order.
#[derive(Debug, Serialize, ToSchema)]
pub struct JobPage {
    pub items: Vec<Job>,
    pub next_cursor: Option<String>,
}

/// `GET /health`.
#[derive(Debug, Serialize, ToSchema)]
#[schema(example = json!({"status": "ok", "version": "0.1.0", "database": "ok", "workers": 2}))]
pub struct Health {
    pub status: String,
    pub version: String,
    pub database: String,
    /// Size of the in-process worker pool.
    pub workers: usize,
}

// ---- spectra ----------------------------------------------------------------------------------

pub use analysis::spectra::{SpectrumKind, SpectrumSpec};

spec_resource!(
    SpectrumResource,
    SpectrumPage,
    SpectrumSpec,
    "spectrum",
    serde_json::json!({"name": "North Sea design sea", "kind": "jonswap", "hs_m": 2.5,
        "tp_s": 8.0, "gamma": 3.3, "source": "DNV-RP-C205 §3.5.5", "typical": true})
);

/// Spectral statistics over a band: moments in Hz (`m_n = ∫ fⁿ S(f) df`), `Hs = 4√m0`,
/// `Tz = √(m0/m2)`, `Tm01 = m0/m1`, `Tp` of the largest sample, and the band rms.
#[derive(Debug, Serialize, ToSchema)]
pub struct SpectrumStatistics {
    #[serde(flatten)]
    pub moments: analysis::spectra::Moments,
    /// Quantity of the PSD integrated.
    pub quantity: analysis::spectra::Quantity,
    /// SI unit of the PSD integrated (m0 is in its square root's square, e.g. m²).
    pub unit: String,
    /// Samples integrated: 20,000 linearly spaced for a sea state or vessel response; a
    /// measured spectrum's own samples inside the band.
    pub points: usize,
}

/// A DOF by name, in DOF order (a query parameter's values; the schema only).
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
#[allow(dead_code)] // documents `dof`; the handler reads the name itself to name a bad one
pub enum DofName {
    Surge,
    Sway,
    Heave,
    Roll,
    Pitch,
    Yaw,
}
