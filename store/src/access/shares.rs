//! Shares of specs (vessels, spectra) with supplier organisations.

use super::ShareRefused;
use crate::db::{now_ms, on_pool, WritePool};
use crate::error::{retry_busy, Result};
use crate::records::{
    organisation_from_row, Collection, OrgId, OrgKind, OrganisationRecord, SpecId,
};
use crate::Store;

impl Store {
    /// Shares a spec with a supplier, which then reads it (idempotent); see [`Store::set_share`].
    pub async fn share_spec(
        &self,
        collection: Collection,
        id: SpecId,
        org: OrgId,
    ) -> Result<Result<(), ShareRefused>> {
        self.set_share(collection, id, org, true).await
    }

    /// Ends a share (idempotent); see [`Store::set_share`].
    pub async fn unshare_spec(
        &self,
        collection: Collection,
        id: SpecId,
        org: OrgId,
    ) -> Result<Result<(), ShareRefused>> {
        self.set_share(collection, id, org, false).await
    }

    /// Shares a spec with a supplier organisation (`shared`) or ends the share, idempotent
    /// both ways. The organisation and the spec are checked in the same transaction as the
    /// write, and a refusal says which check failed (the organisation first), so the server
    /// answers an unknown organisation or spec with 404 and the yard with 422 without
    /// reading either itself.
    pub async fn set_share(
        &self,
        collection: Collection,
        id: SpecId,
        org: OrgId,
        shared: bool,
    ) -> Result<Result<(), ShareRefused>> {
        on_pool!(self, writer, |pool, sql| {
            retry_busy(|| async {
                let mut tx = pool.begin_write().await?;
                let row = sqlx::query(sql.organisation_get)
                    .bind(org)
                    .fetch_optional(&mut *tx)
                    .await?;
                match row.as_ref().map(organisation_from_row).transpose()? {
                    None => return Ok(Err(ShareRefused::NoOrganisation)),
                    Some(o) if o.kind != OrgKind::Supplier => return Ok(Err(ShareRefused::Yard)),
                    Some(_) => {}
                }
                let state: Option<Option<i64>> = sqlx::query_scalar(sql.spec_state)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(None::<OrgId>)
                    .fetch_optional(&mut *tx)
                    .await?;
                if state.is_none() {
                    return Ok(Err(ShareRefused::NoSpec));
                }
                if shared {
                    sqlx::query(sql.share_insert)
                        .bind(id)
                        .bind(org)
                        .bind(now_ms())
                        .execute(&mut *tx)
                        .await?;
                } else {
                    sqlx::query(sql.share_delete)
                        .bind(id)
                        .bind(org)
                        .execute(&mut *tx)
                        .await?;
                }
                tx.commit().await?;
                Ok(Ok(()))
            })
            .await
        })
    }

    /// The organisations a spec is shared with, by name; `None` when there is no such spec.
    pub async fn list_shares(
        &self,
        collection: Collection,
        id: SpecId,
    ) -> Result<Option<Vec<OrganisationRecord>>> {
        on_pool!(self, reader, |pool, sql| {
            retry_busy(|| async {
                // Specs are never deleted (only archived): once seen, the spec stays, so the
                // two reads need no transaction.
                let state: Option<Option<i64>> = sqlx::query_scalar(sql.spec_state)
                    .bind(id)
                    .bind(collection.as_str())
                    .bind(None::<OrgId>)
                    .fetch_optional(pool)
                    .await?;
                if state.is_none() {
                    return Ok(None);
                }
                let rows = sqlx::query(sql.share_list).bind(id).fetch_all(pool).await?;
                rows.iter()
                    .map(organisation_from_row)
                    .collect::<Result<Vec<_>>>()
                    .map(Some)
            })
            .await
        })
    }
}
