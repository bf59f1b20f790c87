//! The `response` kind: `{"cabin", "vessel"?, "spectra"?, "cabin_origin_m"?, "frequencies_hz"?}`
//! → the cabin's motion at its named points next to the deck's, per band and per spectrum,
//! with the ISO 6954 and ISO 2631-1 values. The numbers are `crate::response`'s.
//!
//! Where the inputs come from:
//! - every band of the vessel's rotating sources (shaft orders, blade-passing harmonics); a
//!   source's `amplitude` is the deck level of its lowest primary band (blade passing ×1 of a
//!   bladed machine, else its first order); its other bands carry no level;
//! - each spectrum: a vessel response (sea state × RAOs, moved coherently from the RAO
//!   reference point to the cabin's CoG), a measured PSD (broadband, in its `direction` at
//!   its `position_m`) or measured lines (amplitude or rms: one tonal input per line). A sea
//!   state alone is wave elevation, not deck motion: it is listed and not used.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use super::{AnalysisKind, Presentation, Reference};
use crate::cabin::Cabin;
use crate::error::{Errors, InputError};
use crate::grid::FrequencyGrid;
use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};
use crate::response::{
    respond, unit_shape, Assessment, BroadbandGrid, BroadbandSource, ComfortCoverage, DeckInput,
    PointResponse, ToneLevel, BAND_SAMPLES,
};
use crate::spectra::{
    bands, convert, Band, Direction, Measure, Measured, Metric, Origin, Quantity, Spectrum,
    SpectrumEntry,
};
use crate::vessel::Vessel;
use crate::{AnalysisError, Control};

/// The `response` analysis kind.
#[derive(Debug, Clone, Copy, Default)]
pub struct ResponseKind;

/// Input of `response`: the cabin's response on deck to a vessel's sources and spectra.
#[derive(Debug, Clone, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct ResponseRequest {
    #[cfg_attr(feature = "openapi", schema(value_type = crate::cabin::CabinSpec))]
    pub cabin: Value,
    /// The vessel whose sources (and `spectrum_ids`) excite the deck.
    #[serde(default)]
    #[cfg_attr(
        feature = "openapi",
        schema(value_type = Option<crate::vessel::VesselSpec>, nullable = false)
    )]
    pub vessel: Option<Value>,
    /// Spectra given inline.
    #[serde(default)]
    pub spectra: Vec<InlineSpectrum>,
    /// Deck position of the cabin's coordinate origin [m] (default `[0, 0, 0]`).
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub cabin_origin_m: Option<[f64; 3]>,
    /// Grid of the broadband responses [Hz] (default 2,000 log-spaced points 0.02–100 Hz).
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(value_type = Option<crate::grid::GridSpec>))]
    pub frequencies_hz: Option<Value>,
}

/// One spectrum given inline: a catalogue body (as stored, a vessel response with its sea
/// state inline), with the id and revision it was read at when the service resolved it.
#[derive(Debug, Clone, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct InlineSpectrum {
    /// Catalogue id it was read from (informative).
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(format = "uuid"))]
    pub id: Option<String>,
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(minimum = 1))]
    pub revision: Option<i64>,
    #[cfg_attr(feature = "openapi", schema(value_type = crate::spectra::SpectrumSpec))]
    pub spectrum: Value,
}

/// A spectrum of the input, parsed, with what the response needs from its body.
#[derive(Debug, Clone)]
pub struct InputSpectrum {
    pub label: String,
    pub id: Option<String>,
    pub revision: Option<i64>,
    pub spectrum: Spectrum,
    pub direction: Option<Direction>,
    pub position_m: Option<[f64; 3]>,
}

/// The excitation of a cabin: vessel, spectra, where the cabin sits, the broadband grid.
#[derive(Debug, Clone)]
pub struct ExcitationInput {
    pub vessel: Option<Vessel>,
    pub spectra: Vec<InputSpectrum>,
    /// Deck position of the cabin's coordinate origin [m].
    pub cabin_origin_m: [f64; 3],
    pub grid: FrequencyGrid,
}

/// A validated `response` input.
#[derive(Debug, Clone)]
pub struct ResponseInput {
    pub cabin: Cabin,
    pub excitation: ExcitationInput,
}

/// Default grid of the broadband inputs: 2,000 log-spaced frequencies 0.02–100 Hz (the
/// slowest swell to above ISO 6954's 80 Hz).
fn default_grid() -> Value {
    json!({"start": 0.02, "stop": 100.0, "points": 2000, "spacing": "log"})
}

