//! A broadband input at every point and axis, integrated on a grid that resolves the cabin's
//! own peaks, with the convergence check the report states.
//!
//! Why: a deck PSD measured at 1 Hz steps under a 2 %-damped heave mode at 5.5 Hz has one
//! sample per four half-power widths; the trapezoid on the input's own samples read ISO 6954
//! 5.7 mm/s where the integral is 10.1. The integrand `|T_p H e|² S` is therefore evaluated
//! on the user's grid inside the input's range, the input's own samples, and points every
//! tenth of a half-power width `2ζ f_n` within ±5 widths of each natural frequency; then
//! every interval is halved until the largest velocity rms and ISO 6954 value change by no
//! more than [`CONVERGENCE_TOLERANCE`] (at most [`MAX_HALVINGS`] times).

use serde::{Deserialize, Serialize};

use super::{
    apply, h_at, h_times, weighting_for, BroadbandResponse, BroadbandSource, Context, PerAxis,
    ISO2631_RANGE_HZ, ISO6954_RANGE_HZ,
};
use crate::criteria::wm_velocity_gain;
use crate::spectra::moments::band_rms;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Relative change of the rms between a grid and the grid with every interval halved below
/// which the integral counts as converged (0.5 %).
pub const CONVERGENCE_TOLERANCE: f64 = 0.005;
/// Halvings at most: 4 multiply the points by 16.
pub const MAX_HALVINGS: usize = 4;
/// Grid points per half-power width `2ζ f_n` around a natural frequency.
const POINTS_PER_HALF_POWER_WIDTH: f64 = 10.0;
/// Half-power widths refined on each side of a natural frequency.
const HALF_WIDTHS_REFINED: f64 = 5.0;
/// Damping ratio assumed for the refinement of a mode whose damping is unknown or below it:
/// the points are then spaced 0.02 % of f_n.
const ZETA_FLOOR: f64 = 1e-3;

/// The analysis grid of one broadband input and its convergence check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct BroadbandGrid {
    pub input: String,
    /// Where the input is defined [Hz].
    pub range_hz: [f64; 2],
    /// Points of the first grid: the user's grid inside the range, the input's own samples
    /// and the points refined around natural frequencies (`refined_points` of them).
    pub initial_points: usize,
    pub refined_points: usize,
    /// Times every interval was halved; the values are on the last grid (`points`).
    pub halvings: usize,
    pub points: usize,
    /// The largest velocity rms over points and axes on the last grid and on the grid before
    /// its last halving [mm/s].
    pub velocity_rms_mm_per_s: f64,
    pub velocity_rms_coarser_mm_per_s: f64,
    /// Largest relative change between those two grids, of the velocity rms and the ISO 6954
    /// value of every point and axis (relative to the largest of each) [%].
    pub change_percent: f64,
    /// `change_percent` ≤ 0.5 %.
    pub converged: bool,
}

/// The first analysis grid of an input: `base` (inside `range`), the range's edges and the
/// points refined around each natural frequency in the range; with the count refined.
/// `modes`: undamped natural frequency [Hz] and damping ratio.
pub fn analysis_grid(
    base: &[f64],
    range: [f64; 2],
    modes: &[(f64, Option<f64>)],
) -> (Vec<f64>, usize) {
    let [lo, hi] = range;
    let mut f: Vec<f64> = base
        .iter()
        .copied()
        .filter(|x| *x >= lo && *x <= hi && *x > 0.0)
        .collect();
    f.push(lo);
    f.push(hi);
    let mut refined = 0;
    for &(fn_, zeta) in modes {
        if !(fn_ > lo && fn_ < hi) {
            continue;
        }
        let width = 2.0 * zeta.unwrap_or(0.0).max(ZETA_FLOOR) * fn_;
        let step = width / POINTS_PER_HALF_POWER_WIDTH;
        let k = (HALF_WIDTHS_REFINED * POINTS_PER_HALF_POWER_WIDTH) as i64;
        for i in -k..=k {
            let x = fn_ + i as f64 * step;
            if x > lo && x < hi {
                f.push(x);
                refined += 1;
            }
        }
    }
    f.retain(|x| *x > 0.0);
    f.sort_by(f64::total_cmp);
    f.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
    (f, refined)
}

/// The integrand on a grid: per frequency, per point and axis (stride `3·np`), the PSD of
/// displacement of the cabin and of the deck under it [m²/Hz].
struct Samples {
    f: Vec<f64>,
    cabin: Vec<f64>,
    deck: Vec<f64>,
}

