//! The spec repositories (cabins, vessels, spectra): immutable revisions with their authors,
//! archiving, cursor pages, each read and write within a [`Scope`] (the filter is in the
//! statements, so an invisible spec answers exactly as a missing one and pages stay full).

use crate::db::on_pool;
use crate::db::{now_ms, WritePool};
use crate::error::{retry_busy, Result, StoreError};
use crate::records::{
    revision_from_row, spec_from_row, Author, Collection, OrgId, RevisionRecord, Scope, SpecId,
    SpecRecord,
};
use crate::Store;

impl Store {
    /// Stores a new spec at revision 1, owned by `owner`, written by `author`.
    pub async fn create_spec(
        &self,
        collection: Collection,
        body: &serde_json::Value,
        owner: OrgId,
        author: &Author,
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
                    .bind(owner)
                    .execute(&mut *tx)
                    .await?;
                sqlx::query(sql.spec_revision_insert)
                    .bind(id)
                    .bind(1i64)
                    .bind(&text)
                    .bind(now)
                    .bind(author.key_id)
                    .bind(&author.name)
                    .bind(author.role.as_str())
                    .bind(author.organisation_id)
                    .execute(&mut *tx)
                    .await?;
                tx.commit().await?;
                Ok(())
            })
            .await?
        });
        self.latest_written(collection, id).await
    }

    /// Adds a revision by `author` (the old ones stay). [`StoreError::NotFound`] when `scope`
    /// may not write the spec (a supplier writes only its own specs, not those shared with
    /// it); an archived spec refuses ([`StoreError::Conflict`]).
    pub async fn revise_spec(
        &self,
        collection: Collection,
        id: SpecId,
        body: &serde_json::Value,
        scope: Scope,
        author: &Author,
    ) -> Result<SpecRecord> {
        let org = scope.org_filter();
        let text = body.to_string();
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                let now = now_ms();
                let mut tx = pool.begin_write().await?;
                let rev: Option<i64> = sqlx::query_scalar(sql.spec_bump_revision)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(now)
                    .bind(org)
                    .fetch_optional(&mut *tx)
                    .await?;
                let Some(rev) = rev else {
                    let state: Option<Option<i64>> = sqlx::query_scalar(sql.spec_state)
                        .bind(id)
                        .bind(collection.as_str())
                        .bind(org)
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
                    .bind(author.key_id)
                    .bind(&author.name)
                    .bind(author.role.as_str())
                    .bind(author.organisation_id)
                    .execute(&mut *tx)
                    .await?;
                tx.commit().await?;
                Ok(())
            })
            .await?
        });
        self.latest_written(collection, id).await
    }

    /// A spec at `revision` (None = latest), if `scope` reads it (a supplier reads its own
    /// specs and those shared with it); `None` otherwise, as for a missing one.
    pub async fn get_spec(
        &self,
        collection: Collection,
        id: SpecId,
        revision: Option<i64>,
        scope: Scope,
    ) -> Result<Option<SpecRecord>> {
        self.get_spec_on(false, collection, id, revision, scope)
            .await
    }

    /// The latest revision read through the writer, which has seen this process's writes.
    async fn latest_written(&self, collection: Collection, id: SpecId) -> Result<SpecRecord> {
        self.get_spec_on(true, collection, id, None, Scope::Yard)
            .await?
            .ok_or(StoreError::NotFound)
    }

    async fn get_spec_on(
        &self,
        written: bool,
        collection: Collection,
        id: SpecId,
        revision: Option<i64>,
        scope: Scope,
    ) -> Result<Option<SpecRecord>> {
        let org = scope.org_filter();
        macro_rules! read {
            ($pool:expr, $sql:expr) => {{
                let row = retry_busy(|| async {
                    Ok(sqlx::query($sql.spec_get)
                        .bind(id)
                        .bind(collection.as_str())
                        .bind(revision)
                        .bind(org)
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

    /// A page of the specs `scope` reads after the cursor `after` (an id), at most `limit`.
    pub async fn list_specs(
        &self,
        collection: Collection,
        after: Option<&str>,
        limit: i64,
        include_archived: bool,
        scope: Scope,
    ) -> Result<Vec<SpecRecord>> {
        let org = scope.org_filter();
        on_pool!(self, reader, |pool, sql| {
            let rows = retry_busy(|| async {
                Ok(sqlx::query(sql.spec_list)
                    .bind(collection.as_str())
                    .bind(after)
                    .bind(include_archived)
                    .bind(limit)
                    .bind(org)
                    .fetch_all(pool)
                    .await?)
            })
            .await?;
            rows.iter().map(spec_from_row).collect()
        })
    }

    /// Archives a spec (idempotent). [`StoreError::NotFound`] when there is none or `scope`
    /// may not write it.
    pub async fn archive_spec(
        &self,
        collection: Collection,
        id: SpecId,
        scope: Scope,
    ) -> Result<()> {
        let org = scope.org_filter();
        let done = on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                Ok(sqlx::query(sql.spec_archive)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(now_ms())
                    .bind(org)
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

    /// The revisions of a spec `scope` reads, oldest first, with their authors; `None` when
    /// there is no such spec or it is not visible.
    pub async fn list_revisions(
        &self,
        collection: Collection,
        id: SpecId,
        scope: Scope,
    ) -> Result<Option<Vec<RevisionRecord>>> {
        let org = scope.org_filter();
        let revisions: Vec<RevisionRecord> = on_pool!(self, reader, |pool, sql| {
            let rows = retry_busy(|| async {
                Ok(sqlx::query(sql.spec_revision_list)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(org)
                    .fetch_all(pool)
                    .await?)
            })
            .await?;
            rows.iter()
                .map(revision_from_row)
                .collect::<Result<Vec<_>>>()?
        });
        // A spec always has its first revision: no row means no visible spec.
        Ok((!revisions.is_empty()).then_some(revisions))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::records::YARD;

    #[tokio::test]
    async fn revisions_keep_old_bodies_and_archived_specs_refuse_new_ones() {
        let (s, _db) = crate::diag::TestDatabase::open().await;
        // A fresh database holds the default catalogue's revisions already.
        let seeded = s.counts().await.unwrap().spec_revisions;
        let a = s
            .create_spec(
                Collection::Vessel,
                &serde_json::json!({"v": 1}),
                YARD,
                &Author::local_engineer(),
            )
            .await
            .unwrap();
        let b = s
            .revise_spec(
                Collection::Vessel,
                a.id,
                &serde_json::json!({"v": 2}),
                Scope::Yard,
                &Author::local_engineer(),
            )
            .await
            .unwrap();
        assert_eq!((b.revision, b.latest_revision), (2, 2));
        let old = s
            .get_spec(Collection::Vessel, a.id, Some(1), Scope::Yard)
            .await
            .unwrap()
            .unwrap();
        assert_eq!(old.body, serde_json::json!({"v": 1}));
        assert!(
            s.get_spec(Collection::Cabin, a.id, None, Scope::Yard)
                .await
                .unwrap()
                .is_none(),
            "collections are separate"
        );
        s.archive_spec(Collection::Vessel, a.id, Scope::Yard)
            .await
            .unwrap();
        assert!(matches!(
            s.revise_spec(
                Collection::Vessel,
                a.id,
                &serde_json::json!({"v": 3}),
                Scope::Yard,
                &Author::local_engineer(),
            )
            .await,
            Err(StoreError::Conflict(_))
        ));
        assert!(matches!(
            s.revise_spec(
                Collection::Vessel,
                SpecId::new(),
                &serde_json::json!({}),
                Scope::Yard,
                &Author::local_engineer(),
            )
            .await,
            Err(StoreError::NotFound)
        ));
        assert_eq!(s.counts().await.unwrap().spec_revisions, seeded + 2);
    }
}