/// Parses the spectra at `/spectra/i/spectrum`.
pub fn parse_spectra(raw: &[InlineSpectrum], errs: &mut Errors) -> Vec<InputSpectrum> {
    let mut out = Vec::new();
    for (i, r) in raw.iter().enumerate() {
        let base = format!("/spectra/{i}/spectrum");
        match SpectrumEntry::from_json(&r.spectrum) {
            Err(e) => errs.0.extend(e.errors.into_iter().map(|mut f| {
                f.pointer = format!("{base}{}", f.pointer);
                f
            })),
            Ok(entry) => {
                let direction = r
                    .spectrum
                    .get("direction")
                    .and_then(|d| serde_json::from_value::<Direction>(d.clone()).ok());
                if let (Spectrum::Measured(_), Some(d)) = (&entry.spectrum, direction) {
                    errs.rule(
                        &format!("{base}/direction"),
                        matches!(d, Direction::X | Direction::Y | Direction::Z),
                        "a measured rotation would need rad units, which deckvib does not take: give x, y or z",
                    );
                }
                out.push(InputSpectrum {
                    label: match &r.id {
                        Some(id) => format!("{} ({id})", entry.name),
                        None => entry.name.clone(),
                    },
                    id: r.id.clone(),
                    revision: r.revision,
                    position_m: entry.provenance.position_m,
                    spectrum: entry.spectrum,
                    direction,
                });
            }
        }
    }
    out
}

/// Parses the shared excitation fields (`vessel`, `spectra`, `cabin_origin_m`,
/// `frequencies_hz`) of a response or approval input.
pub fn parse_excitation(
    vessel: Option<&Value>,
    spectra: &[InlineSpectrum],
    origin: Option<[f64; 3]>,
    grid: Option<&Value>,
    errs: &mut Errors,
) -> Option<ExcitationInput> {
    let vessel = match vessel.map(|v| Vessel::from_json(v, "/vessel")) {
        None => None,
        Some(Ok(v)) => Some(v),
        Some(Err(e)) => {
            errs.0.extend(e.errors);
            None
        }
    };
    let spectra = parse_spectra(spectra, errs);
    let origin = origin.unwrap_or([0.0; 3]);
    for (i, x) in origin.iter().enumerate() {
        errs.finite(&format!("/cabin_origin_m/{i}"), *x);
    }
    let grid = match FrequencyGrid::parse(grid.unwrap_or(&default_grid()), "/frequencies_hz") {
        Ok(g) => Some(g),
        Err(e) => {
            errs.0.extend(e.errors);
            None
        }
    };
    if let Some(g) = &grid {
        errs.rule(
            "/frequencies_hz",
            g.as_slice().iter().all(|f| *f > 0.0),
            "frequencies must be > 0",
        );
    }
    Some(ExcitationInput {
        vessel,
        spectra,
        cabin_origin_m: origin,
        grid: grid?,
    })
}

/// The lowest primary band of a source's bands: the one its deck level belongs to.
fn level_band(bands: &[Band]) -> Option<usize> {
    bands
        .iter()
        .enumerate()
        .filter(|(_, b)| b.primary)
        .min_by(|a, b| a.1.min_hz.total_cmp(&b.1.min_hz))
        .map(|(i, _)| i)
}

/// What went into a response, and what was left out and why.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct InputsUsed {
    /// Tonal bands with a known deck level.
    pub bands_with_level: usize,
    /// Tonal bands reported by their transmissibility only (no deck level known).
    pub bands_without_level: usize,
    /// Broadband inputs (vessel responses, measured PSDs).
    pub broadband: usize,
    /// Spectra listed but not used, with the reason.
    pub not_used: Vec<String>,
}

/// The deck inputs of `exc` for `cabin`, moved to its CoG, and what was used.
pub fn deck_inputs(cabin: &Cabin, exc: &ExcitationInput) -> (Vec<DeckInput>, InputsUsed) {
    let cog = cabin.cog_m() + Vector3::from(exc.cabin_origin_m);
    let cog = [cog.x, cog.y, cog.z];
    let mut used = InputsUsed::default();
    let mut out = Vec::new();
    if let Some(v) = &exc.vessel {
        source_inputs(v, cog, &mut out, &mut used);
        for id in v.spectrum_ids() {
            if !exc
                .spectra
                .iter()
                .any(|s| s.id.as_deref() == Some(id.as_str()))
            {
                used.not_used.push(format!(
                    "spectrum `{id}` of the vessel was not resolved: submit through the service (it inlines the vessel's spectra) or give it in `spectra`"
                ));
            }
        }
    }
    for s in &exc.spectra {
        spectrum_inputs(s, cog, exc.grid.as_slice(), &mut out, &mut used);
    }
    (out, used)
}

