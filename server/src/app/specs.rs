//! Stored specs (cabins, vessels, spectra) with their revisions, archive and shares.

use super::*;

pub(super) fn spec_not_found(collection: Collection, id: &str) -> AppError {
    AppError::NotFound(format!("no {} with id `{id}`", collection.as_str()))
}

/// A spec id as a client wrote it; one the store cannot have made names no spec.
pub(super) fn spec_id(collection: Collection, id: &str) -> AppResult<SpecId> {
    SpecId::parse(id).ok_or_else(|| spec_not_found(collection, id))
}

/// The full validation of a spec body (every broken rule, by pointer): nothing invalid is stored.
pub(super) fn validate_spec(collection: Collection, body: &serde_json::Value) -> AppResult<()> {
    match collection {
        Collection::Cabin => {
            let cabin = analysis::cabin::Cabin::from_json(body, "")?;
            analysis::modal::check_storable(&cabin, "")?
        }
        Collection::Vessel => analysis::vessel::Vessel::from_json(body, "").map(|_| ())?,
        // Provenance and kind together; a `sea_state_id` must have been resolved first
        // ([`create_spectrum`]), so one left here is refused at its pointer.
        Collection::Spectrum => analysis::spectra::SpectrumEntry::from_json(body).map(|_| ())?,
    }
    Ok(())
}

/// Stores a new, validated spec at revision 1.
/// The caller's organisation owns it; a supplier's cabin is seen by its organisation and the
/// yard only.
pub async fn create_spec(
    store: &Store,
    who: &Author,
    collection: Collection,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    validate_spec(collection, &body)?;
    check_vessel_references(Resolver::new(store, who.scope()), collection, &body).await?;
    Ok(store
        .create_spec(collection, &body, who.organisation_id, who)
        .await?)
}

/// Why [`find_spec`] found nothing.
pub(super) enum Missing {
    /// No spec with this id in the scope (outside it is the same as nowhere).
    Spec,
    /// The spec is visible, but has no such revision.
    Revision(i64),
}

/// A spec at `revision` (None = latest) in `scope`, or what is missing: the spec, or only the
/// revision of a visible spec. An id the store cannot have made is a missing spec.
pub(super) async fn find_spec(
    store: &Store,
    scope: Scope,
    collection: Collection,
    id: &str,
    revision: Option<i64>,
) -> AppResult<Result<SpecRecord, Missing>> {
    let Some(sid) = SpecId::parse(id) else {
        return Ok(Err(Missing::Spec));
    };
    if let Some(r) = store.get_spec(collection, sid, revision, scope).await? {
        return Ok(Ok(r));
    }
    Ok(Err(match revision {
        Some(n)
            if store
                .get_spec(collection, sid, None, scope)
                .await?
                .is_some() =>
        {
            Missing::Revision(n)
        }
        _ => Missing::Spec,
    }))
}

/// A spec at `revision` (None = latest); the error tells a missing spec from a missing revision.
/// A spec outside `scope` is not found, exactly as one that does not exist.
pub async fn get_spec(
    store: &Store,
    scope: Scope,
    collection: Collection,
    id: &str,
    revision: Option<i64>,
) -> AppResult<SpecRecord> {
    match find_spec(store, scope, collection, id, revision).await? {
        Ok(r) => Ok(r),
        Err(Missing::Revision(n)) => Err(AppError::NotFound(format!(
            "{} `{id}` has no revision {n}",
            collection.as_str()
        ))),
        Err(Missing::Spec) => Err(spec_not_found(collection, id)),
    }
}

/// One page of specs and the cursor of the next (None on the last page).
pub async fn list_specs(
    store: &Store,
    scope: Scope,
    collection: Collection,
    cursor: Option<&str>,
    limit: i64,
    include_archived: bool,
) -> AppResult<(Vec<SpecRecord>, Option<String>)> {
    let items = store
        .list_specs(collection, cursor, limit + 1, include_archived, scope)
        .await?;
    Ok(page(items, limit, |r| r.id.to_string()))
}

/// Adds a validated revision.
/// Only its owner's organisation (or the yard) may revise a spec; to anyone else it is not
/// found.
pub async fn revise_spec(
    store: &Store,
    who: &Author,
    collection: Collection,
    id: &str,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    validate_spec(collection, &body)?;
    check_vessel_references(Resolver::new(store, who.scope()), collection, &body).await?;
    match store
        .revise_spec(
            collection,
            spec_id(collection, id)?,
            &body,
            who.scope(),
            who,
        )
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(collection, id)),
        other => Ok(other?),
    }
}

/// Archives a spec (idempotent).
pub async fn archive_spec(
    store: &Store,
    scope: Scope,
    collection: Collection,
    id: &str,
) -> AppResult<()> {
    match store
        .archive_spec(collection, spec_id(collection, id)?, scope)
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(collection, id)),
        other => Ok(other?),
    }
}

/// Every revision of a spec, oldest first, each with who made it.
pub async fn list_revisions(
    store: &Store,
    scope: Scope,
    collection: Collection,
    id: &str,
) -> AppResult<Vec<RevisionRecord>> {
    store
        .list_revisions(collection, spec_id(collection, id)?, scope)
        .await?
        .ok_or_else(|| spec_not_found(collection, id))
}

/// Shares a vessel or spectrum with a supplier organisation (`shared`), or withdraws the share;
/// idempotent both ways. The store checks the organisation and the spec in the write's
/// transaction; an id that names neither is a 404, the yard a 422.
pub async fn set_share(
    store: &Store,
    collection: Collection,
    id: &str,
    organisation_id: &str,
    shared: bool,
) -> AppResult<()> {
    let no_org = || AppError::NotFound(format!("no organisation with id `{organisation_id}`"));
    let sid = spec_id(collection, id)?;
    let org = OrgId::parse(organisation_id).ok_or_else(no_org)?;
    match store.set_share(collection, sid, org, shared).await? {
        Ok(()) => Ok(()),
        Err(ShareRefused::NoOrganisation) => Err(no_org()),
        Err(ShareRefused::Yard) => Err(invalid(
            "/organisation_id",
            "the yard sees every spec already; share with a supplier organisation",
        )),
        Err(ShareRefused::NoSpec) => Err(spec_not_found(collection, id)),
    }
}

/// The organisations a vessel or spectrum is shared with.
pub async fn list_shares(
    store: &Store,
    collection: Collection,
    id: &str,
) -> AppResult<Vec<OrganisationRecord>> {
    store
        .list_shares(collection, spec_id(collection, id)?)
        .await?
        .ok_or_else(|| spec_not_found(collection, id))
}

/// Cuts a `limit + 1` fetch to `limit` and names the cursor of the next page.
pub(super) fn page<T>(
    mut items: Vec<T>,
    limit: i64,
    cursor: impl Fn(&T) -> String,
) -> (Vec<T>, Option<String>) {
    let next = if items.len() as i64 > limit {
        items.truncate(limit as usize);
        items.last().map(cursor)
    } else {
        None
    };
    (items, next)
}
