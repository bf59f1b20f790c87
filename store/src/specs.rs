//! The spec repositories (cabins and vessels): immutable revisions, archiving, cursor pages.

use crate::db::{now_ms, WritePool};
use crate::error::{retry_busy, Result, StoreError};
use crate::records::{spec_from_row, Collection, SpecId, SpecRecord};
use crate::sql::on_pool;
use crate::Store;

impl Store {
    /// Stores a new spec at revision 1.
    pub async fn create_spec(
        &self,
        collection: Collection,
        body: &serde_json::Value,
    ) -> Result<SpecRecord> {
        let id = SpecId::new();
        let text = body.to_string();
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                let now = now_ms();
                let mut tx = pool.begin_write().await?;
                sqlx::query(sql.spec_insert)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(now)
                    .execute(&mut *tx)
                    .await?;
                sqlx::query(sql.spec_revision_insert)
                    .bind(id)
                    .bind(1i64)
                    .bind(&text)
                    .bind(now)
                    .execute(&mut *tx)
                    .await?;
                tx.commit().await?;
                Ok(())
            })
            .await?
        });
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
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                let now = now_ms();
                let mut tx = pool.begin_write().await?;
                let rev: Option<i64> = sqlx::query_scalar(sql.spec_bump_revision)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(now)
                    .fetch_optional(&mut *tx)
                    .await?;
                let Some(rev) = rev else {
                    let state: Option<Option<i64>> = sqlx::query_scalar(sql.spec_state)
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
                sqlx::query(sql.spec_revision_insert)
                    .bind(id)
                    .bind(rev)
                    .bind(&text)
                    .bind(now)
                    .execute(&mut *tx)
                    .await?;
                tx.commit().await?;
                Ok(())
            })
            .await?
        });
        self.latest_written(collection, id).await
    }

    /// A spec at `revision` (None = latest).
    pub async fn get_spec(
        &self,
        collection: Collection,
        id: SpecId,
        revision: Option<i64>,
    ) -> Result<Option<SpecRecord>> {
        self.get_spec_on(false, collection, id, revision).await
    }

    /// The latest revision read through the writer, which has seen this process's writes.
    async fn latest_written(&self, collection: Collection, id: SpecId) -> Result<SpecRecord> {
        self.get_spec_on(true, collection, id, None)
            .await?
            .ok_or(StoreError::NotFound)
    }

    async fn get_spec_on(
        &self,
        written: bool,
        collection: Collection,
        id: SpecId,
        revision: Option<i64>,
    ) -> Result<Option<SpecRecord>> {
        macro_rules! read {
            ($pool:expr, $sql:expr) => {{
                let row = retry_busy(|| async {
                    Ok(sqlx::query($sql.spec_get)
                        .bind(id)
                        .bind(collection.as_str())
                        .bind(revision)
                        .fetch_optional($pool)
                        .await?)
                })
                .await?;
                row.as_ref().map(spec_from_row).transpose()
            }};
        }
        if written {
            on_pool!(self, writer, |pool, sql| read!(pool, sql))
        } else {
            on_pool!(self, reader, |pool, sql| read!(pool, sql))
        }
    }

    /// A page of specs after the cursor `after` (an id), at most `limit`.
    pub async fn list_specs(
        &self,
        collection: Collection,
        after: Option<&str>,
        limit: i64,
        include_archived: bool,
    ) -> Result<Vec<SpecRecord>> {
        on_pool!(self, reader, |pool, sql| {
            let rows = retry_busy(|| async {
                Ok(sqlx::query(sql.spec_list)
                    .bind(collection.as_str())
                    .bind(after)
                    .bind(include_archived)
                    .bind(limit)
                    .fetch_all(pool)
                    .await?)
            })
            .await?;
            rows.iter().map(spec_from_row).collect()
        })
    }

    /// Archives a spec (idempotent). [`StoreError::NotFound`] when there is none.
    pub async fn archive_spec(&self, collection: Collection, id: SpecId) -> Result<()> {
        let done = on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                Ok(sqlx::query(sql.spec_archive)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(now_ms())
                    .execute(pool)
                    .await?
                    .rows_affected())
            })
            .await?
        });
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
        let (s, _db) = crate::diag::TestDatabase::open().await;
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