/// Every band of the vessel's rotating sources, the level on the lowest primary band of each.
fn source_inputs(v: &Vessel, cog: [f64; 3], out: &mut Vec<DeckInput>, used: &mut InputsUsed) {
    let levels = v.amplitudes();
    for (src, spec) in v.sources().iter().zip(source_specs(v)) {
        let bs = bands(src);
        let with = level_band(&bs);
        let level = levels.iter().find(|(n, _)| *n == src.name).map(|(_, a)| *a);
        for (i, b) in bs.into_iter().enumerate() {
            let (dir, lvl) = match (level, Some(i) == with) {
                (Some(a), true) => (Some(a.direction), tone_level(a)),
                _ => (None, None),
            };
            let shape = match dir {
                Some(d) => unit_shape(d, spec.unwrap_or(cog), cog),
                None => [0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            };
            if lvl.is_some() {
                used.bands_with_level += 1;
            } else {
                used.bands_without_level += 1;
            }
            out.push(DeckInput::Tonal {
                label: band_label(&b),
                band: b,
                direction: if lvl.is_some() { dir } else { None },
                level: lvl,
                shape,
            });
        }
    }
}

/// The deck inputs of one spectrum: a vessel response or a measured PSD is broadband (on the
/// user's `grid` inside its range, refined by the response), measured lines are tonal.
fn spectrum_inputs(
    s: &InputSpectrum,
    cog: [f64; 3],
    grid: &[f64],
    out: &mut Vec<DeckInput>,
    used: &mut InputsUsed,
) {
    match &s.spectrum {
        Spectrum::Sea(_) => used.not_used.push(format!(
            "{}: a sea state is wave elevation, not deck motion — store it as a vessel_response with the vessel's RAOs",
            s.label
        )),
        Spectrum::VesselResponse {
            sea,
            rao,
            heading_deg,
            ..
        } => {
            let r = Vector3::from(cog) - Vector3::from(rao.reference_m());
            let fs = rao.frequencies_hz();
            let lo = fs.iter().copied().find(|f| *f > 0.0).unwrap_or(0.0);
            let hi = fs.last().copied().unwrap_or(0.0);
            used.broadband += 1;
            out.push(DeckInput::Broadband {
                label: s.label.clone(),
                range_hz: [lo, hi],
                base_hz: grid.to_vec(),
                source: BroadbandSource::Waves {
                    sea: *sea,
                    rao: rao.clone(),
                    heading_deg: *heading_deg,
                    lever_m: [r.x, r.y, r.z],
                },
            });
        }
        Spectrum::Measured(m) => {
            let Some(d) = s.direction else { return };
            let shape = unit_shape(d, s.position_m.unwrap_or(cog), cog);
            if m.metric == Metric::Psd {
                out.push(measured_psd(&s.label, m, grid, shape));
                used.broadband += 1;
            } else {
                measured_lines(&s.label, m, d, shape, out, used);
            }
        }
    }
}

/// A measured PSD as a broadband input: converted to displacement at its positive samples.
fn measured_psd(label: &str, m: &Measured, grid: &[f64], shape: [f64; 6]) -> DeckInput {
    let from = Measure {
        quantity: m.quantity,
        metric: m.metric,
    };
    let to = Measure {
        quantity: Quantity::Displacement,
        metric: Metric::Psd,
    };
    let (f_hz, psd): (Vec<f64>, Vec<f64>) = m
        .frequency_hz
        .iter()
        .zip(&m.value_si)
        .filter(|(f, _)| **f > 0.0)
        .map(|(f, v)| (*f, convert(*v, *f, from, to).unwrap_or(0.0)))
        .unzip();
    let range_hz = [
        f_hz.first().copied().unwrap_or(0.0),
        f_hz.last().copied().unwrap_or(0.0),
    ];
    let mut base_hz = grid.to_vec();
    base_hz.extend_from_slice(&f_hz);
    DeckInput::Broadband {
        label: label.to_string(),
        range_hz,
        base_hz,
        source: BroadbandSource::Psd {
            f_hz,
            psd_displacement: psd,
            shape,
        },
    }
}

/// One tonal input per measured line (amplitude or rms).
fn measured_lines(
    label: &str,
    m: &Measured,
    d: Direction,
    shape: [f64; 6],
    out: &mut Vec<DeckInput>,
    used: &mut InputsUsed,
) {
    let from = Measure {
        quantity: m.quantity,
        metric: m.metric,
    };
    let to = Measure {
        quantity: m.quantity,
        metric: Metric::Amplitude,
    };
    for (f, v) in m.frequency_hz.iter().zip(&m.value_si) {
        if *f <= 0.0 {
            continue;
        }
        used.bands_with_level += 1;
        out.push(DeckInput::Tonal {
            label: format!("{label} line {f} Hz"),
            band: Band {
                source: label.to_string(),
                origin: Origin::Measured,
                rpm_min: None,
                rpm_max: None,
                min_hz: *f,
                max_hz: *f,
                primary: false,
            },
            direction: Some(d),
            level: Some(ToneLevel {
                amplitude_si: convert(*v, *f, from, to).unwrap_or(0.0),
                quantity: m.quantity,
            }),
            shape,
        });
    }
}

/// The source positions of a vessel in `sources()` order (the legacy cutter has none).
fn source_specs(v: &Vessel) -> Vec<Option<[f64; 3]>> {
    let spec = v.spec();
    let mut out: Vec<Option<[f64; 3]>> = Vec::new();
    if spec.cutter.is_some() {
        out.push(None);
    }
    out.extend(spec.sources.iter().map(|s| s.position_m));
    out
}

/// A source's deck level as a peak amplitude in SI (a PSD level has no tonal amplitude).
fn tone_level(a: &crate::vessel::Amplitude) -> Option<ToneLevel> {
    let u = crate::spectra::parse_unit(&a.unit).ok()?;
    let si = a.value * u.to_si;
    let amplitude_si = match a.metric {
        Metric::Amplitude => si,
        Metric::Rms => si * std::f64::consts::SQRT_2,
        Metric::Psd => return None,
    };
    Some(ToneLevel {
        amplitude_si,
        quantity: a.quantity,
    })
}

/// `cutter blade passing ×2`, `pump shaft order 1`…
pub fn band_label(b: &Band) -> String {
    match b.origin {
        Origin::BladePassing { harmonic, .. } => {
            format!("{} blade passing ×{harmonic}", b.source)
        }
        Origin::ShaftOrder { order } => format!("{} shaft order {order}", b.source),
        Origin::Sea => format!("{} waves", b.source),
        Origin::Measured => format!("{} measured line", b.source),
    }
}

/// The `response` kind's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ResponseResult {
    /// Each named point (or the CoG when the cabin names none).
    pub points: Vec<PointResponse>,
    pub inputs: InputsUsed,
    /// The cabin's CoG in deck axes, where every input was moved to [m].
    pub cog_deck_m: [f64; 3],
    /// Frequencies sampled across each tonal band before its worst frequency is located.
    pub band_samples: usize,
    /// The analysis grid of each broadband input and its convergence check.
    pub broadband_grids: Vec<BroadbandGrid>,
    /// Which part of 1–80 Hz (ISO 6954) and 0.5–80 Hz (ISO 2631-1) the inputs with a known
    /// level cover.
    pub comfort_coverage: ComfortCoverage,
    /// Where the dynamic stiffness was singular (left out; add damping).
    pub singular_frequencies_hz: Vec<f64>,
}

