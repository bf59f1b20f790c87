//! The rows of the store as typed values: ids, statuses, specs and jobs. Text columns are
//! parsed into these types here, at the SQL edge, so callers never handle raw strings.

use std::fmt;

use sqlx::postgres::{PgRow, Postgres};
use sqlx::sqlite::{Sqlite, SqliteRow};
use sqlx::{Decode, Type};

use crate::error::{Result, StoreError};

/// Ids are time-ordered UUIDs (v7): creation order is id order, which the cursors use.
macro_rules! uuid_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(uuid::Uuid);

        impl $name {
            /// A new id, later in order than every id made before it (only the store mints ids).
            pub(crate) fn new() -> Self {
                Self(uuid::Uuid::now_v7())
            }

            /// The id written as the store writes it (lowercase, hyphenated), else `None`:
            /// other spellings of the same UUID name no row, as with the text ids before.
            pub fn parse(s: &str) -> Option<Self> {
                if s.len() != 36 || s.bytes().any(|b| b.is_ascii_uppercase()) {
                    return None;
                }
                uuid::Uuid::try_parse(s).ok().map(Self)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.hyphenated().fmt(f)
            }
        }

        impl From<$name> for String {
            fn from(id: $name) -> String {
                id.to_string()
            }
        }

        impl sqlx::Type<Sqlite> for $name {
            fn type_info() -> sqlx::sqlite::SqliteTypeInfo {
                <String as sqlx::Type<Sqlite>>::type_info()
            }
            fn compatible(ty: &sqlx::sqlite::SqliteTypeInfo) -> bool {
                <String as sqlx::Type<Sqlite>>::compatible(ty)
            }
        }

        impl<'q> sqlx::Encode<'q, Sqlite> for $name {
            fn encode_by_ref(
                &self,
                buf: &mut <Sqlite as sqlx::Database>::ArgumentBuffer<'q>,
            ) -> std::result::Result<sqlx::encode::IsNull, sqlx::error::BoxDynError> {
                <String as sqlx::Encode<'q, Sqlite>>::encode(self.to_string(), buf)
            }
        }

        impl<'r> sqlx::Decode<'r, Sqlite> for $name {
            fn decode(
                value: <Sqlite as sqlx::Database>::ValueRef<'r>,
            ) -> std::result::Result<Self, sqlx::error::BoxDynError> {
                let s = <&str as sqlx::Decode<'r, Sqlite>>::decode(value)?;
                Self::parse(s).ok_or_else(|| format!("not an id: `{s}`").into())
            }
        }

        impl sqlx::Type<Postgres> for $name {
            fn type_info() -> sqlx::postgres::PgTypeInfo {
                <String as sqlx::Type<Postgres>>::type_info()
            }
            fn compatible(ty: &sqlx::postgres::PgTypeInfo) -> bool {
                <String as sqlx::Type<Postgres>>::compatible(ty)
            }
        }

        impl<'q> sqlx::Encode<'q, Postgres> for $name {
            fn encode_by_ref(
                &self,
                buf: &mut <Postgres as sqlx::Database>::ArgumentBuffer<'q>,
            ) -> std::result::Result<sqlx::encode::IsNull, sqlx::error::BoxDynError> {
                <String as sqlx::Encode<'q, Postgres>>::encode(self.to_string(), buf)
            }
        }

        impl<'r> sqlx::Decode<'r, Postgres> for $name {
            fn decode(
                value: <Postgres as sqlx::Database>::ValueRef<'r>,
            ) -> std::result::Result<Self, sqlx::error::BoxDynError> {
                let s = <&str as sqlx::Decode<'r, Postgres>>::decode(value)?;
                Self::parse(s).ok_or_else(|| format!("not an id: `{s}`").into())
            }
        }
    };
}

