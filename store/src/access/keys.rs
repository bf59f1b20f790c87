//! API keys: the hash of the secret (made by the server), the role, the organisation, use
//! and revocation.

use crate::db::{now_ms, on_pool};
use crate::error::{retry_busy, Result, StoreError};
use crate::records::{key_from_row, KeyId, KeyRecord, NewKey, OrgKind, StoreRow};
use crate::Store;

impl Store {
    /// Stores a key with the hash of its secret (SHA-256, 64 hex digits, made by the
    /// server). [`StoreError::Invalid`] when the organisation is unknown or the role does not
    /// fit it (admin and engineer keys belong to the yard, supplier keys to a supplier).
    pub async fn create_key(&self, key: &NewKey, secret_sha256_hex: &str) -> Result<KeyRecord> {
        if secret_sha256_hex.len() != 64
            || !secret_sha256_hex.bytes().all(|b| b.is_ascii_hexdigit())
        {
            return Err(StoreError::Invalid(
                "the key's secret hash must be 64 hex digits (SHA-256)".into(),
            ));
        }
        let id = KeyId::new();
        let row = on_pool!(self, writer, |pool, sql| {
            let row = retry_busy(|| async {
                Ok(sqlx::query(sql.key_insert)
                    .bind(id)
                    .bind(key.organisation_id)
                    .bind(key.role.as_str())
                    .bind(&key.name)
                    .bind(secret_sha256_hex)
                    .bind(now_ms())
                    .fetch_optional(pool)
                    .await?)
            })
            .await?;
            row.as_ref().map(key_from_row).transpose()?
        });
        if let Some(rec) = row {
            return Ok(rec);
        }
        // The insert's condition refused: say which rule.
        Err(
            match self.organisation_written(key.organisation_id).await? {
                None => StoreError::Invalid(format!("no organisation {}", key.organisation_id)),
                Some(org) => StoreError::Invalid(format!(
                    "a key of role {} belongs to {} organisation, and {} is a {}",
                    key.role,
                    match key.role.organisation_kind() {
                        OrgKind::Yard => "the yard",
                        OrgKind::Supplier => "a supplier",
                    },
                    org.name,
                    org.kind
                )),
            },
        )
    }

    /// Every key, revoked ones too, in creation order.
    pub async fn list_keys(&self) -> Result<Vec<KeyRecord>> {
        on_pool!(self, reader, |pool, sql| {
            let rows =
                retry_busy(|| async { Ok(sqlx::query(sql.key_list).fetch_all(pool).await?) })
                    .await?;
            rows.iter().map(key_from_row).collect()
        })
    }

    pub async fn get_key(&self, id: KeyId) -> Result<Option<KeyRecord>> {
        on_pool!(self, reader, |pool, sql| {
            let row = retry_busy(|| async {
                Ok(sqlx::query(sql.key_get)
                    .bind(id)
                    .fetch_optional(pool)
                    .await?)
            })
            .await?;
            row.as_ref().map(key_from_row).transpose()
        })
    }

    /// For authentication: the key and its stored secret hash, revoked keys too (with
    /// `revoked_at` set: the server refuses them). Through the reader pool: every request
    /// authenticates, and SQLite's one writer connection must stay free for writes. A
    /// revocation is still seen at once: in WAL mode each statement of a reader starts a read
    /// transaction that sees every transaction committed before it, so a revocation whose
    /// answer has been sent is visible to the next request, from any process.
    pub async fn key_secret(&self, id: KeyId) -> Result<Option<(KeyRecord, String)>> {
        on_pool!(self, reader, |pool, sql| {
            let row = retry_busy(|| async {
                Ok(sqlx::query(sql.key_secret)
                    .bind(id)
                    .fetch_optional(pool)
                    .await?)
            })
            .await?;
            row.as_ref()
                .map(|r| Ok((key_from_row(r)?, r.col::<String>("secret_sha256")?)))
                .transpose()
        })
    }

    /// Revokes a key (idempotent: the first revocation time stays). [`StoreError::NotFound`]
    /// when there is none.
    pub async fn revoke_key(&self, id: KeyId) -> Result<KeyRecord> {
        on_pool!(self, writer, |pool, sql| {
            let row = retry_busy(|| async {
                Ok(sqlx::query(sql.key_revoke)
                    .bind(id)
                    .bind(now_ms())
                    .fetch_optional(pool)
                    .await?)
            })
            .await?;
            row.as_ref()
                .map(key_from_row)
                .transpose()?
                .ok_or(StoreError::NotFound)
        })
    }

    /// Records a use of the key at `at_ms`: `last_used_at` becomes the later of the stored
    /// time and `at_ms` (requests finish out of order). An unknown key changes nothing.
    pub async fn touch_key(&self, id: KeyId, at_ms: i64) -> Result<()> {
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                sqlx::query(sql.key_touch)
                    .bind(id)
                    .bind(at_ms)
                    .execute(pool)
                    .await?;
                Ok(())
            })
            .await
        })
    }

    /// Keys not revoked.
    pub async fn count_active_keys(&self) -> Result<i64> {
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                Ok(sqlx::query_scalar(sql.key_count_active)
                    .fetch_one(pool)
                    .await?)
            })
            .await
        })
    }
}