/// Parses the cabin of an input at `/cabin`, rejecting a mechanism.
pub fn parse_cabin(v: &Value, errs: &mut Errors) -> Option<Cabin> {
    match Cabin::from_json(v, "/cabin") {
        Ok(c) => match crate::modal::solve_cabin(&c, "/cabin") {
            Ok(_) => Some(c),
            Err(e) => {
                errs.0.extend(e.errors);
                None
            }
        },
        Err(e) => {
            errs.0.extend(e.errors);
            None
        }
    }
}

/// Computes the response of `cabin` to `exc`.
pub fn compute_response(
    cabin: &Cabin,
    exc: &ExcitationInput,
    ctl: &dyn Control,
) -> Result<ResponseResult, AnalysisError> {
    let (inputs, used) = deck_inputs(cabin, exc);
    let r = respond(cabin, &inputs, ctl)?;
    let cog = cabin.cog_m() + Vector3::from(exc.cabin_origin_m);
    Ok(ResponseResult {
        points: r.points,
        inputs: used,
        cog_deck_m: [cog.x, cog.y, cog.z],
        band_samples: BAND_SAMPLES,
        broadband_grids: r.broadband_grids,
        comfort_coverage: r.comfort_coverage,
        singular_frequencies_hz: r.singular_frequencies_hz,
    })
}

