//! The one resolver of references: every id a job input or a stored spec carries (a cabin, a
//! vessel, spectra inline or through a stored vessel, a vessel response's sea state) is read
//! through [`Resolver`], in a stated scope.
//!
//! Invariant: an id outside the scope answers exactly as an id that does not exist (the same
//! 422 at the referring field), so a reference never tells whether something exists. The
//! caller's own references are read in the caller's scope; what a stored thing references
//! (a stored vessel's spectra, a stored vessel response's sea state) is read in the scope of
//! that thing's owner — sharing a vessel shares what its owner made it name, and that was
//! checked in the owner's scope when it was stored.

use analysis::spectra::{kind_fields, sea_state_ref};

use super::*;

/// Reads stored specs in one scope, with every failure at the referring field (422).
#[derive(Clone, Copy)]
pub(super) struct Resolver<'a> {
    store: &'a Store,
    scope: Scope,
}

impl<'a> Resolver<'a> {
    pub(super) fn new(store: &'a Store, scope: Scope) -> Self {
        Resolver { store, scope }
    }

    /// A resolver in the scope of `rec`'s owner, for what `rec` itself references.
    pub(super) fn of_owner(&self, rec: &SpecRecord) -> Self {
        Resolver {
            store: self.store,
            scope: Scope::of_owner(rec.organisation_id),
        }
    }

    /// The spec `id` at `revision` (None = latest). Not found and not visible are the same
    /// answer at `pointer`; a missing revision of a visible spec is named at `rev_pointer`.
    pub(super) async fn record(
        &self,
        collection: Collection,
        pointer: &str,
        rev_pointer: &str,
        id: &str,
        revision: Option<i64>,
    ) -> AppResult<SpecRecord> {
        match find_spec(self.store, self.scope, collection, id, revision).await? {
            Ok(r) => Ok(r),
            Err(Missing::Revision(n)) => Err(invalid(
                rev_pointer,
                format!("{} `{id}` has no revision {n}", collection.as_str()),
            )),
            Err(Missing::Spec) => Err(invalid(
                pointer,
                format!("no {} with id `{id}`", collection.as_str()),
            )),
        }
    }

    /// Whether `id` names a spec of `collection` visible in this scope.
    pub(super) async fn exists(&self, collection: Collection, id: &str) -> AppResult<bool> {
        Ok(find_spec(self.store, self.scope, collection, id, None)
            .await?
            .is_ok())
    }

    /// The stored sea state a vessel response names: `(its kind fields, the revision used)`,
    /// failures at `{prefix}/sea_state_id` or `…/sea_state_revision`.
    pub(super) async fn sea_state(
        &self,
        prefix: &str,
        id: &str,
        revision: Option<i64>,
    ) -> AppResult<(serde_json::Value, i64)> {
        let pointer = format!("{prefix}/sea_state_id");
        let rec = self
            .record(
                Collection::Spectrum,
                &pointer,
                &format!("{prefix}/sea_state_revision"),
                id,
                revision,
            )
            .await
            .map_err(|e| match e {
                // Said as what the field asks for.
                AppError::Invalid(f) if f.errors.iter().any(|f| f.pointer == pointer) => {
                    invalid(&pointer, format!("no sea-state spectrum with id `{id}`"))
                }
                other => other,
            })?;
        let kind = rec.body.get("kind").and_then(|k| k.as_str()).unwrap_or("");
        if !matches!(kind, "jonswap" | "pierson_moskowitz") {
            return Err(invalid(
                &pointer,
                format!("spectrum `{id}` is a `{kind}` spectrum, not a sea state (jonswap or pierson_moskowitz)"),
            ));
        }
        Ok((kind_fields(&rec.body), rec.revision))
    }

    /// A stored spectrum's body for an analysis: a vessel response's pinned sea state inline
    /// (read in the spectrum owner's scope), so the worker sees only inline input.
    pub(super) async fn spectrum_inline(&self, rec: &SpecRecord) -> AppResult<serde_json::Value> {
        let mut body = rec.body.clone();
        if let Some(r) = sea_state_ref(&body).map_err(|e| AppError::Conflict(e.to_string()))? {
            let (sea, _) = self.of_owner(rec).sea_state("", &r.id, r.revision).await?;
            if let Some(o) = body.as_object_mut() {
                o.remove("sea_state_id");
                o.remove("sea_state_revision");
                o.insert("sea_state".into(), sea);
            }
        }
        Ok(body)
    }
}

