//! A tonal band at every point and axis: the worst frequency of `|[T_p H e]_a|` (and of the
//! two weighted comfort values) located inside the band, and the value at its centre.

use nalgebra::Complex;

use super::{
    apply, in_range, weighting_for, BandResponse, Context, Motion, PerAxis, ToneLevel,
    BAND_SAMPLES, ISO2631_RANGE_HZ, ISO6954_RANGE_HZ,
};
use crate::criteria::wm_velocity_gain;
use crate::numerics::peak::{refine_maximum, sample_points, sampled_maximum};
use crate::spectra::{Band, Direction};

/// One tonal input, borrowed from its `DeckInput::Tonal`.
pub(super) struct Tone<'a> {
    pub label: &'a str,
    pub band: &'a Band,
    pub direction: Option<Direction>,
    pub level: Option<ToneLevel>,
    pub shape: &'a [f64; 6],
}

/// What is maximised over the band at one point and axis.
#[derive(Clone, Copy)]
enum Objective {
    /// `|[T_p H e]_a|`.
    Transmissibility,
    /// ISO 6954 Wm-weighted rms velocity of the response [mm/s] (0 outside 1–80 Hz).
    Iso6954(ToneLevel),
    /// ISO 2631-1 weighted rms acceleration [m/s²] (0 outside 0.5–80 Hz).
    Iso2631(ToneLevel),
}

impl Objective {
    /// The objective at `f` from the transmissibility `t` there.
    fn of(self, t: f64, f: f64, axis: usize) -> f64 {
        match self {
            Objective::Transmissibility => t,
            Objective::Iso6954(l) => {
                if !(ISO6954_RANGE_HZ.0..=ISO6954_RANGE_HZ.1).contains(&f) {
                    return 0.0;
                }
                let m = Motion::of(t * l.amplitude_si, l.quantity, f);
                wm_velocity_gain(f) * m.velocity_rms_mm_per_s
            }
            Objective::Iso2631(l) => {
                if !(ISO2631_RANGE_HZ.0..=ISO2631_RANGE_HZ.1).contains(&f) {
                    return 0.0;
                }
                let m = Motion::of(t * l.amplitude_si, l.quantity, f);
                weighting_for(axis).gain(f) * m.acceleration_m_per_s2 / std::f64::consts::SQRT_2
            }
        }
    }
}

/// `|[T_p H(f) e]_a|` for every point and axis, or `None` where H is singular.
fn transmissibilities(cx: &Context, e: &[Complex<f64>; 6], f: f64) -> Option<Vec<[f64; 3]>> {
    let he = cx.sys.transmit(f, e)?;
    Some(
        cx.tp
            .iter()
            .map(|tp| apply(tp, &he).map(|x| x.norm()))
            .collect(),
    )
}

/// `|[T_p H(f) e]_a|` at one point and axis (the refinement's objective evaluation).
fn transmissibility(
    cx: &Context,
    e: &[Complex<f64>; 6],
    p: usize,
    a: usize,
    f: f64,
) -> Option<f64> {
    let he = cx.sys.transmit(f, e)?;
    Some(apply(&cx.tp[p], &he)[a].norm())
}

/// Adds one tonal band to every point and axis of `acc`.
pub(super) fn add(cx: &Context, tone: Tone, acc: &mut [[PerAxis; 3]], singular: &mut Vec<f64>) {
    let Tone {
        label,
        band,
        direction,
        level,
        shape,
    } = tone;
    let e = shape.map(|x| Complex::new(x, 0.0));
    let centre = 0.5 * (band.min_hz + band.max_hz);
    let inside: Vec<f64> = cx.modes.iter().map(|m| m.0).collect();
    let fs = sample_points(band.min_hz, band.max_hz, BAND_SAMPLES, &inside);
    let samples: Vec<Option<Vec<[f64; 3]>>> = fs
        .iter()
        .map(|&f| {
            let t = transmissibilities(cx, &e, f);
            if t.is_none() {
                singular.push(f);
            }
            t
        })
        .collect();
    let at_centre = transmissibilities(cx, &e, centre);
    if at_centre.is_none() {
        singular.push(centre);
    }
    let mut objectives = vec![Objective::Transmissibility];
    if let Some(l) = level {
        objectives.extend([Objective::Iso6954(l), Objective::Iso2631(l)]);
    }
    // The band's largest response in any point and axis: an axis whose response is below
    // 1e-9 of it carries rounding only (a decoupled direction) and is not searched.
    let scale = samples
        .iter()
        .flatten()
        .flat_map(|t| t.iter().flatten().copied())
        .fold(0.0, f64::max);
    for (p, axes) in acc.iter_mut().enumerate() {
        for (a, x) in axes.iter_mut().enumerate() {
            // [transmissibility, ISO 6954, ISO 2631] maxima, located.
            let mut best = [(0.0, band.min_hz); 3];
            let here = samples
                .iter()
                .flatten()
                .map(|t| t[p][a])
                .fold(0.0, f64::max);
            let search = here >= 1e-9 * scale;
            for (j, obj) in objectives.iter().enumerate() {
                let v: Vec<Option<f64>> = samples
                    .iter()
                    .zip(&fs)
                    .map(|(s, &f)| s.as_ref().map(|t| obj.of(t[p][a], f, a)))
                    .collect();
                let g = |f: f64| transmissibility(cx, &e, p, a, f).map(|t| obj.of(t, f, a));
                let m = if search {
                    refine_maximum(&fs, &v, g)
                } else {
                    sampled_maximum(&fs, &v)
                };
                if let Some(m) = m {
                    best[j] = (m.value, m.at_hz);
                }
            }
            let (tmax, fmax) = best[0];
            let tc = at_centre.as_ref().map_or(0.0, |t| t[p][a]);
            let deck = match (level, direction) {
                (Some(l), Some(d)) if super::direction_index(d) == a => {
                    Some(Motion::of(l.amplitude_si, l.quantity, fmax))
                }
                _ => None,
            };
            let c = &mut x.comfort;
            if level.is_some() {
                c.v6954_sq += best[1].0 * best[1].0;
                c.a2631_sq += best[2].0 * best[2].0;
                c.reached_6954 |= in_range(band, ISO6954_RANGE_HZ);
                c.reached_2631 |= in_range(band, ISO2631_RANGE_HZ);
            } else {
                c.missing_6954 += usize::from(in_range(band, ISO6954_RANGE_HZ));
                c.missing_2631 += usize::from(in_range(band, ISO2631_RANGE_HZ));
            }
            x.bands.push(BandResponse {
                input: label.to_string(),
                band: band.clone(),
                transmissibility_max: tmax,
                transmissibility_max_at_hz: fmax,
                transmissibility_centre: tc,
                deck,
                response_max: level.map(|l| Motion::of(tmax * l.amplitude_si, l.quantity, fmax)),
                response_centre: level.map(|l| Motion::of(tc * l.amplitude_si, l.quantity, centre)),
            });
        }
    }
}