impl AnalysisKind for ResponseKind {
    type Request = ResponseRequest;
    type Input = ResponseInput;
    type Output = ResponseResult;
    type Result = ResponseResult;
    const REFERENCES: &'static [Reference] =
        &[Reference::Cabin, Reference::Vessel, Reference::Spectra];

    fn parse(raw: ResponseRequest) -> Result<ResponseInput, InputError> {
        let mut errs = Errors::default();
        let cabin = parse_cabin(&raw.cabin, &mut errs);
        let exc = parse_excitation(
            raw.vessel.as_ref(),
            &raw.spectra,
            raw.cabin_origin_m,
            raw.frequencies_hz.as_ref(),
            &mut errs,
        );
        if raw.vessel.is_none() && raw.spectra.is_empty() {
            errs.push(
                "/vessel",
                "give the excitation: a `vessel` (its sources), `spectra`, or both",
            );
        }
        errs.into_result()?;
        match (cabin, exc) {
            (Some(cabin), Some(excitation)) => Ok(ResponseInput { cabin, excitation }),
            _ => Err(InputError::new("", "invalid input")),
        }
    }

    fn compute(input: &ResponseInput, ctl: &dyn Control) -> Result<ResponseResult, AnalysisError> {
        compute_response(&input.cabin, &input.excitation, ctl)
    }

    fn present(input: &ResponseInput, r: &ResponseResult) -> Presentation {
        Presentation {
            summary: summary(&input.cabin, r),
            plots: r.points.iter().map(response_plot).collect(),
            warnings: response_warnings(r),
        }
    }
}