impl Samples {
    fn at(cx: &Context, src: &BroadbandSource, f: f64, singular: &mut Vec<f64>) -> Vec<f64> {
        let np = cx.tp.len();
        let mut out = vec![0.0; 6 * np];
        let Some((s, e)) = src.at(f) else { return out };
        let Some(h) = h_at(cx.sys, f) else {
            singular.push(f);
            return out;
        };
        let he = h_times(&h, &e);
        for (p, tp) in cx.tp.iter().enumerate() {
            let x = apply(tp, &he);
            let u = apply(tp, &e);
            for a in 0..3 {
                out[3 * p + a] = x[a].norm_sqr() * s;
                out[3 * (np + p) + a] = u[a].norm_sqr() * s;
            }
        }
        out
    }

    fn new(cx: &Context, src: &BroadbandSource, f: Vec<f64>, singular: &mut Vec<f64>) -> Samples {
        let np3 = 3 * cx.tp.len();
        let mut cabin = Vec::with_capacity(f.len() * np3);
        let mut deck = Vec::with_capacity(f.len() * np3);
        for &x in &f {
            let v = Samples::at(cx, src, x, singular);
            cabin.extend_from_slice(&v[..np3]);
            deck.extend_from_slice(&v[np3..]);
        }
        Samples { f, cabin, deck }
    }

    /// Every interval halved: the midpoints evaluated, the old samples kept.
    fn halved(self, cx: &Context, src: &BroadbandSource, singular: &mut Vec<f64>) -> Samples {
        let np3 = 3 * cx.tp.len();
        let n = self.f.len();
        let mut out = Samples {
            f: Vec::with_capacity(2 * n),
            cabin: Vec::with_capacity(2 * n * np3),
            deck: Vec::with_capacity(2 * n * np3),
        };
        for i in 0..n {
            if i > 0 {
                let m = 0.5 * (self.f[i - 1] + self.f[i]);
                let v = Samples::at(cx, src, m, singular);
                out.f.push(m);
                out.cabin.extend_from_slice(&v[..np3]);
                out.deck.extend_from_slice(&v[np3..]);
            }
            out.f.push(self.f[i]);
            out.cabin
                .extend_from_slice(&self.cabin[i * np3..(i + 1) * np3]);
            out.deck
                .extend_from_slice(&self.deck[i * np3..(i + 1) * np3]);
        }
        out
    }

    /// The PSD of `which` at point-axis `k`, times `g(f)`, over the grid.
    fn series(&self, which: &[f64], k: usize, np3: usize, g: impl Fn(f64) -> f64) -> Vec<f64> {
        self.f
            .iter()
            .enumerate()
            .map(|(i, f)| which[i * np3 + k] * g(*f))
            .collect()
    }

    /// Per point and axis: velocity rms over `range` and the ISO 6954 value [mm/s].
    fn measures(&self, np3: usize, range: [f64; 2]) -> Vec<(f64, f64)> {
        (0..np3)
            .map(|k| {
                let sv = self.series(&self.cabin, k, np3, |f| (TWO_PI * f).powi(2));
                let wv: Vec<f64> = self
                    .f
                    .iter()
                    .zip(&sv)
                    .map(|(f, s)| wm_velocity_gain(*f).powi(2) * s)
                    .collect();
                (
                    1e3 * band_rms(&self.f, &sv, range[0], range[1]),
                    1e3 * band_rms(&self.f, &wv, ISO6954_RANGE_HZ.0, ISO6954_RANGE_HZ.1),
                )
            })
            .collect()
    }
}

/// Largest change between two sets of measures, relative to the largest of each measure.
fn change(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    let rel = |get: fn(&(f64, f64)) -> f64| {
        let top = b.iter().map(get).fold(0.0, f64::max);
        if top <= 0.0 {
            return 0.0;
        }
        a.iter()
            .zip(b)
            .map(|(x, y)| (get(x) - get(y)).abs() / top)
            .fold(0.0, f64::max)
    };
    rel(|m| m.0).max(rel(|m| m.1))
}

