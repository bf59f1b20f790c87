//! A stored spectrum on any frequency grid (`/samples`) and its moments over a band
//! (`/statistics`).

use super::*;

/// The frequency grid and the measure of a samples request.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct SamplesParams {
    /// Frequencies [Hz], comma-separated, each ≥ 0 (at most 20,000). Or give `start`, `stop`
    /// and `points`.
    #[param(example = "0.05,0.1,0.2")]
    pub frequency_hz: Option<String>,
    /// First frequency of a range [Hz].
    #[param(value_type = Option<f64>)]
    pub start: Option<String>,
    /// Last frequency of a range [Hz].
    #[param(value_type = Option<f64>)]
    pub stop: Option<String>,
    /// Number of frequencies of a range (≥ 2, or 1 when start = stop; at most 20,000).
    #[param(value_type = Option<i64>)]
    pub points: Option<String>,
    /// `log` (default; needs start > 0) or `lin`.
    #[param(value_type = Option<analysis::grid::Spacing>)]
    pub spacing: Option<String>,
    /// `displacement`, `velocity` or `acceleration` (default: the spectrum's own; wave
    /// elevation for a sea state).
    #[param(value_type = Option<analysis::spectra::Quantity>)]
    pub quantity: Option<String>,
    /// DOF of a vessel response: surge, sway, heave, roll, pitch or yaw (required there).
    #[param(value_type = Option<crate::views::DofName>)]
    pub dof: Option<String>,
    /// Revision (default the latest).
    #[param(value_type = Option<i64>, minimum = 1)]
    pub revision: Option<String>,
}

/// The band and the measure of a statistics request.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct StatisticsParams {
    /// Lower edge of the band [Hz] (default: 0 for a sea state, the first RAO frequency for a
    /// vessel response, the first sample of a measured spectrum).
    #[param(value_type = Option<f64>)]
    pub min_hz: Option<String>,
    /// Upper edge [Hz] (default: 2 for a sea state, the last RAO frequency, the last sample).
    #[param(value_type = Option<f64>)]
    pub max_hz: Option<String>,
    /// `displacement`, `velocity` or `acceleration` (default: the spectrum's own).
    #[param(value_type = Option<analysis::spectra::Quantity>)]
    pub quantity: Option<String>,
    /// DOF of a vessel response (required there).
    #[param(value_type = Option<crate::views::DofName>)]
    pub dof: Option<String>,
    /// Revision (default the latest).
    #[param(value_type = Option<i64>, minimum = 1)]
    pub revision: Option<String>,
}

fn revision_param(v: Option<&str>) -> ApiResult<Option<i64>> {
    v.map(|s| match s.parse::<i64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(ApiError::invalid(
            "/query/revision",
            "must be an integer ≥ 1",
        )),
    })
    .transpose()
}

fn quantity_param(v: Option<&str>) -> ApiResult<Option<Quantity>> {
    v.map(|s| match s {
        "displacement" => Ok(Quantity::Displacement),
        "velocity" => Ok(Quantity::Velocity),
        "acceleration" => Ok(Quantity::Acceleration),
        _ => Err(ApiError::invalid(
            "/query/quantity",
            "must be displacement, velocity or acceleration",
        )),
    })
    .transpose()
}

fn dof_param(v: Option<&str>) -> ApiResult<Option<usize>> {
    v.map(|s| {
        DOF_NAMES.iter().position(|d| *d == s).ok_or_else(|| {
            ApiError::invalid(
                "/query/dof",
                "must be one of surge, sway, heave, roll, pitch, yaw",
            )
        })
    })
    .transpose()
}

/// Highest frequency sampled or integrated [Hz]: above any structural vibration of a ship
/// (vibration meters stop at 10 kHz), and low enough that ω⁴ S stays finite.
const MAX_HZ: f64 = 1e5;

fn hz_param(name: &str, v: Option<&str>) -> ApiResult<Option<f64>> {
    v.map(|s| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| (0.0..=MAX_HZ).contains(x))
            .ok_or_else(|| {
                ApiError::invalid(
                    format!("/query/{name}"),
                    format!("must be a frequency from 0 to {MAX_HZ} Hz"),
                )
            })
    })
    .transpose()
}