/// `1–4.8 Hz, 9.6–80 Hz`.
pub fn hz_ranges(r: &[[f64; 2]]) -> String {
    r.iter()
        .map(|[a, b]| format!("{}–{} Hz", fmt_hz(*a), fmt_hz(*b)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A frequency to 4 significant digits without trailing zeros.
fn fmt_hz(f: f64) -> String {
    let s = format!(
        "{:.*}",
        3usize.saturating_sub(f.abs().log10().floor().max(0.0) as usize),
        f
    );
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Warnings of a response: what is not known and what was left out.
pub fn response_warnings(r: &ResponseResult) -> Vec<String> {
    let mut w = Vec::new();
    if r.inputs.bands_without_level > 0 {
        w.push(format!(
            "{} tonal bands have no known deck level: they are reported by their transmissibility only, and the comfort values leave them out (a deck level is never assumed)",
            r.inputs.bands_without_level
        ));
    }
    w.extend(r.inputs.not_used.iter().cloned());
    if !r.singular_frequencies_hz.is_empty() {
        w.push(format!(
            "the dynamic stiffness is singular at {} frequencies (e.g. {} Hz): they are left out — add damping",
            r.singular_frequencies_hz.len(),
            r.singular_frequencies_hz[0]
        ));
    }
    for (name, c) in [
        ("ISO 6954", &r.comfort_coverage.iso6954),
        ("ISO 2631-1", &r.comfort_coverage.iso2631),
    ] {
        if c.assessment == Assessment::PartiallyAssessed {
            w.push(format!(
                "{name} is partially assessed: no deck level is known in {} of its {}–{} Hz, so its values are lower bounds",
                hz_ranges(&c.uncovered_hz),
                c.range_hz[0],
                c.range_hz[1]
            ));
        }
    }
    for g in r.broadband_grids.iter().filter(|g| !g.converged) {
        w.push(format!(
            "{}: the rms did not converge to 0.5 % after {} halvings of the grid ({} points): {:.3} mm/s on the grid against {:.3} on every other point of it ({:.2} % apart)",
            g.input, g.halvings, g.points, g.velocity_rms_mm_per_s, g.velocity_rms_coarser_mm_per_s, g.change_percent
        ));
    }
    if r.inputs.bands_with_level + r.inputs.broadband > 0 {
        w.push("inputs are combined as uncorrelated, and each tonal band at its worst frequency within its speed range (every machine at its worst speed at once): conservative".into());
    }
    w
}

fn summary(cabin: &Cabin, r: &ResponseResult) -> String {
    let worst = r
        .points
        .iter()
        .max_by(|a, b| a.iso6954_max_mm_per_s.total_cmp(&b.iso6954_max_mm_per_s));
    let assessed = r.points.iter().any(|p| {
        p.axes
            .iter()
            .any(|a| a.iso6954_velocity_mm_per_s.assessment != Assessment::NotAssessed)
    });
    let mut s = format!(
        "Response of {} at {} points to {} tonal bands ({} with a known deck level) and {} broadband inputs.",
        cabin.name().unwrap_or("the cabin"),
        r.points.len(),
        r.inputs.bands_with_level + r.inputs.bands_without_level,
        r.inputs.bands_with_level,
        r.inputs.broadband
    );
    match worst {
        Some(p) if assessed => s.push_str(&format!(
            " Highest ISO 6954 weighted rms velocity: {:.2} mm/s at {}; ISO 2631-1 vector sum there {:.3} m/s².",
            p.iso6954_max_mm_per_s, p.name, p.iso2631_vector_sum_m_per_s2
        )),
        _ => s.push_str(
            " No deck level is known, so no comfort value is given: the bands are reported by their transmissibility.",
        ),
    }
    s
}

/// Response against deck at one point: per band the velocity rms of deck and cabin at the
/// band's worst frequency (points), on a log frequency axis; bands without a level are
/// drawn by their transmissibility in a second panel. Legend: deck then cabin of each axis,
/// in axis order; axes on the data's domain.
fn response_plot(p: &PointResponse) -> Plot {
    let mut rows = Vec::new();
    let mut trans = Vec::new();
    let mut labels: Vec<String> = Vec::new();
    for a in &p.axes {
        let (deck, cabin) = (format!("deck {}", a.axis), format!("cabin {}", a.axis));
        for b in &a.bands {
            if let (Some(r), Some(d)) = (&b.response_max, &b.deck) {
                rows.push(json!({"f": r.frequency_hz, "v": d.velocity_rms_mm_per_s, "series": deck, "band": b.input}));
                rows.push(json!({"f": r.frequency_hz, "v": r.velocity_rms_mm_per_s, "series": cabin, "band": b.input}));
                if !labels.contains(&deck) {
                    labels.push(deck.clone());
                    labels.push(cabin.clone());
                }
            }
            if b.transmissibility_max > 0.0 {
                trans.push(json!({"f": b.transmissibility_max_at_hz, "t": b.transmissibility_max, "axis": a.axis, "band": b.input}));
            }
        }
    }
    // Values a log axis cannot place are left out (the numbers stay in `result`).
    rows.retain(|r| {
        Scale::Log.admits(r["f"].as_f64().unwrap_or(0.0))
            && Scale::Log.admits(r["v"].as_f64().unwrap_or(0.0))
    });
    trans.retain(|r| Scale::Log.admits(r["f"].as_f64().unwrap_or(0.0)));
    let dom = |rows: &[Value], field: &str| {
        axis_scale(
            Scale::Log,
            data_domain(rows.iter().filter_map(|r| r[field].as_f64()), Scale::Log),
        )
    };
    let axes: Vec<String> = p.axes.iter().map(|a| a.axis.to_string()).collect();
    let title = format!("Response against deck at {}", p.name);
    Plot {
        name: format!("response_{}", p.name),
        title: title.clone(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            // Deck/cabin series above, axes below: two legends, not one merged scale.
            "resolve": {"scale": {"color": "independent", "shape": "independent"}},
            "vconcat": [
                {
                    "width": 640, "height": 240,
                    "data": {"values": rows},
                    "mark": {"type": "point", "filled": true, "tooltip": true},
                    "encoding": {
                        "x": {"field": "f", "type": "quantitative", "title": "frequency [Hz]", "scale": dom(&rows, "f")},
                        "y": {"field": "v", "type": "quantitative", "title": "velocity rms [mm/s]", "scale": dom(&rows, "v")},
                        "color": ordered_color("series", &labels, None),
                        "shape": {"field": "series", "type": "nominal", "title": null, "scale": {"domain": labels}}
                    }
                },
                {
                    "width": 640, "height": 200,
                    "data": {"values": trans},
                    "mark": {"type": "point", "tooltip": true},
                    "encoding": {
                        "x": {"field": "f", "type": "quantitative", "title": "frequency [Hz]", "scale": dom(&trans, "f")},
                        "y": {"field": "t", "type": "quantitative", "title": "transmissibility per band (worst)", "scale": dom(&trans, "t")},
                        "color": {"field": "axis", "type": "nominal", "scale": {"domain": axes}}
                    }
                }
            ]
        }),
    }
}
