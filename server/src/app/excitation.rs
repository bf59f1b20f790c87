//! A vessel's excitation: its spectra references and the bands and windows.

use super::*;

/// A vessel's `spectrum_ids` must name stored spectra (422 at `/spectrum_ids/i`): a vessel
/// that points at nothing would show an excitation without its sea. Read in the writer's scope.
pub(super) async fn check_vessel_references(
    writer: Resolver<'_>,
    collection: Collection,
    body: &serde_json::Value,
) -> AppResult<()> {
    if collection != Collection::Vessel {
        return Ok(());
    }
    let ids = body["spectrum_ids"].as_array().cloned().unwrap_or_default();
    let mut errs = analysis::error::Errors::default();
    for (i, id) in ids.iter().enumerate() {
        let id = id.as_str().unwrap_or_default();
        let found = writer.exists(Collection::Spectrum, id).await?;
        errs.rule(
            &format!("/spectrum_ids/{i}"),
            found,
            format!("no spectrum with id `{id}`"),
        );
    }
    Ok(errs.into_result()?)
}

/// A stored spectrum at `revision` (None = latest) for the excitation view, parsed as the
/// samples endpoint parses it (sea state resolved at its pinned revision), read in `scope`.
pub(super) async fn resolve_spectrum(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
) -> AppResult<analysis::excitation::SpectrumRef> {
    let (rec, spectrum) = load_spectrum_record(store, scope, cache, id, revision).await?;
    Ok(analysis::excitation::SpectrumRef {
        id: id.to_string(),
        name: rec.body["name"].as_str().map(str::to_string),
        kind: rec.body["kind"].as_str().unwrap_or_default().to_string(),
        spectrum: (*spectrum).clone(),
    })
}

/// The excitation view of a vessel at `revision` (None = latest): its sources' bands, its
/// spectra (each at its latest revision) and the isolation windows narrowed by `margin`.
/// The vessel is read in `scope`; its spectra come with it (read in its owner's scope).
pub async fn vessel_excitation(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
    margin: f64,
) -> AppResult<analysis::excitation::Excitation> {
    let rec = get_spec(store, scope, Collection::Vessel, id, revision).await?;
    let vessel = analysis::vessel::Vessel::from_json(&rec.body, "")
        .map_err(|e| AppError::Conflict(format!("stored vessel `{id}` does not validate: {e}")))?;
    let mut spectra = Vec::new();
    let owner = Scope::of_owner(rec.organisation_id);
    for sid in vessel.spectrum_ids() {
        spectra.push(resolve_spectrum(store, owner, cache, sid, None).await?);
    }
    Ok(analysis::excitation::excitation(&vessel, &spectra, margin))
}
