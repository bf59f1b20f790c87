//! The excitation view of a vessel (thesis §3.2.5, Fig. 3-13): every band of its rotating
//! sources with its origin, the bands of its stored spectra (sea states, vessel responses,
//! measurements), and the isolation windows between the primary bands, with the plot.
//!
//! Built on top of the numerics (`spectra`, `vessel`) and `plot`; nothing below imports it.

use serde::Serialize;
use serde_json::{json, Value};

use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};
use crate::spectra::{bands, sea_band, windows, Band, Spectrum, Window};
use crate::vessel::Vessel;

/// A spectrum of the vessel, resolved from the catalogue.
#[derive(Debug, Clone)]
pub struct SpectrumRef {
    pub id: String,
    /// The catalogue name, when the stored body has one.
    pub name: Option<String>,
    /// The stored `kind` (`jonswap`, `pierson_moskowitz`, `vessel_response`, `measured`).
    pub kind: String,
    pub spectrum: Spectrum,
}

/// Where one stored spectrum carries its energy.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct SpectrumBand {
    pub spectrum_id: String,
    pub name: Option<String>,
    pub kind: String,
    /// The band where the spectrum exceeds 1 % of its peak [Hz] (for a vessel response, the
    /// union over its six DOFs, each against its own peak); absent when it is zero
    /// everywhere on the sampled range.
    pub min_hz: Option<f64>,
    pub max_hz: Option<f64>,
    /// Frequency of the peak [Hz] (of the first DOF that has one, for a vessel response).
    pub peak_hz: Option<f64>,
    /// Significant wave height [m] and peak period [s] of the sea state (or of the sea
    /// state a vessel response is computed for).
    pub hs_m: Option<f64>,
    pub tp_s: Option<f64>,
    /// Whether the band bounds the windows: sea states and vessel responses do; a measured
    /// spectrum is shown, but its lines are the sources' bands already.
    pub primary: bool,
}

/// The excitation view of one vessel.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Excitation {
    /// Bands of the rotating sources (shaft orders, blade-passing harmonics) and the typical
    /// wave-motion band of the vessel, in source order.
    pub bands: Vec<Band>,
    /// One entry per stored spectrum of the vessel, in `spectrum_ids` order.
    pub sea_states: Vec<SpectrumBand>,
    /// Gaps between the primary bands, narrowed by the margin.
    pub windows: Vec<Window>,
    /// Relative margin used (0.2 = ±20 %).
    pub margin: f64,
    /// Recommended natural frequency of the isolation [Hz]: the target of the lowest window,
    /// because only a natural frequency below the sources' bands isolates them (above a
    /// band, the cabin amplifies it); absent when there is no window.
    pub target_hz: Option<f64>,
    /// The spectrum overview (thesis Fig. 3-13) as a Vega-Lite v5 plot.
    pub plot: Plot,
}

/// Default margin around the bands (±20 %).
pub const DEFAULT_MARGIN: f64 = 0.2;
/// Range sampled to find spectrum bands and plotted [Hz]: below the slowest swell, above
/// the fastest machine harmonics of the inventory.
const F_MIN_HZ: f64 = 0.01;
const F_MAX_HZ: f64 = 200.0;
/// Samples per decade of the log grid (a 1.2 % step: finer than any band edge matters).
const PER_DECADE: usize = 200;
/// Share of the peak that bounds a spectrum's band.
const BAND_LEVEL: f64 = 0.01;

fn log_grid() -> Vec<f64> {
    let decades = (F_MAX_HZ / F_MIN_HZ).log10();
    let n = (decades * PER_DECADE as f64).round() as usize;
    (0..=n)
        .map(|i| F_MIN_HZ * 10f64.powf(decades * i as f64 / n as f64))
        .collect()
}

/// (min, max, peak) of where `v` exceeds `BAND_LEVEL` of its peak, normalised samples.
fn band_of(f: &[f64], v: &[f64]) -> Option<(f64, f64, f64, Vec<f64>)> {
    let (ip, peak) = v
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, x)| x.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    if peak <= 0.0 {
        return None;
    }
    let above: Vec<usize> = (0..v.len())
        .filter(|&i| v[i].is_finite() && v[i] >= BAND_LEVEL * peak)
        .collect();
    let norm = v
        .iter()
        .map(|x| if x.is_finite() { x / peak } else { 0.0 })
        .collect();
    Some((f[*above.first()?], f[*above.last()?], f[ip], norm))
}