/// Adds one broadband input to every point and axis of `acc`; returns its grid check.
pub(super) fn add(
    cx: &Context,
    label: &str,
    range: [f64; 2],
    base: &[f64],
    src: &BroadbandSource,
    acc: &mut [[PerAxis; 3]],
    singular: &mut Vec<f64>,
) -> BroadbandGrid {
    let np3 = 3 * cx.tp.len();
    let (grid, refined) = analysis_grid(base, range, cx.modes);
    let initial_points = grid.len();
    let mut s = Samples::new(cx, src, grid, singular);
    let mut before = s.measures(np3, range);
    let (mut halvings, mut ch, mut after) = (0, f64::INFINITY, before.clone());
    while halvings < MAX_HALVINGS && ch > CONVERGENCE_TOLERANCE {
        s = s.halved(cx, src, singular);
        halvings += 1;
        before = std::mem::replace(&mut after, s.measures(np3, range));
        ch = change(&after, &before);
    }
    let top = |m: &[(f64, f64)]| m.iter().map(|x| x.0).fold(0.0, f64::max);
    let check = BroadbandGrid {
        input: label.to_string(),
        range_hz: range,
        initial_points,
        refined_points: refined,
        halvings,
        points: s.f.len(),
        velocity_rms_mm_per_s: top(&after),
        velocity_rms_coarser_mm_per_s: top(&before),
        change_percent: 100.0 * ch,
        converged: ch <= CONVERGENCE_TOLERANCE,
    };
    accumulate(&s, label, range, acc);
    check
}

/// The rms values and comfort sums of the converged samples, into `acc`.
fn accumulate(s: &Samples, label: &str, range: [f64; 2], acc: &mut [[PerAxis; 3]]) {
    let np3 = 3 * acc.len();
    let rms = |v: &[f64]| band_rms(&s.f, v, range[0], range[1]);
    let overlaps = |r: (f64, f64)| range[1] >= r.0 && range[0] <= r.1;
    for (p, axes) in acc.iter_mut().enumerate() {
        for (a, x) in axes.iter_mut().enumerate() {
            let k = 3 * p + a;
            let sx = s.series(&s.cabin, k, np3, |_| 1.0);
            let sv = s.series(&s.cabin, k, np3, |f| (TWO_PI * f).powi(2));
            let sa = s.series(&s.cabin, k, np3, |f| (TWO_PI * f).powi(4));
            let sdv = s.series(&s.deck, k, np3, |f| (TWO_PI * f).powi(2));
            let c = &mut x.comfort;
            if overlaps(ISO6954_RANGE_HZ) {
                let wv: Vec<f64> =
                    s.f.iter()
                        .zip(&sv)
                        .map(|(f, v)| wm_velocity_gain(*f).powi(2) * v)
                        .collect();
                let (lo, hi) = ISO6954_RANGE_HZ;
                c.v6954_sq += (1e3 * band_rms(&s.f, &wv, lo, hi)).powi(2);
                c.reached_6954 = true;
            }
            if overlaps(ISO2631_RANGE_HZ) {
                let wa: Vec<f64> =
                    s.f.iter()
                        .zip(&sa)
                        .map(|(f, v)| weighting_for(a).gain(*f).powi(2) * v)
                        .collect();
                let (lo, hi) = ISO2631_RANGE_HZ;
                c.a2631_sq += band_rms(&s.f, &wa, lo, hi).powi(2);
                c.reached_2631 = true;
            }
            x.broadband.push(BroadbandResponse {
                input: label.to_string(),
                displacement_rms_mm: 1e3 * rms(&sx),
                velocity_rms_mm_per_s: 1e3 * rms(&sv),
                acceleration_rms_m_per_s2: rms(&sa),
                deck_velocity_rms_mm_per_s: 1e3 * rms(&sdv),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_resolves_each_mode_in_range_at_a_tenth_of_its_half_power_width() {
        let (g, refined) = analysis_grid(
            &[1.0, 2.0, 3.0, 10.0],
            [1.0, 9.0],
            &[(5.5, Some(0.02)), (20.0, Some(0.02))],
        );
        assert_eq!(
            refined, 101,
            "±5 widths at 10 points each, the mode itself once"
        );
        let near: Vec<f64> = g
            .iter()
            .copied()
            .filter(|f| (f - 5.5).abs() < 0.5)
            .collect();
        let step = near.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        assert!((step - 2.0 * 0.02 * 5.5 / 10.0).abs() < 1e-12, "{step}");
        assert_eq!(g.first(), Some(&1.0));
        assert_eq!(
            g.last(),
            Some(&9.0),
            "the base point at 10 Hz is outside the range"
        );
    }
}
