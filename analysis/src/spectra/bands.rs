//! Excitation bands of rotating machinery and the isolation windows between them (thesis
//! §3.2.3–3.2.5, Tables 4–5, Fig. 3-13).
//!
//! A machine turning at `n` rpm excites at its shaft rate `n/60` Hz and its orders; a bladed
//! one (cutter head, pump impeller, propeller) mainly at the blade-passing frequency
//! `B · n/60` and its harmonics. An rpm range makes each of these a band.
//!
//! The *primary* bands — sea-state motion, the first blade-passing harmonic of bladed
//! machines, the stated orders of engines and motors — are what the thesis' inventory lists
//! (Fig. 3-13 draws its windows between them). Shaft rates of bladed machines and higher
//! harmonics are secondary (thesis §3.2.3: "almost never present"), but the approval check
//! keeps natural frequencies off them too; so the windows deckvib advertises are the gaps
//! between *all* the bands it checks (`windows` takes the list it is given), and a natural
//! frequency at any window's centre passes the resonance rule.

use serde::{Deserialize, Serialize};

/// What kind of machine a source is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum SourceKind {
    Cutter,
    Pump,
    Engine,
    Motor,
    Propeller,
}

/// A validated rotating source: rpm range, blades or orders, harmonics of blade passing.
#[derive(Debug, Clone, PartialEq)]
pub struct RotatingSource {
    pub kind: SourceKind,
    pub name: String,
    pub rpm_min: f64,
    pub rpm_max: f64,
    /// Number of blades of a bladed machine (≥ 1).
    pub blades: Option<u32>,
    /// Excitation orders of the shaft rate (an engine's firing orders; `[1]` for a motor).
    pub orders: Vec<f64>,
    /// Blade-passing harmonics to list (×1…×n, n ≥ 1).
    pub harmonics: u32,
}

/// Where a band comes from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Origin {
    /// The vessel's wave-induced motion.
    Sea,
    /// `order × rpm/60`.
    ShaftOrder { order: f64 },
    /// `harmonic × blades × rpm/60`.
    BladePassing { blades: u32, harmonic: u32 },
    /// A line of a measured line spectrum.
    Measured,
}

/// One excitation band.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Band {
    /// The source's name.
    pub source: String,
    pub origin: Origin,
    /// rpm range that makes the band (absent for the sea).
    pub rpm_min: Option<f64>,
    pub rpm_max: Option<f64>,
    pub min_hz: f64,
    pub max_hz: f64,
    /// Whether it bounds the isolation windows (see the module doc).
    pub primary: bool,
}

/// Bands of a rotating source: shaft orders, then blade-passing harmonics.
pub fn bands(s: &RotatingSource) -> Vec<Band> {
    let (f0, f1) = (s.rpm_min / 60.0, s.rpm_max / 60.0);
    let band = |origin, factor: f64, primary| Band {
        source: s.name.clone(),
        origin,
        rpm_min: Some(s.rpm_min),
        rpm_max: Some(s.rpm_max),
        min_hz: factor * f0,
        max_hz: factor * f1,
        primary,
    };
    let mut out = Vec::new();
    // A bladed machine's shaft rate is secondary unless its orders are stated explicitly.
    let orders: &[f64] = if s.orders.is_empty() && s.blades.is_some() {
        &[1.0]
    } else {
        &s.orders
    };
    let explicit = !s.orders.is_empty() || s.blades.is_none();
    for &k in orders {
        out.push(band(Origin::ShaftOrder { order: k }, k, explicit));
    }
    if let Some(b) = s.blades {
        for n in 1..=s.harmonics.max(1) {
            let origin = Origin::BladePassing {
                blades: b,
                harmonic: n,
            };
            out.push(band(origin, f64::from(n * b), n == 1));
        }
    }
    out
}

/// The sea-state band `[0, max_hz]` (thesis §3.2.2: no significant motion above 0.3 Hz).
pub fn sea_band(name: &str, max_hz: f64) -> Band {
    Band {
        source: name.to_string(),
        origin: Origin::Sea,
        rpm_min: None,
        rpm_max: None,
        min_hz: 0.0,
        max_hz,
        primary: true,
    }
}

/// A frequency gap where natural frequencies may sit.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Window {
    /// The gap between the primary bands' edges [Hz].
    pub gap_min_hz: f64,
    pub gap_max_hz: f64,
    /// The gap less the margin on both sides: `gap_min·(1 + m)` to `gap_max·(1 − m)` [Hz].
    pub min_hz: f64,
    pub max_hz: f64,
    /// Relative margin applied (0.2 = ±20 %).
    pub margin: f64,
    /// Recommended natural frequency: the geometric centre `√(min·max)`, the point furthest
    /// (in frequency ratio) from both neighbouring bands.
    pub target_hz: f64,
}