/// Normalised samples of a spectrum (per DOF for a vessel response) and its band.
struct Sampled {
    band: Option<(f64, f64)>,
    peak_hz: Option<f64>,
    /// (label suffix, frequencies, normalised values) per line to plot.
    lines: Vec<(String, Vec<f64>, Vec<f64>)>,
}

fn sample(s: &Spectrum) -> Sampled {
    let grid = log_grid();
    let series: Vec<(String, Vec<f64>, Vec<f64>)> = match s {
        Spectrum::Sea(_) => vec![(String::new(), grid.clone(), native(s, &grid, None))],
        Spectrum::VesselResponse { .. } => crate::dof::DOF_NAMES
            .iter()
            .enumerate()
            .map(|(d, name)| (format!(" {name}"), grid.clone(), native(s, &grid, Some(d))))
            .collect(),
        Spectrum::Measured(m) => vec![(
            String::new(),
            m.frequency_hz.clone(),
            native(s, &m.frequency_hz, None),
        )],
    };
    let mut out = Sampled {
        band: None,
        peak_hz: None,
        lines: Vec::new(),
    };
    for (label, f, v) in series {
        if let Some((lo, hi, fp, norm)) = band_of(&f, &v) {
            out.band = Some(match out.band {
                Some((a, b)) => (a.min(lo), b.max(hi)),
                None => (lo, hi),
            });
            out.peak_hz.get_or_insert(fp);
            out.lines.push((label, f, norm));
        }
    }
    out
}

/// Native samples; a point where the spectrum is undefined counts as zero.
fn native(s: &Spectrum, f: &[f64], dof: Option<usize>) -> Vec<f64> {
    match s.samples(f, None, dof) {
        Ok(x) => x.value.iter().map(|v| v.unwrap_or(0.0)).collect(),
        Err(_) => vec![0.0; f.len()],
    }
}

/// Upper edge of vessel motion in waves when the vessel does not state it (thesis Table 5).
pub const WAVE_MAX_HZ: f64 = 0.3;

/// Every excitation band of `vessel` a natural frequency must keep its margin from: the
/// wave-motion band (to the vessel's `wave_motion_max_hz`, else [`WAVE_MAX_HZ`]) and every
/// band of every source — shaft orders, blade passing and its harmonics, primary or not. The
/// approval check's resonance rule and the windows of the excitation view both read this
/// one list, so a natural frequency at any window's centre keeps the check's margin.
pub fn vessel_bands(vessel: &Vessel) -> Vec<Band> {
    let mut all = vec![sea_band(
        "wave motion",
        vessel.wave_motion_max_hz().unwrap_or(WAVE_MAX_HZ),
    )];
    for s in vessel.sources() {
        all.extend(bands(&s));
    }
    all
}

/// The excitation view of `vessel` with its resolved spectra, windows narrowed by `margin`
/// (a fraction, 0 ≤ margin < 1; the caller checks it).
pub fn excitation(vessel: &Vessel, spectra: &[SpectrumRef], margin: f64) -> Excitation {
    let all = vessel_bands(vessel);
    let mut sea_states = Vec::new();
    let mut lines = Vec::new();
    let mut primary = all.clone();
    for r in spectra {
        let sampled = sample(&r.spectrum);
        let (sea, is_primary) = match &r.spectrum {
            Spectrum::Sea(s) => (Some(s), true),
            Spectrum::VesselResponse { sea, .. } => (Some(sea), true),
            Spectrum::Measured(_) => (None, false),
        };
        let label = r.name.clone().unwrap_or_else(|| r.id.clone());
        if let (true, Some((lo, hi))) = (is_primary, sampled.band) {
            let mut b = sea_band(&label, hi);
            b.min_hz = lo;
            primary.push(b);
        }
        for (suffix, f, v) in sampled.lines {
            lines.push((format!("{label}{suffix}"), is_primary, f, v));
        }
        sea_states.push(SpectrumBand {
            spectrum_id: r.id.clone(),
            name: r.name.clone(),
            kind: r.kind.clone(),
            min_hz: sampled.band.map(|b| b.0),
            max_hz: sampled.band.map(|b| b.1),
            peak_hz: sampled.peak_hz,
            hs_m: sea.map(|s| s.hs_m()),
            tp_s: sea.map(|s| s.tp_s()),
            primary: is_primary,
        });
    }
    let windows = windows(&primary, margin);
    let target_hz = windows.first().map(|w| w.target_hz);
    let plot = overview_plot(vessel.name(), &all, &lines, &windows);
    Excitation {
        bands: all,
        sea_states,
        windows,
        margin,
        target_hz,
        plot,
    }
}

