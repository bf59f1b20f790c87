//! The spectrum catalogue: sea-state references, samples and statistics.

use super::*;
use analysis::spectra::{
    sea_state_ref, Moments, Quantity, SampleError, SampledSpectrum, Spectrum, SpectrumEntry,
};

/// Checks a spectrum body against the store and returns what is stored: `vessel_id` must
/// name a stored vessel, a `sea_state_id` a stored sea state, whose revision is pinned into
/// the body so that the spectrum means the same thing when a later revision of the sea state
/// appears. The whole body is then validated; nothing is written here. The references are
/// read in the writer's scope.
pub(super) async fn prepare_spectrum(
    writer: Resolver<'_>,
    mut body: serde_json::Value,
) -> AppResult<serde_json::Value> {
    let mut errs = analysis::error::Errors::default();
    if let Some(v) = body.get("vessel_id").and_then(|v| v.as_str()) {
        let found = writer.exists(Collection::Vessel, v).await?;
        errs.rule("/vessel_id", found, format!("no vessel with id `{v}`"));
    }
    let mut resolved = None;
    let mut reference_failed = false;
    match sea_state_ref(&body) {
        Err(e) => {
            reference_failed = true;
            errs.0.extend(e.errors)
        }
        Ok(None) => {}
        Ok(Some(r)) => match writer.sea_state("", &r.id, r.revision).await {
            Ok((sea, rev)) => {
                body["sea_state_revision"] = rev.into();
                resolved = Some(sea);
            }
            Err(AppError::Invalid(e)) => {
                reference_failed = true;
                errs.0.extend(e.errors)
            }
            Err(other) => return Err(other),
        },
    }
    let parsed = SpectrumEntry::from_json_resolved(&body, resolved.as_ref());
    if let Err(e) = parsed {
        // A failed reference is reported once; the entry would repeat it as unresolved.
        let named: Vec<String> = errs.0.iter().map(|f| f.pointer.clone()).collect();
        errs.0.extend(e.errors.into_iter().filter(|f| {
            !(reference_failed
                && matches!(f.pointer.as_str(), "/sea_state_id" | "/sea_state_revision")
                || named.contains(&f.pointer) && f.pointer.starts_with("/sea_state"))
        }));
    }
    errs.into_result()?;
    Ok(body)
}

/// Stores a new spectrum at revision 1 (see [`prepare_spectrum`] for what is checked).
pub async fn create_spectrum(
    store: &Store,
    who: &Author,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    let body = prepare_spectrum(Resolver::new(store, who.scope()), body).await?;
    Ok(store
        .create_spec(Collection::Spectrum, &body, who.organisation_id, who)
        .await?)
}

/// Adds a validated revision to a spectrum.
pub async fn revise_spectrum(
    store: &Store,
    who: &Author,
    cache: &SpectrumCache,
    id: &str,
    body: serde_json::Value,
) -> AppResult<SpecRecord> {
    let body = prepare_spectrum(Resolver::new(store, who.scope()), body).await?;
    match store
        .revise_spec(
            Collection::Spectrum,
            spec_id(Collection::Spectrum, id)?,
            &body,
            who.scope(),
            who,
        )
        .await
    {
        Err(StoreError::NotFound) => Err(spec_not_found(Collection::Spectrum, id)),
        Err(e) => Err(e.into()),
        Ok(rec) => {
            // Samples through this process see the new revision at once.
            cache.put_latest(&rec.id.to_string(), rec.revision);
            Ok(rec)
        }
    }
}

/// A stored spectrum at `revision` (None = latest), parsed, with its sea state resolved at
/// the pinned revision, and the revision it is. The latest revision comes from `cache`
/// without a database read while it is fresh (see [`SpectrumCache`]).
///
/// The cache serves the yard; a supplier's read goes to the store, which alone knows what is
/// shared with it (the parsed spectrum is still shared through the cache).
pub async fn load_spectrum(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
) -> AppResult<(i64, Arc<Spectrum>)> {
    // Keyed by the canonical id, so every spelling of one id shares its entries.
    let key = spec_id(Collection::Spectrum, id)?.to_string();
    let hit = match (scope, revision) {
        (Scope::Supplier(_), _) => None,
        (Scope::Yard, None) => cache.latest_parsed(&key),
        (Scope::Yard, Some(n)) => cache.parsed(&key, n).map(|s| (n, s)),
    };
    if let Some(hit) = hit {
        return Ok(hit);
    }
    let (rec, s) = load_spectrum_record(store, scope, cache, id, revision).await?;
    Ok((rec.revision, s))
}