/// Isolation windows between `bands` (every band given, primary or not), each narrowed by `margin`;
/// gaps the margin closes are not windows. Above the last band the window is open-ended and
/// not listed (every natural frequency there amplifies the bands below it).
pub fn windows(bands: &[Band], margin: f64) -> Vec<Window> {
    let mut iv: Vec<(f64, f64)> = bands.iter().map(|b| (b.min_hz, b.max_hz)).collect();
    iv.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut merged: Vec<(f64, f64)> = Vec::new();
    for (lo, hi) in iv {
        match merged.last_mut() {
            Some(last) if lo <= last.1 => last.1 = last.1.max(hi),
            _ => merged.push((lo, hi)),
        }
    }
    merged
        .windows(2)
        .filter_map(|w| {
            let (gap_min_hz, gap_max_hz) = (w[0].1, w[1].0);
            let (min_hz, max_hz) = (gap_min_hz * (1.0 + margin), gap_max_hz * (1.0 - margin));
            (min_hz < max_hz).then(|| Window {
                gap_min_hz,
                gap_max_hz,
                min_hz,
                max_hz,
                margin,
                target_hz: (min_hz * max_hz).sqrt(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn src(
        kind: SourceKind,
        name: &str,
        rpm: (f64, f64),
        blades: Option<u32>,
        orders: &[f64],
    ) -> RotatingSource {
        RotatingSource {
            kind,
            name: name.into(),
            rpm_min: rpm.0,
            rpm_max: rpm.1,
            blades,
            orders: orders.to_vec(),
            harmonics: 3,
        }
    }

    /// The typical cutter suction dredger (thesis Tables 4–5): waves < 0.3 Hz, cutter 20–40 rpm
    /// × 6 blades, pumps 216 and 324 rpm × 3 blades, e-motor and diesel near 1,000 rpm (diesel
    /// 10–25 Hz: 600–1,500 rpm, order 1).
    fn inventory() -> Vec<Band> {
        let mut b = vec![sea_band("waves", 0.3)];
        for s in [
            src(SourceKind::Cutter, "cutter", (20.0, 40.0), Some(6), &[]),
            src(
                SourceKind::Pump,
                "submerged dredge pump",
                (216.0, 216.0),
                Some(3),
                &[],
            ),
            src(
                SourceKind::Pump,
                "inboard dredge pump",
                (324.0, 324.0),
                Some(3),
                &[],
            ),
            src(SourceKind::Motor, "e-motor", (1000.0, 1000.0), None, &[1.0]),
            src(
                SourceKind::Engine,
                "diesel engine",
                (600.0, 1500.0),
                None,
                &[1.0],
            ),
        ] {
            b.extend(bands(&s));
        }
        b
    }

    #[test]
    fn cutter_bands_by_hand() {
        let b = bands(&src(
            SourceKind::Cutter,
            "cutter",
            (20.0, 40.0),
            Some(6),
            &[],
        ));
        let hz: Vec<(f64, f64, bool)> = b.iter().map(|b| (b.min_hz, b.max_hz, b.primary)).collect();
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        let want = [
            (1.0 / 3.0, 2.0 / 3.0, false),
            (2.0, 4.0, true),
            (4.0, 8.0, false),
            (6.0, 12.0, false),
        ];
        assert_eq!(hz.len(), want.len());
        for (g, w) in hz.iter().zip(want) {
            assert!(
                close(g.0, w.0) && close(g.1, w.1) && g.2 == w.2,
                "{g:?} vs {w:?}"
            );
        }
        assert_eq!(
            b[1].origin,
            Origin::BladePassing {
                blades: 6,
                harmonic: 1
            }
        );
        let pump = bands(&src(SourceKind::Pump, "p", (216.0, 216.0), Some(3), &[]));
        assert!((pump[1].min_hz - 10.8).abs() < 1e-12);
    }

    fn primary(b: Vec<Band>) -> Vec<Band> {
        b.into_iter().filter(|b| b.primary).collect()
    }

    /// The windows between the primary bands of the default inventory are thesis Fig. 3-13's 0.3–2 Hz and 4–10 Hz,
    /// narrowed by the ±20 % margin: 0.36–1.6 Hz and 4.8–8.0 Hz.
    #[test]
    fn default_inventory_windows_are_the_thesis_gaps() {
        let w = windows(&primary(inventory()), 0.2);
        assert_eq!(w.len(), 2, "{w:?}");
        let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(close(w[0].gap_min_hz, 0.3) && close(w[0].gap_max_hz, 2.0));
        assert!(close(w[1].gap_min_hz, 4.0) && close(w[1].gap_max_hz, 10.0));
        assert!(close(w[0].min_hz, 0.36) && close(w[0].max_hz, 1.6));
        assert!(close(w[1].min_hz, 4.8) && close(w[1].max_hz, 8.0));
        assert!(close(w[0].target_hz, (0.36f64 * 1.6).sqrt()));
    }

    #[test]
    fn a_margin_can_close_a_window() {
        let w = windows(&primary(inventory()), 0.45);
        assert_eq!(w.len(), 1); // 4·1.45 = 5.8 > 10·0.55 = 5.5 closes 4–10 Hz
        assert!((w[0].min_hz - 0.435).abs() < 1e-12);
    }
}