uuid_id!(
    /// Id of a job (and of its report and events).
    JobId
);
uuid_id!(
    /// Id of a spec (a cabin or a vessel), the same for all its revisions.
    SpecId
);
uuid_id!(
    /// Id of an organisation (the yard or a supplier).
    OrgId
);
uuid_id!(
    /// Id of an API key (not its secret).
    KeyId
);

/// The yard: the organisation that operates the deployment, created by the access migration
/// with this fixed id (a zero timestamp, so it sorts before every minted id).
pub const YARD: OrgId = OrgId(uuid::Uuid::from_u128(
    0x00000000_0000_7000_8000_000000000001,
));

impl OrgId {
    /// The yard's id ([`YARD`]).
    pub const fn yard() -> OrgId {
        YARD
    }
}

/// What an API key may do: admins and engineers act for the yard, suppliers for their own
/// organisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Role {
    Admin,
    Engineer,
    Supplier,
}

impl Role {
    pub const ALL: [Role; 3] = [Role::Admin, Role::Engineer, Role::Supplier];

    pub fn as_str(self) -> &'static str {
        match self {
            Role::Admin => "admin",
            Role::Engineer => "engineer",
            Role::Supplier => "supplier",
        }
    }

    pub fn parse(s: &str) -> Option<Role> {
        Role::ALL.into_iter().find(|x| x.as_str() == s)
    }

    /// The kind of organisation a key of this role belongs to.
    pub fn organisation_kind(self) -> OrgKind {
        match self {
            Role::Admin | Role::Engineer => OrgKind::Yard,
            Role::Supplier => OrgKind::Supplier,
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The yard (one per deployment) or a supplier.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum OrgKind {
    Yard,
    Supplier,
}

impl OrgKind {
    pub const ALL: [OrgKind; 2] = [OrgKind::Yard, OrgKind::Supplier];

    pub fn as_str(self) -> &'static str {
        match self {
            OrgKind::Yard => "yard",
            OrgKind::Supplier => "supplier",
        }
    }

    pub fn parse(s: &str) -> Option<OrgKind> {
        OrgKind::ALL.into_iter().find(|x| x.as_str() == s)
    }
}

impl fmt::Display for OrgKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Whose data a request sees: the whole yard (admins, engineers, the local engineer) or one
/// supplier organisation. The `Default` is `Yard` only so that [`JobFilter`] keeps its
/// `Default` (tests and yard-side callers); a request of a supplier key must set its scope.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scope {
    #[default]
    Yard,
    Supplier(OrgId),
}

impl Scope {
    /// What the owner of a record sees: the yard everything, a supplier its own and what is
    /// shared with it.
    pub fn of_owner(owner: OrgId) -> Scope {
        if owner == YARD {
            Scope::Yard
        } else {
            Scope::Supplier(owner)
        }
    }

    /// The statements' scope parameter: NULL for the yard (no filter), else the supplier.
    pub(crate) fn org_filter(self) -> Option<OrgId> {
        match self {
            Scope::Yard => None,
            Scope::Supplier(org) => Some(org),
        }
    }
}

/// Who made a write (recorded on each revision, denormalised: it stands after the key is
/// revoked or renamed).
#[derive(Clone, Debug, PartialEq)]
pub struct Author {
    /// `None` for the local engineer and for migrations.
    pub key_id: Option<KeyId>,
    /// The key's name, `local engineer`, or `migration` for seeded rows.
    pub name: String,
    pub role: Role,
    pub organisation_id: OrgId,
}

impl Author {
    /// The caller a valid key names: a revision it writes records this.
    pub fn of_key(k: &KeyRecord) -> Author {
        Author {
            key_id: Some(k.id),
            name: k.name.clone(),
            role: k.role,
            organisation_id: k.organisation_id,
        }
    }

    /// Whose data this caller sees: a supplier only its organisation's (and what is shared
    /// with it), everyone else the whole yard's.
    pub fn scope(&self) -> Scope {
        match self.role {
            Role::Supplier => Scope::Supplier(self.organisation_id),
            Role::Admin | Role::Engineer => Scope::Yard,
        }
    }