/// [`load_spectrum`] with the stored record it was parsed from (one read for both). Stored
/// bodies were validated when written, so a failure to parse means the database was edited
/// behind the service's back: a server error, not the client's.
pub(super) async fn load_spectrum_record(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
) -> AppResult<(SpecRecord, Arc<Spectrum>)> {
    let rec = get_spec(store, scope, Collection::Spectrum, id, revision).await?;
    let key = rec.id.to_string();
    cache.put_latest(&key, rec.latest_revision);
    if let Some(s) = cache.parsed(&key, rec.revision) {
        return Ok((rec, s));
    }
    let corrupt = |e: String| {
        AppError::Store(StoreError::Conflict(format!(
            "stored spectrum `{id}` revision {} no longer parses: {e}",
            rec.revision
        )))
    };
    let resolved = match sea_state_ref(&rec.body).map_err(|e| corrupt(e.to_string()))? {
        None => None,
        // The sea state a stored spectrum names is read as its owner reads it.
        Some(r) => Some(
            Resolver::new(store, scope)
                .of_owner(&rec)
                .sea_state("", &r.id, r.revision)
                .await
                .map_err(|e| corrupt(e.to_string()))?
                .0,
        ),
    };
    let s = SpectrumEntry::from_json_resolved(&rec.body, resolved.as_ref())
        .map(|e| Arc::new(e.spectrum))
        .map_err(|e| corrupt(e.to_string()))?;
    cache.put_parsed(&key, rec.revision, s.clone());
    Ok((rec, s))
}

/// A sample or statistics request's parameter that the spectrum cannot honour, named.
pub(super) fn sample_error(e: SampleError) -> AppError {
    match e {
        SampleError::DofRequired => invalid("/query/dof", e.to_string()),
        SampleError::Convert(_) | SampleError::RotationQuantity(_) => {
            invalid("/query/quantity", e.to_string())
        }
    }
}

pub(super) fn check_dof(spectrum: &Spectrum, dof: Option<usize>) -> AppResult<()> {
    if dof.is_some() && !matches!(spectrum, Spectrum::VesselResponse { .. }) {
        return Err(invalid(
            "/query/dof",
            "only a vessel_response spectrum has DOFs; leave `dof` out",
        ));
    }
    Ok(())
}

/// What a samples or statistics request measures: the quantity (None = the spectrum's own)
/// and, for a vessel response, the DOF.
pub type Measure = (Option<Quantity>, Option<usize>);

/// Samples a stored spectrum on `frequency_hz` (a validated grid).
pub async fn sample_spectrum(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
    frequency_hz: &[f64],
    (quantity, dof): Measure,
) -> AppResult<(i64, SampledSpectrum)> {
    let (rev, s) = load_spectrum(store, scope, cache, id, revision).await?;
    check_dof(&s, dof)?;
    Ok((
        rev,
        s.samples(frequency_hz, quantity, dof)
            .map_err(sample_error)?,
    ))
}

/// Samples a sea state or vessel response is integrated with (linear spacing): 20,000 over
/// the default 0–2 Hz resolve a JONSWAP peak of σ = 0.07 at Tp = 20 s with 50 samples.
pub const STATISTICS_POINTS: usize = 20_000;

/// The band statistics are taken over when the request names none: 0–2 Hz for a sea state
/// (above 2 Hz the f⁻⁵ tail of a 4 s sea holds < 10⁻⁴ of m0), the RAO table's range for a
/// vessel response (outside it the response is not defined), a measured spectrum's own range.
pub fn default_band(s: &Spectrum) -> (f64, f64) {
    match s {
        Spectrum::Sea(_) => (0.0, 2.0),
        Spectrum::VesselResponse { rao, .. } => {
            let f = rao.frequencies_hz();
            (
                f.first().copied().unwrap_or(0.0),
                f.last().copied().unwrap_or(2.0),
            )
        }
        Spectrum::Measured(m) => (
            m.frequency_hz.first().copied().unwrap_or(0.0),
            m.frequency_hz.last().copied().unwrap_or(0.0),
        ),
    }
}

/// Spectral statistics of a stored spectrum: the moments over the band, the band used, the
/// unit of the PSD integrated and the number of samples.
pub struct SpectrumStats {
    pub moments: Moments,
    pub quantity: Quantity,
    pub unit: String,
    pub points: usize,
}

/// Moments of a stored spectrum over `[min_hz, max_hz]` (each defaulting to
/// [`default_band`]); a band that is empty or reversed is a 422 naming `max_hz`.
pub async fn spectrum_statistics(
    store: &Store,
    scope: Scope,
    cache: &SpectrumCache,
    id: &str,
    revision: Option<i64>,
    band: (Option<f64>, Option<f64>),
    (quantity, dof): Measure,
) -> AppResult<SpectrumStats> {
    let (_, s) = load_spectrum(store, scope, cache, id, revision).await?;
    check_dof(&s, dof)?;
    let (lo, hi) = default_band(&s);
    let (min_hz, max_hz) = (band.0.unwrap_or(lo), band.1.unwrap_or(hi));
    if max_hz <= min_hz {
        return Err(invalid(
            if band.1.is_some() {
                "/query/max_hz"
            } else {
                "/query/min_hz"
            },
            format!("the band must have max_hz > min_hz (is {min_hz}–{max_hz} Hz)"),
        ));
    }
    let moments = s
        .statistics(min_hz, max_hz, quantity, dof, STATISTICS_POINTS)
        .map_err(sample_error)?;
    let probe = s
        .samples(&[min_hz.max(1e-3)], quantity, dof)
        .map_err(sample_error)?;
    let points = match s.as_ref() {
        Spectrum::Measured(m) => m
            .frequency_hz
            .iter()
            .filter(|f| (min_hz..=max_hz).contains(*f))
            .count(),
        _ => STATISTICS_POINTS,
    };
    Ok(SpectrumStats {
        moments,
        quantity: probe.quantity,
        unit: probe.unit,
        points,
    })
}
