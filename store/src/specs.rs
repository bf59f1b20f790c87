//! The spec repositories (cabins and vessels): immutable revisions, archiving, cursor pages.

use sqlx::sqlite::SqlitePool;

use crate::db::{begin_immediate, now_ms};
use crate::error::{retry_busy, Result, StoreError};
use crate::records::{spec_from_row, Collection, SpecId, SpecRecord};
use crate::Store;

/// Writes one immutable revision body.
async fn insert_revision(
    tx: &mut sqlx::SqliteConnection,
    id: SpecId,
    revision: i64,
    body: &str,
    now: i64,
) -> Result<()> {
    sqlx::query(include_str!("../sql/spec_revision_insert.sql"))
        .bind(id)
        .bind(revision)
        .bind(body)
        .bind(now)
        .execute(&mut *tx)
        .await?;
    Ok(())
}

impl Store {
    /// Stores a new spec at revision 1.
    pub async fn create_spec(
        &self,
        collection: Collection,
        body: &serde_json::Value,
    ) -> Result<SpecRecord> {
        let id = SpecId::new();
        let text = body.to_string();
        let pool = &self.writer;
        retry_busy(|| async {
            let now = now_ms();
            let mut tx = begin_immediate(pool).await?;
            sqlx::query(include_str!("../sql/spec_insert.sql"))
                .bind(id)
                .bind(collection.as_str())
                .bind(now)
                .execute(&mut *tx)
                .await?;
            insert_revision(&mut tx, id, 1, &text, now).await?;
            tx.commit().await?;
            Ok(())
        })
        .await?;
        self.latest_written(collection, id).await
    }

    /// Adds a revision (the old ones stay). An archived spec refuses ([`StoreError::Conflict`]).
    pub async fn revise_spec(
        &self,
        collection: Collection,
        id: SpecId,
        body: &serde_json::Value,
    ) -> Result<SpecRecord> {
        let text = body.to_string();
        let pool = &self.writer;
        retry_busy(|| async {
            let now = now_ms();
            let mut tx = begin_immediate(pool).await?;
            let rev: Option<i64> =
                sqlx::query_scalar(include_str!("../sql/spec_bump_revision.sql"))
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(now)
                    .fetch_optional(&mut *tx)
                    .await?;
            let Some(rev) = rev else {
                let state: Option<Option<i64>> =
                    sqlx::query_scalar(include_str!("../sql/spec_state.sql"))
                        .bind(id)
                        .bind(collection.as_str())
                        .fetch_optional(&mut *tx)
                        .await?;
                return Err(match state {
                    None => StoreError::NotFound,
                    Some(_) => StoreError::Conflict(format!(
                        "{} {id} is archived; archived specs take no new revisions",
                        collection.as_str()
                    )),
                });
            };
            insert_revision(&mut tx, id, rev, &text, now).await?;
            tx.commit().await?;
            Ok(())
        })
        .await?;
        self.latest_written(collection, id).await
    }

    /// A spec at `revision` (None = latest).
    pub async fn get_spec(
        &self,
        collection: Collection,
        id: SpecId,
        revision: Option<i64>,
    ) -> Result<Option<SpecRecord>> {
        self.get_spec_on(&self.reader, collection, id, revision)
            .await
    }

    /// The latest revision read through the writer, which has seen this process's writes.
    async fn latest_written(&self, collection: Collection, id: SpecId) -> Result<SpecRecord> {
        self.get_spec_on(&self.writer, collection, id, None)
            .await?
            .ok_or(StoreError::NotFound)
    }

    async fn get_spec_on(
        &self,
        pool: &SqlitePool,
        collection: Collection,
        id: SpecId,
        revision: Option<i64>,
    ) -> Result<Option<SpecRecord>> {
        let row = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/spec_get.sql"))
                .bind(id)
                .bind(collection.as_str())
                .bind(revision)
                .fetch_optional(pool)
                .await?)
        })
        .await?;
        row.as_ref().map(spec_from_row).transpose()
    }

    /// A page of specs after the cursor `after` (an id), at most `limit`.
    pub async fn list_specs(
        &self,
        collection: Collection,
        after: Option<&str>,
        limit: i64,
        include_archived: bool,
    ) -> Result<Vec<SpecRecord>> {
        let pool = &self.reader;
        let rows = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/spec_list.sql"))
                .bind(collection.as_str())
                .bind(after)
                .bind(include_archived)
                .bind(limit)
                .fetch_all(pool)
                .await?)
        })
        .await?;
        rows.iter().map(spec_from_row).collect()
    }

    /// Archives a spec (idempotent). [`StoreError::NotFound`] when there is none.
    pub async fn archive_spec(&self, collection: Collection, id: SpecId) -> Result<()> {
        let pool = &self.writer;
        let done = retry_busy(|| async {
            Ok(sqlx::query(include_str!("../sql/spec_archive.sql"))
                .bind(id)
                .bind(collection.as_str())
                .bind(now_ms())
                .execute(pool)
                .await?
                .rows_affected())
        })
        .await?;
        if done == 0 {
            Err(StoreError::NotFound)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn revisions_keep_old_bodies_and_archived_specs_refuse_new_ones() {
        let dir = tempfile::tempdir().unwrap();
        let s = Store::open(&format!("sqlite://{}", dir.path().join("s.db").display()))
            .await
            .unwrap();
        // A fresh database holds the default catalogue's revisions already.
        let seeded = s.counts().await.unwrap().spec_revisions;
        let a = s
            .create_spec(Collection::Vessel, &serde_json::json!({"v": 1}))
            .await
            .unwrap();
        let b = s
            .revise_spec(Collection::Vessel, a.id, &serde_json::json!({"v": 2}))
            .await
            .unwrap();
        assert_eq!((b.revision, b.latest_revision), (2, 2));
        let old = s
            .get_spec(Collection::Vessel, a.id, Some(1))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(old.body, serde_json::json!({"v": 1}));
        assert!(
            s.get_spec(Collection::Cabin, a.id, None)
                .await
                .unwrap()
                .is_none(),
            "collections are separate"
        );
        s.archive_spec(Collection::Vessel, a.id).await.unwrap();
        assert!(matches!(
            s.revise_spec(Collection::Vessel, a.id, &serde_json::json!({"v": 3}))
                .await,
            Err(StoreError::Conflict(_))
        ));
        assert!(matches!(
            s.revise_spec(Collection::Vessel, SpecId::new(), &serde_json::json!({}))
                .await,
            Err(StoreError::NotFound)
        ));
        assert_eq!(s.counts().await.unwrap().spec_revisions, seeded + 2);
    }
}