    /// The single local engineer of a server bound to loopback with no keys (the yard's).
    pub fn local_engineer() -> Author {
        Author {
            key_id: None,
            name: "local engineer".into(),
            role: Role::Engineer,
            organisation_id: YARD,
        }
    }
}

/// An organisation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OrganisationRecord {
    pub id: OrgId,
    pub name: String,
    pub kind: OrgKind,
    pub created_at: i64,
}

/// An API key as listed (its secret's hash is only given out by
/// [`Store::key_secret`](crate::Store::key_secret)).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct KeyRecord {
    pub id: KeyId,
    pub name: String,
    pub role: Role,
    pub organisation_id: OrgId,
    pub created_at: i64,
    pub last_used_at: Option<i64>,
    pub revoked_at: Option<i64>,
}

/// A key to create.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NewKey {
    pub name: String,
    pub role: Role,
    pub organisation_id: OrgId,
}

/// One revision of a spec in its history.
#[derive(Debug, Clone, PartialEq)]
pub struct RevisionRecord {
    pub revision: i64,
    pub created_at: i64,
    pub author: Author,
}

/// Which spec collection a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Collection {
    Cabin,
    Vessel,
    Spectrum,
}

impl Collection {
    pub fn as_str(self) -> &'static str {
        match self {
            Collection::Cabin => "cabin",
            Collection::Vessel => "vessel",
            Collection::Spectrum => "spectrum",
        }
    }
}

/// A spec at one revision.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecRecord {
    pub id: SpecId,
    /// The owner.
    pub organisation_id: OrgId,
    pub latest_revision: i64,
    pub revision: i64,
    pub body: serde_json::Value,
    pub created_at: i64,
    pub updated_at: i64,
    pub revision_created_at: i64,
    pub archived_at: Option<i64>,
    /// Who made the revision shown.
    pub author: Author,
}