/// Takes a stored-spec reference `{name}_id` (+ `{name}_revision`) out of a job input:
/// `None` without an id (then a revision alone is refused). The id must be a string, the
/// inline `{name}` absent, the revision an integer ≥ 1; each error names its field.
pub(super) fn take_reference(
    input: &mut serde_json::Map<String, serde_json::Value>,
    name: &str,
) -> AppResult<Option<(String, Option<i64>)>> {
    let (id_key, rev_key) = (format!("{name}_id"), format!("{name}_revision"));
    let Some(id) = input.remove(&id_key) else {
        if input.contains_key(&rev_key) {
            return Err(invalid(
                &format!("/input/{rev_key}"),
                format!("{rev_key} needs {id_key}"),
            ));
        }
        return Ok(None);
    };
    let Some(id) = id.as_str().map(str::to_string) else {
        return Err(invalid(
            &format!("/input/{id_key}"),
            format!("must be a string (the id of a stored {name})"),
        ));
    };
    if input.contains_key(name) {
        return Err(invalid(
            &format!("/input/{name}"),
            format!("give either `{name}` or `{id_key}`, not both"),
        ));
    }
    let rev = match input.remove(&rev_key) {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => match v.as_i64() {
            Some(n) if n >= 1 => Some(n),
            _ => {
                return Err(invalid(
                    &format!("/input/{rev_key}"),
                    "must be an integer ≥ 1",
                ))
            }
        },
    };
    Ok(Some((id, rev)))
}

/// Replaces `cabin_id` (+ `cabin_revision`) by the stored spec; returns the reference used,
/// so the job records which revision it ran on while the worker sees only the inline input.
pub(super) async fn resolve_cabin(
    caller: Resolver<'_>,
    input: &mut serde_json::Map<String, serde_json::Value>,
) -> AppResult<Option<(SpecId, i64)>> {
    let Some((id, rev)) = take_reference(input, "cabin")? else {
        return Ok(None);
    };
    let rec = caller
        .record(
            Collection::Cabin,
            "/input/cabin_id",
            "/input/cabin_revision",
            &id,
            rev,
        )
        .await?;
    if rec.archived_at.is_some() {
        return Err(invalid(
            "/input/cabin_id",
            format!("cabin `{id}` is archived"),
        ));
    }
    input.insert("cabin".into(), rec.body);
    Ok(Some((rec.id, rec.revision)))
}

/// Replaces `vessel_id` (+ `vessel_revision`) by the stored vessel, read in the caller's
/// scope. Returns the resolver for the vessel's own references: its owner's for a stored
/// vessel, the caller's for an inline one.
pub(super) async fn resolve_vessel<'a>(
    caller: Resolver<'a>,
    input: &mut serde_json::Map<String, serde_json::Value>,
) -> AppResult<Resolver<'a>> {
    let Some((id, rev)) = take_reference(input, "vessel")? else {
        return Ok(caller);
    };
    let rec = caller
        .record(
            Collection::Vessel,
            "/input/vessel_id",
            "/input/vessel_revision",
            &id,
            rev,
        )
        .await?;
    let owner = caller.of_owner(&rec);
    input.insert("vessel".into(), rec.body);
    Ok(owner)
}

/// Replaces the input's `spectrum_ids` and the vessel's `spectrum_ids` by their stored bodies
/// at their latest revisions (a vessel response with its pinned sea state inline), appended
/// to `spectra`, so the worker sees only inline input. The input's own ids are read by
/// `caller`, the vessel's by `vessel` ([`resolve_vessel`]).
pub(super) async fn resolve_spectra(
    caller: Resolver<'_>,
    vessel: Resolver<'_>,
    input: &mut serde_json::Map<String, serde_json::Value>,
) -> AppResult<()> {
    // (pointer, id, who reads it)
    let mut ids: Vec<(String, String, Resolver<'_>)> = Vec::new();
    if let Some(v) = input.remove("spectrum_ids") {
        let Some(list) = v.as_array() else {
            return Err(invalid(
                "/input/spectrum_ids",
                "must be an array of spectrum ids",
            ));
        };
        for (i, x) in list.iter().enumerate() {
            let Some(x) = x.as_str() else {
                return Err(invalid(
                    &format!("/input/spectrum_ids/{i}"),
                    "must be a string",
                ));
            };
            ids.push((format!("/input/spectrum_ids/{i}"), x.to_string(), caller));
        }
    }
    if let Some(list) = input
        .get("vessel")
        .and_then(|v| v.get("spectrum_ids"))
        .and_then(|v| v.as_array())
    {
        for (i, x) in list.iter().enumerate() {
            let pointer = format!("/input/vessel/spectrum_ids/{i}");
            let Some(x) = x.as_str() else {
                return Err(invalid(&pointer, "must be a string"));
            };
            ids.push((pointer, x.to_string(), vessel));
        }
    }
    if ids.is_empty() {
        return Ok(());
    }
    let mut spectra = match input.remove("spectra") {
        None => Vec::new(),
        Some(serde_json::Value::Array(a)) => a,
        Some(_) => return Err(invalid("/input/spectra", "must be an array")),
    };
    for (pointer, id, by) in ids {
        let rec = by
            .record(Collection::Spectrum, &pointer, &pointer, &id, None)
            .await?;
        let body = by.spectrum_inline(&rec).await?;
        spectra.push(serde_json::json!({"id": rec.id.to_string(), "revision": rec.revision, "spectrum": body}));
    }
    input.insert("spectra".into(), serde_json::Value::Array(spectra));
    Ok(())
}
