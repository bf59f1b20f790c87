//! Organisations: the yard (fixed id [`YARD`](crate::YARD)) and its suppliers.

use crate::db::{now_ms, on_pool};
use crate::error::{is_unique_violation, retry_busy, Result, StoreError};
use crate::records::{organisation_from_row, OrgId, OrgKind, OrganisationRecord};
use crate::Store;

impl Store {
    /// A new supplier organisation. [`StoreError::Conflict`] when the name is taken.
    pub async fn create_organisation(&self, name: &str) -> Result<OrganisationRecord> {
        let id = OrgId::new();
        let row = on_pool!(self, writer, |pool, sql| {
            let row = retry_busy(|| async {
                match sqlx::query(sql.organisation_insert)
                    .bind(id)
                    .bind(name)
                    .bind(OrgKind::Supplier.as_str())
                    .bind(now_ms())
                    .fetch_one(pool)
                    .await
                {
                    Err(e) if is_unique_violation(&e) => Ok(None),
                    other => Ok(Some(other?)),
                }
            })
            .await?;
            row.as_ref().map(organisation_from_row).transpose()?
        });
        row.ok_or_else(|| {
            StoreError::Conflict(format!("an organisation named `{name}` exists already"))
        })
    }

    /// Every organisation, the yard first, then in creation order.
    pub async fn list_organisations(&self) -> Result<Vec<OrganisationRecord>> {
        on_pool!(self, reader, |pool, sql| {
            let rows = retry_busy(|| async {
                Ok(sqlx::query(sql.organisation_list).fetch_all(pool).await?)
            })
            .await?;
            rows.iter().map(organisation_from_row).collect()
        })
    }

    pub async fn get_organisation(&self, id: OrgId) -> Result<Option<OrganisationRecord>> {
        on_pool!(self, reader, |pool, sql| {
            let row = retry_busy(|| async {
                Ok(sqlx::query(sql.organisation_get)
                    .bind(id)
                    .fetch_optional(pool)
                    .await?)
            })
            .await?;
            row.as_ref().map(organisation_from_row).transpose()
        })
    }

    /// An organisation read through the writer (it has seen this process's writes).
    pub(super) async fn organisation_written(
        &self,
        id: OrgId,
    ) -> Result<Option<OrganisationRecord>> {
        on_pool!(self, writer, |pool, sql| {
            let row = retry_busy(|| async {
                Ok(sqlx::query(sql.organisation_get)
                    .bind(id)
                    .fetch_optional(pool)
                    .await?)
            })
            .await?;
            row.as_ref().map(organisation_from_row).transpose()
        })
    }
}