/// Job status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum JobStatus {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl JobStatus {
    pub const ALL: [JobStatus; 5] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Succeeded,
        JobStatus::Failed,
        JobStatus::Cancelled,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Succeeded => "succeeded",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }

    pub fn parse(s: &str) -> Option<JobStatus> {
        JobStatus::ALL.into_iter().find(|x| x.as_str() == s)
    }

    pub fn is_terminal(self) -> bool {
        matches!(
            self,
            JobStatus::Succeeded | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

impl fmt::Display for JobStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An analysis kind as the store keeps it: the text of the `kind` column. The store does not
/// know the kinds (it does not depend on `analysis`); the server parses a request's kind with
/// `analysis::Kind::parse` before it writes a job, and the worker parses a claimed job's kind
/// before it runs it, failing that one job if this build does not know it (a row written by a
/// newer build).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct KindName(String);

impl KindName {
    pub fn new(name: impl Into<String>) -> Self {
        Self(name.into())
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl fmt::Display for KindName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<&str> for KindName {
    fn from(name: &str) -> Self {
        Self::new(name)
    }
}

impl From<String> for KindName {
    fn from(name: String) -> Self {
        Self(name)
    }
}

impl From<KindName> for String {
    fn from(kind: KindName) -> Self {
        kind.0
    }
}

impl AsRef<str> for KindName {
    fn as_ref(&self) -> &str {
        &self.0
    }
}

/// A job row as the API shows it (the input itself is not carried).
#[derive(Debug, Clone, PartialEq)]
pub struct JobRecord {
    pub id: JobId,
    pub kind: KindName,
    pub status: JobStatus,
    pub input_hash: String,
    pub cabin_id: Option<SpecId>,
    pub cabin_revision: Option<i64>,
    pub priority: i64,
    pub attempt: i64,
    pub max_attempts: i64,
    pub progress: f64,
    pub error: Option<String>,
    pub cancel_requested: bool,
    pub locked_by: Option<String>,
    pub report_job_id: Option<JobId>,
    pub created_at: i64,
    pub started_at: Option<i64>,
    pub finished_at: Option<i64>,
    /// The organisation that submitted it.
    pub organisation_id: OrgId,
}

/// A job to enqueue: the input is already resolved to its inline form and validated.
#[derive(Debug, Clone)]
pub struct NewJob {
    /// Already parsed by the caller (`analysis::Kind::parse`): the store writes it as given.
    pub kind: KindName,
    pub input: serde_json::Value,
    pub input_hash: String,
    pub cabin_id: Option<SpecId>,
    pub cabin_revision: Option<i64>,
    pub priority: i64,
    pub max_attempts: i64,
    /// `Idempotency-Key` header and the hash of the request it came with. Keys are per
    /// organisation: the same key from two organisations names two jobs.
    pub idempotency: Option<(String, String)>,
    /// Reuse a stored report of the same kind and input hash instead of running again.
    pub reuse_report: bool,
    /// The submitting organisation (owner of the job).
    pub organisation_id: OrgId,
}

/// Whether [`Store::enqueue`](crate::Store::enqueue) created the job or found it by its
/// idempotency key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Enqueued {
    Created,
    Replayed,
}

/// What [`Store::cancel_job`](crate::Store::cancel_job) did.
#[derive(Debug, Clone, PartialEq)]
pub enum CancelOutcome {
    /// Queued → cancelled at once, or running → flagged (its worker stops at the next check).
    Accepted(JobRecord),
    /// Already terminal; nothing changed.
    AlreadyFinished(JobRecord),
}

/// Filter of [`Store::list_jobs`](crate::Store::list_jobs).
#[derive(Debug, Clone, Default)]
pub struct JobFilter {
    pub status: Option<JobStatus>,
    pub kind: Option<KindName>,
    /// The cursor: an id as the client sent it (opaque, compared as text).
    pub after: Option<String>,
    pub limit: i64,
    /// Whose jobs: the yard sees all, a supplier its own.
    pub scope: Scope,
}

fn corrupt(what: impl fmt::Display) -> StoreError {
    StoreError::Corrupt(what.to_string())
}

/// A column type both drivers decode (ids, text, integers, floats and their options).
pub(crate) trait Column:
    for<'r> Decode<'r, Sqlite> + Type<Sqlite> + for<'r> Decode<'r, Postgres> + Type<Postgres>
{
}

impl<T> Column for T where
    T: for<'r> Decode<'r, Sqlite> + Type<Sqlite> + for<'r> Decode<'r, Postgres> + Type<Postgres>
{
}

/// A result row of either backend, read by column name: the row mapping is written once.
pub(crate) trait StoreRow {
    fn col<T: Column>(&self, name: &str) -> Result<T>;
}

impl StoreRow for SqliteRow {
    fn col<T: Column>(&self, name: &str) -> Result<T> {
        Ok(sqlx::Row::try_get(self, name)?)
    }
}

impl StoreRow for PgRow {
    fn col<T: Column>(&self, name: &str) -> Result<T> {
        Ok(sqlx::Row::try_get(self, name)?)
    }
}

/// A JSON text column.
pub(crate) fn json_column(row: &impl StoreRow, column: &str) -> Result<serde_json::Value> {
    let text: String = row.col(column)?;
    serde_json::from_str(&text).map_err(corrupt)
}

/// The `kind` column, as stored (the consumer parses it, see [`KindName`]).
pub(crate) fn kind_column(row: &impl StoreRow) -> Result<KindName> {
    Ok(KindName(row.col("kind")?))
}

pub(crate) fn spec_from_row(row: &impl StoreRow) -> Result<SpecRecord> {
    Ok(SpecRecord {
        id: row.col("id")?,
        latest_revision: row.col("latest_revision")?,
        revision: row.col("revision")?,
        body: json_column(row, "body")?,
        created_at: row.col("created_at")?,
        updated_at: row.col("updated_at")?,
        revision_created_at: row.col("revision_created_at")?,
        archived_at: row.col("archived_at")?,
        organisation_id: row.col("organisation_id")?,
        author: author_from_row(row)?,
    })
}

/// The `author_*` columns of a revision.
pub(crate) fn author_from_row(row: &impl StoreRow) -> Result<Author> {
    let role: String = row.col("author_role")?;
    Ok(Author {
        key_id: row.col("author_key_id")?,
        name: row.col("author_name")?,
        role: Role::parse(&role).ok_or_else(|| corrupt(format!("author role `{role}`")))?,
        organisation_id: row.col("author_organisation_id")?,
    })
}

pub(crate) fn revision_from_row(row: &impl StoreRow) -> Result<RevisionRecord> {
    Ok(RevisionRecord {
        revision: row.col("revision")?,
        created_at: row.col("created_at")?,
        author: author_from_row(row)?,
    })
}

pub(crate) fn organisation_from_row(row: &impl StoreRow) -> Result<OrganisationRecord> {
    let kind: String = row.col("kind")?;
    Ok(OrganisationRecord {
        id: row.col("id")?,
        name: row.col("name")?,
        kind: OrgKind::parse(&kind)
            .ok_or_else(|| corrupt(format!("organisation kind `{kind}`")))?,
        created_at: row.col("created_at")?,
    })
}

pub(crate) fn key_from_row(row: &impl StoreRow) -> Result<KeyRecord> {
    let role: String = row.col("role")?;
    Ok(KeyRecord {
        id: row.col("id")?,
        name: row.col("name")?,
        role: Role::parse(&role).ok_or_else(|| corrupt(format!("key role `{role}`")))?,
        organisation_id: row.col("organisation_id")?,
        created_at: row.col("created_at")?,
        last_used_at: row.col("last_used_at")?,
        revoked_at: row.col("revoked_at")?,
    })
}

pub(crate) fn job_from_row(row: &impl StoreRow) -> Result<JobRecord> {
    let status: String = row.col("status")?;
    Ok(JobRecord {
        id: row.col("id")?,
        kind: kind_column(row)?,
        status: JobStatus::parse(&status)
            .ok_or_else(|| corrupt(format!("job status `{status}`")))?,
        input_hash: row.col("input_hash")?,
        cabin_id: row.col("cabin_id")?,
        cabin_revision: row.col("cabin_revision")?,
        priority: row.col("priority")?,
        attempt: row.col("attempt")?,
        max_attempts: row.col("max_attempts")?,
        progress: row.col("progress")?,
        error: row.col("error")?,
        cancel_requested: row.col::<i64>("cancel_requested")? != 0,
        locked_by: row.col("locked_by")?,
        report_job_id: row.col("report_job_id")?,
        created_at: row.col("created_at")?,
        started_at: row.col("started_at")?,
        finished_at: row.col("finished_at")?,
        organisation_id: row.col("organisation_id")?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_parse_only_in_the_form_the_store_writes() {
        let id = JobId::new();
        let text = id.to_string();
        assert_eq!(JobId::parse(&text), Some(id));
        assert_eq!(JobId::parse(&text.to_uppercase()), None);
        assert_eq!(JobId::parse(&text.replace('-', "")), None);
        assert_eq!(JobId::parse(&format!("{{{text}}}")), None);
        assert_eq!(SpecId::parse("nope"), None);
        assert_eq!(
            OrgId::parse("00000000-0000-7000-8000-000000000001"),
            Some(YARD),
            "the yard's id is the one the access migration writes"
        );
        assert!(YARD < OrgId::new(), "the yard sorts first");
        assert!(
            JobId::new() > id,
            "later ids sort later (the cursors rely on it)"
        );
    }
}