/// The grid of a samples request within [`MAX_HZ`].
fn bounded_grid(p: &SamplesParams) -> ApiResult<Vec<f64>> {
    let f = grid_param(p)?;
    if let Some(i) = f.iter().position(|x| *x > MAX_HZ) {
        let pointer = if p.frequency_hz.is_some() {
            format!("/query/frequency_hz/{i}")
        } else {
            "/query/stop".into()
        };
        return Err(ApiError::invalid(
            pointer,
            format!("frequencies must be ≤ {MAX_HZ} Hz"),
        ));
    }
    Ok(f)
}

/// The grid of a samples request, by the rules of a job's grid (`analysis::grid`), its
/// errors pointing at the query parameters.
fn grid_param(p: &SamplesParams) -> ApiResult<Vec<f64>> {
    let range = p.start.is_some() || p.stop.is_some() || p.points.is_some() || p.spacing.is_some();
    let spec = match (&p.frequency_hz, range) {
        (Some(_), true) => {
            return Err(ApiError::invalid(
                "/query/frequency_hz",
                "give either frequency_hz or start, stop and points, not both",
            ))
        }
        (Some(list), false) => {
            let mut f = Vec::with_capacity(list.len() / 4);
            for (i, x) in list.split(',').enumerate() {
                match x.trim().parse::<f64>() {
                    Ok(v) if v.is_finite() => f.push(v),
                    _ => {
                        return Err(ApiError::invalid(
                            format!("/query/frequency_hz/{i}"),
                            format!("`{x}` is not a finite number"),
                        ))
                    }
                }
            }
            // The list rules of `analysis::grid` (1 to MAX_POINTS frequencies, each finite and
            // ≥ 0), checked here without building a pointer per element: a 1,000-frequency
            // list is the hot path, and the pointer is only needed for the one that fails.
            if f.len() > analysis::grid::MAX_POINTS {
                return Err(ApiError::invalid(
                    "/query/frequency_hz",
                    format!(
                        "at most {} frequencies ({} given)",
                        analysis::grid::MAX_POINTS,
                        f.len()
                    ),
                ));
            }
            if let Some(i) = f.iter().position(|x| *x < 0.0) {
                return Err(ApiError::invalid(
                    format!("/query/frequency_hz/{i}"),
                    "frequency must be ≥ 0 Hz",
                ));
            }
            return Ok(f);
        }
        (None, false) => {
            return Err(ApiError::invalid(
                "/query/frequency_hz",
                "give frequency_hz=f1,f2,… or start, stop and points",
            ))
        }
        (None, true) => {
            let mut o = Map::new();
            for (name, v) in [("start", &p.start), ("stop", &p.stop)] {
                let Some(v) = v else {
                    return Err(ApiError::invalid(
                        format!("/query/{name}"),
                        "a range needs start, stop and points",
                    ));
                };
                match v.trim().parse::<f64>() {
                    Ok(x) if x.is_finite() => o.insert(name.into(), json!(x)),
                    _ => {
                        return Err(ApiError::invalid(
                            format!("/query/{name}"),
                            format!("`{v}` is not a finite number"),
                        ))
                    }
                };
            }
            let Some(n) = &p.points else {
                return Err(ApiError::invalid(
                    "/query/points",
                    "a range needs start, stop and points",
                ));
            };
            let n = n.trim().parse::<u64>().map_err(|_| {
                ApiError::invalid("/query/points", "must be a whole number of frequencies")
            })?;
            o.insert("points".into(), json!(n));
            if let Some(s) = &p.spacing {
                o.insert("spacing".into(), json!(s));
            }
            Value::Object(o)
        }
    };
    Ok(analysis::grid::parse(&spec, "/query")?)
}