fn origin_label(b: &Band) -> String {
    match b.origin {
        crate::spectra::Origin::Sea => "wave motion".into(),
        crate::spectra::Origin::ShaftOrder { order } => format!("shaft order {order}"),
        crate::spectra::Origin::BladePassing { blades, harmonic } => {
            format!("blade passing ×{harmonic} ({blades} blades)")
        }
        crate::spectra::Origin::Measured => "measured line".into(),
    }
}

/// Thesis Fig. 3-13 as Vega-Lite: windows shaded, one bar per band coloured by source
/// (secondary bands lighter and half height), spectra as normalised lines (measured ones
/// dashed), on a log frequency axis. About 100 lines because most of it is the one Vega-Lite
/// spec literal, which reads best whole.
fn overview_plot(
    vessel: &str,
    bands: &[Band],
    lines: &[(String, bool, Vec<f64>, Vec<f64>)],
    windows: &[Window],
) -> Plot {
    // A log axis has no 0: bands from 0 Hz start at the plotted range.
    let clamp = |f: f64| f.clamp(F_MIN_HZ, F_MAX_HZ);
    let window_rows: Vec<Value> = windows
        .iter()
        .map(|w| {
            json!({"min_hz": clamp(w.min_hz), "max_hz": clamp(w.max_hz),
                   "label": format!("isolation window {:.3}–{:.3} Hz (±{:.0} %)",
                                    w.min_hz, w.max_hz, 100.0 * w.margin)})
        })
        .collect();
    let band_rows: Vec<Value> = bands
        .iter()
        .filter(|b| b.max_hz > F_MIN_HZ)
        .map(|b| {
            json!({"source": b.source, "origin": origin_label(b),
                   "min_hz": clamp(b.min_hz), "max_hz": clamp(b.max_hz),
                   "level": if b.primary { 1.0 } else { 0.5 },
                   "opacity": if b.primary { 0.7 } else { 0.3 }})
        })
        .collect();
    let line_rows: Vec<Value> = lines
        .iter()
        .flat_map(|(series, primary, f, v)| {
            f.iter()
                .zip(v)
                // Far tails (below 1e-4 of the peak) are invisible on the linear level axis
                // and would only swell the inline data; measured lines stay whole.
                .filter(move |&(&f, &y)| {
                    (!*primary || y >= 1e-4)
                        && (F_MIN_HZ..=F_MAX_HZ).contains(&f)
                        && y.is_finite()
                })
                .map(move |(&f, &y)| {
                    json!({"f_hz": f, "level": y, "source": series, "measured": !primary})
                })
        })
        .collect();
    // Axis on what is drawn (already within the plotted range); legend in the order the
    // sources and spectra come (the vessel's, then its spectra's), not alphabetical.
    let domain = data_domain(
        window_rows
            .iter()
            .chain(&band_rows)
            .flat_map(|r| [r["min_hz"].as_f64(), r["max_hz"].as_f64()])
            .chain(line_rows.iter().map(|r| r["f_hz"].as_f64()))
            .flatten(),
        Scale::Log,
    );
    let mut sources: Vec<String> = Vec::new();
    for r in band_rows.iter().chain(&line_rows) {
        let s = r["source"].as_str().unwrap_or_default().to_string();
        if !sources.contains(&s) {
            sources.push(s);
        }
    }
    let x = |field: &str| {
        json!({"field": field, "type": "quantitative", "title": "frequency [Hz]",
               "scale": axis_scale(Scale::Log, domain)})
    };
    let title = format!("Excitation and isolation windows: {vessel}");
    Plot {
        name: "excitation_overview".into(),
        title: title.clone(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            "width": 720,
            "height": 320,
            "layer": [
                {"data": {"values": window_rows},
                 "mark": {"type": "rect", "color": "#2ca02c", "opacity": 0.15, "tooltip": true, "clip": true},
                 "encoding": {"x": x("min_hz"), "x2": {"field": "max_hz"},
                              "y": {"datum": 0}, "y2": {"datum": 1.05},
                              "tooltip": [{"field": "label"}]}},
                {"data": {"values": band_rows},
                 "mark": {"type": "rect", "tooltip": true, "clip": true},
                 "encoding": {"x": x("min_hz"), "x2": {"field": "max_hz"},
                              "y": {"field": "level", "type": "quantitative"}, "y2": {"datum": 0},
                              "color": ordered_color("source", &sources, Some("source")),
                              "opacity": {"field": "opacity", "type": "quantitative", "scale": null},
                              "tooltip": [{"field": "source"}, {"field": "origin"},
                                          {"field": "min_hz", "format": ".3g"},
                                          {"field": "max_hz", "format": ".3g"}]}},
                {"data": {"values": line_rows},
                 "mark": {"type": "line", "clip": true},
                 "encoding": {"x": x("f_hz"),
                              "y": {"field": "level", "type": "quantitative",
                                    "title": "level (bands; spectra normalised to their peak)",
                                    "scale": {"domain": [0, 1.05]}},
                              "color": ordered_color("source", &sources, Some("source")),
                              "strokeDash": {"field": "measured", "type": "nominal", "title": "measured"}}}
            ]
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    /// The typical CSD of thesis Tables 4–5 (as the default catalogue seeds it).
    pub(crate) fn typical_csd() -> Vessel {
        Vessel::from_json(
            &json!({"name": "typical CSD", "vessel_type": "cutter_suction_dredger",
                "length_overall_m": 104.0, "beam_m": 18.6, "depth_m": 5.0, "draught_m": 3.5,
                "wave_motion_max_hz": 0.3,
                "sources": [
                    {"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6},
                    {"kind": "pump", "name": "submerged dredge pump", "rpm": 216.0, "blades": 3},
                    {"kind": "pump", "name": "inboard dredge pump", "rpm": 324.0, "blades": 3},
                    {"kind": "motor", "name": "e-motor", "rpm": 1000.0, "orders": [1.0]},
                    {"kind": "engine", "name": "diesel engine", "rpm_min": 600.0, "rpm_max": 1500.0, "orders": [1.0]}
                ]}),
            "",
        )
        .unwrap()
    }

    fn jonswap(hs: f64, tp: f64) -> SpectrumRef {
        SpectrumRef {
            id: "s1".into(),
            name: Some("sea".into()),
            kind: "jonswap".into(),
            spectrum: Spectrum::from_json(
                &json!({"kind": "jonswap", "hs_m": hs, "tp_s": tp, "gamma": 3.3}),
                "",
            )
            .unwrap(),
        }
    }

    #[test]
    fn typical_inventory_gives_the_thesis_windows_between_its_primary_bands() {
        let e = excitation(&typical_csd(), &[], DEFAULT_MARGIN);
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        // Thesis Fig. 3-13 draws the windows between the primary bands only.
        let primary: Vec<Band> = e.bands.iter().filter(|b| b.primary).cloned().collect();
        let w: Vec<(f64, f64)> = windows(&primary, DEFAULT_MARGIN)
            .iter()
            .map(|w| (w.min_hz, w.max_hz))
            .collect();
        assert_eq!(w.len(), 2, "{w:?}");
        assert!(close(w[0].0, 0.36) && close(w[0].1, 1.6), "{w:?}");
        assert!(close(w[1].0, 4.8) && close(w[1].1, 8.0), "{w:?}");
        // deckvib advertises the gaps between every band it checks: the cutter's shaft rate
        // (0.33–0.67 Hz) narrows the first window, its ×2 and ×3 blade passing and the
        // pumps' shaft rates close the second.
        let w: Vec<(f64, f64)> = e.windows.iter().map(|w| (w.min_hz, w.max_hz)).collect();
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(close(w[0].0, 0.8) && close(w[0].1, 1.6), "{w:?}");
        assert!(close(e.target_hz.unwrap(), (0.8f64 * 1.6).sqrt()));
        // waves + cutter (shaft + 3 harmonics) + 2 pumps (shaft + 3 each) + motor + engine
        assert_eq!(e.bands.len(), 1 + 4 + 4 + 4 + 1 + 1);
    }

    #[test]
    fn a_sea_state_band_bounds_the_lowest_window() {
        // Without the cutter (whose shaft rate, 0.33–0.67 Hz, would bound the lowest window)
        // the lowest window runs from the wave band to the pumps' shaft rate (3.6 Hz).
        let v = Vessel::from_json(
            &json!({"name": "pumps only", "vessel_type": "cutter_suction_dredger",
                "length_overall_m": 104.0, "beam_m": 18.6, "depth_m": 5.0, "draught_m": 3.5,
                "wave_motion_max_hz": 0.3,
                "sources": [{"kind": "pump", "name": "submerged dredge pump", "rpm": 216.0, "blades": 3}]}),
            "",
        )
        .unwrap();
        // Tp = 9 s, γ = 3.3: the 1 % band is about 0.07–0.28 Hz, inside the typical 0.3 Hz.
        let e = excitation(&v, &[jonswap(2.0, 9.0)], DEFAULT_MARGIN);
        let s = &e.sea_states[0];
        let (lo, hi) = (s.min_hz.unwrap(), s.max_hz.unwrap());
        assert!(lo > 0.06 && lo < 0.09 && hi > 0.26 && hi < 0.3, "{s:?}");
        assert!((s.peak_hz.unwrap() - 1.0 / 9.0).abs() < 0.002);
        assert!((e.windows[0].min_hz - 0.36).abs() < 1e-9);
        // A short sea (Tp = 4 s) reaches past 0.3 Hz: the lowest window narrows.
        let e = excitation(&v, &[jonswap(1.0, 4.0)], DEFAULT_MARGIN);
        let hi = e.sea_states[0].max_hz.unwrap();
        assert!(hi > 0.5, "{hi}");
        assert!((e.windows[0].gap_min_hz - hi).abs() < 1e-12);
    }

    #[test]
    fn plot_is_vega_lite_with_windows_bands_and_lines() {
        let e = excitation(&typical_csd(), &[jonswap(2.0, 9.0)], DEFAULT_MARGIN);
        let spec = &e.plot.spec;
        assert_eq!(spec["$schema"], VEGA_LITE_SCHEMA);
        let layers = spec["layer"].as_array().unwrap();
        assert_eq!(
            layers[0]["data"]["values"].as_array().unwrap().len(),
            e.windows.len()
        );
        assert_eq!(
            layers[1]["data"]["values"].as_array().unwrap().len(),
            e.bands.len()
        );
        let n_line = layers[2]["data"]["values"].as_array().unwrap().len();
        assert!(n_line > 100 && n_line < 400, "{n_line}");
        assert_eq!(layers[1]["encoding"]["x"]["scale"]["type"], "log");
        // serde_json writes a NaN as null: every plotted number must be a number.
        for layer in layers {
            for row in layer["data"]["values"].as_array().unwrap() {
                for k in ["min_hz", "max_hz", "f_hz", "level"] {
                    assert!(row.get(k).is_none_or(|v| v.is_f64()), "{row}");
                }
            }
        }
    }

    /// The JSON bodies of the default catalogue migration (the SQL literals that are objects).
    fn seeded_bodies() -> Vec<serde_json::Value> {
        let sql = include_str!("../../migrations/20261215000002_default_catalogue.sql");
        sql.split('\'')
            .filter(|lit| lit.trim_start().starts_with('{'))
            .map(|lit| serde_json::from_str(lit).expect("a seeded body is JSON"))
            .collect()
    }

    #[test]
    fn every_seeded_body_validates_and_the_example_has_one_window() {
        let bodies = seeded_bodies();
        assert_eq!(bodies.len(), 3);
        let vessel = Vessel::from_json(&bodies[0], "").unwrap();
        let mut spectra = Vec::new();
        for (i, b) in bodies[1..].iter().enumerate() {
            // The whole stored body, provenance included, as the catalogue parses it.
            let entry = crate::spectra::SpectrumEntry::from_json(b).unwrap();
            assert_eq!(b["typical"], true);
            spectra.push(SpectrumRef {
                id: vessel.spectrum_ids()[i].clone(),
                name: b["name"].as_str().map(str::to_string),
                kind: b["kind"].as_str().unwrap().to_string(),
                spectrum: entry.spectrum,
            });
        }
        assert_eq!(vessel.sources(), typical_csd().sources());
        let e = excitation(&vessel, &spectra, DEFAULT_MARGIN);
        let w: Vec<(f64, f64, f64, f64)> = e
            .windows
            .iter()
            .map(|w| (w.gap_min_hz, w.gap_max_hz, w.min_hz, w.max_hz))
            .collect();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        // Between every band checked: the cutter's shaft rate (to 40/60 Hz) and blade passing.
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(close(w[0].0, 40.0 / 60.0) && close(w[0].1, 2.0), "{w:?}");
        assert!(close(w[0].2, 0.8) && close(w[0].3, 1.6), "{w:?}");
        for s in &e.sea_states {
            assert!(s.max_hz.unwrap() < 0.3, "{s:?}");
        }
    }
}