/// The spectrum on a frequency grid.
///
/// Sea states are the PSD of wave elevation in m²/Hz (`S(f) = 2π S(ω)`); a vessel response
/// the PSD of one DOF's motion at its position (`dof` required; rotations in rad²/Hz);
/// measured spectra as measured, in SI. `quantity` converts (`S_v = ω² S_x`, `S_a = ω⁴ S_x`;
/// a line spectrum by ω and ω²). `value` is `null` where the spectrum is not defined (outside
/// an RAO table, between the lines of a measured line spectrum, outside a measured range).
///
/// The `ETag` names the revision sampled (`"r2"`); `If-None-Match` with it answers 304. The
/// latest revision is looked up at most once a second per server process (a revision written
/// through the same process is seen at once, one written through another process within a
/// second); give `revision` for an answer that can never change.
#[utoipa::path(get, path = "/spectra/{id}/samples", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), SamplesParams),
    responses(
        (status = 200, description = "The samples", body = analysis::spectra::SampledSpectrum,
            headers(("ETag" = String, description = "The revision sampled, e.g. `\"r2\"`"))),
        (status = 304, description = "Not modified: `If-None-Match` names the revision that would be sampled"),
        (status = 400, description = "Unknown query parameter", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such spectrum or revision", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A bad parameter (named by `/query/<name>`)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn spectrum_samples(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
    Query(p): Query<SamplesParams>,
    headers: HeaderMap,
) -> ApiResult<Response> {
    let f = bounded_grid(&p)?;
    let quantity = quantity_param(p.quantity.as_deref())?;
    let dof = dof_param(p.dof.as_deref())?;
    let revision = revision_param(p.revision.as_deref())?;
    let (rev, s) = app::sample_spectrum(
        &st.store,
        who.scope(),
        &st.spectra,
        &id,
        revision,
        &f,
        (quantity, dof),
    )
    .await?;
    // Same URL and same revision give the same bytes: the revision is the entity tag.
    let etag = header::HeaderValue::from_str(&format!("\"r{rev}\""))
        .map_err(|e| ApiError::Internal(e.into()))?;
    if headers
        .get(header::IF_NONE_MATCH)
        .is_some_and(|v| v.as_bytes() == etag.as_bytes() || v.as_bytes() == b"*")
    {
        return Ok((StatusCode::NOT_MODIFIED, [(header::ETAG, etag)]).into_response());
    }
    // Sized for the answer (~40 bytes a frequency) instead of growing from axum's default.
    let mut buf = Vec::with_capacity(64 + 48 * s.frequency_hz.len());
    serde_json::to_writer(&mut buf, &s).map_err(|e| ApiError::Internal(e.into()))?;
    Ok((
        [
            (
                header::CONTENT_TYPE,
                header::HeaderValue::from_static("application/json"),
            ),
            (header::ETAG, etag),
        ],
        buf,
    )
        .into_response())
}

/// Spectral moments over a band: m0, m1, m2, m4, rms (√m0), Hs (4√m0), Tz, Tm01, Tp.
///
/// The PSD is integrated by the trapezoid rule, in `quantity` (default the spectrum's own):
/// a sea state or vessel response on 20,000 linearly spaced samples over the band, a measured
/// PSD on its own samples (a measured line spectrum has no moments: 422). The default band is
/// 0–2 Hz for a sea state, the RAO table's frequency range for a vessel response, and the
/// measured range for a measured spectrum; the answer states the band and the sample count.
#[utoipa::path(get, path = "/spectra/{id}/statistics", tag = "spectra",
    params(("id" = String, Path, description = "Spectrum id", format = "uuid"), StatisticsParams),
    responses(
        (status = 200, description = "The statistics", body = SpectrumStatistics),
        (status = 400, description = "Unknown query parameter", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such spectrum or revision", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A bad parameter (named by `/query/<name>`)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn spectrum_statistics(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
    Query(p): Query<StatisticsParams>,
) -> ApiResult<Json<SpectrumStatistics>> {
    let min_hz = hz_param("min_hz", p.min_hz.as_deref())?;
    let max_hz = hz_param("max_hz", p.max_hz.as_deref())?;
    let quantity = quantity_param(p.quantity.as_deref())?;
    let dof = dof_param(p.dof.as_deref())?;
    let revision = revision_param(p.revision.as_deref())?;
    let s = app::spectrum_statistics(
        &st.store,
        who.scope(),
        &st.spectra,
        &id,
        revision,
        (min_hz, max_hz),
        (quantity, dof),
    )
    .await?;
    Ok(Json(SpectrumStatistics {
        moments: s.moments,
        quantity: s.quantity,
        unit: s.unit,
        points: s.points,
    }))
}
