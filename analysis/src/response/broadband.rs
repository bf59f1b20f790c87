//! A broadband input at every point and axis, integrated on a grid that resolves the cabin's
//! own peaks, with the convergence check the report states.
//!
//! Why: a deck PSD measured at 1 Hz steps under a 2 %-damped heave mode at 5.5 Hz has one
//! sample per four half-power widths; the trapezoid on the input's own samples read ISO 6954
//! 5.7 mm/s where the integral is 10.1. The integrand `|T_p H e|² S` is therefore evaluated
//! on the user's grid inside the input's range, the input's own samples, and points every
//! tenth of a half-power width `2ζ f_n` within ±5 widths of each natural frequency. The
//! trapezoid on that grid is compared with the trapezoid on every other point of it (the
//! difference is about three times the grid's own error), and every interval is halved until
//! the largest velocity rms and ISO 6954 value of the two agree to [`CONVERGENCE_TOLERANCE`]
//! (at most [`MAX_HALVINGS`] times).

use serde::{Deserialize, Serialize};

use super::{
    apply, weighting_for, BroadbandResponse, BroadbandSource, Context, PerAxis, ISO2631_RANGE_HZ,
    ISO6954_RANGE_HZ,
};
use crate::criteria::wm_velocity_gain;
use crate::spectra::moments::band_integral;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Relative difference of the rms between a grid and every other point of it below which the
/// integral on the grid counts as converged (0.5 %).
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
    /// Times every interval was halved after the first check failed; the values are on the
    /// last grid (`points`).
    pub halvings: usize,
    pub points: usize,
    /// The largest velocity rms over points and axes on the last grid and on every other
    /// point of it (the grid coarsened once) [mm/s].
    pub velocity_rms_mm_per_s: f64,
    pub velocity_rms_coarser_mm_per_s: f64,
    /// Largest relative change between those two, of the velocity rms and the ISO 6954 value
    /// of every point and axis (relative to the largest of each) [%]: about three times the
    /// last grid's own error.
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
/// displacement of the cabin and of the deck under it [m²/Hz], and the frequency's weights.
struct Samples {
    f: Vec<f64>,
    cabin: Vec<f64>,
    deck: Vec<f64>,
    w: Vec<Weights>,
}

/// What turns a displacement PSD into the integrands at one frequency: ω², ω⁴ and the
/// squared gains of Wm (as a velocity weighting), Wk and Wd.
#[derive(Clone, Copy)]
struct Weights {
    w2: f64,
    w4: f64,
    wm2: f64,
    wk2: f64,
    wd2: f64,
}

impl Weights {
    fn at(f: f64) -> Weights {
        let w2 = (TWO_PI * f).powi(2);
        Weights {
            w2,
            w4: w2 * w2,
            wm2: wm_velocity_gain(f).powi(2),
            wk2: weighting_for(2).gain(f).powi(2),
            wd2: weighting_for(0).gain(f).powi(2),
        }
    }

    /// The squared gain of axis `a`'s ISO 2631-1 weighting (Wk vertical, Wd horizontal).
    fn w2631(&self, a: usize) -> f64 {
        if a == 2 {
            self.wk2
        } else {
            self.wd2
        }
    }
}

impl Samples {
    fn with_capacity(n: usize, np3: usize) -> Samples {
        Samples {
            f: Vec::with_capacity(n),
            cabin: Vec::with_capacity(n * np3),
            deck: Vec::with_capacity(n * np3),
            w: Vec::with_capacity(n),
        }
    }

    /// Evaluates the integrand at `f` and appends it (zeros where the input is undefined or
    /// the dynamic stiffness singular).
    fn push(&mut self, cx: &Context, src: &BroadbandSource, f: f64, singular: &mut Vec<f64>) {
        self.f.push(f);
        self.w.push(Weights::at(f));
        let np3 = 3 * cx.tp.len();
        let (c0, d0) = (self.cabin.len(), self.deck.len());
        self.cabin.resize(c0 + np3, 0.0);
        self.deck.resize(d0 + np3, 0.0);
        let Some((s, e)) = src.at(f) else { return };
        let Some(he) = cx.sys.transmit(f, &e) else {
            singular.push(f);
            return;
        };
        for (p, tp) in cx.tp.iter().enumerate() {
            let x = apply(tp, &he);
            let u = apply(tp, &e);
            for a in 0..3 {
                self.cabin[c0 + 3 * p + a] = x[a].norm_sqr() * s;
                self.deck[d0 + 3 * p + a] = u[a].norm_sqr() * s;
            }
        }
    }

    fn new(cx: &Context, src: &BroadbandSource, f: &[f64], singular: &mut Vec<f64>) -> Samples {
        let mut s = Samples::with_capacity(f.len(), 3 * cx.tp.len());
        for &x in f {
            s.push(cx, src, x, singular);
        }
        s
    }

    /// Every interval halved: the midpoints evaluated, the old samples kept.
    fn halved(self, cx: &Context, src: &BroadbandSource, singular: &mut Vec<f64>) -> Samples {
        let np3 = 3 * cx.tp.len();
        let n = self.f.len();
        let mut out = Samples::with_capacity(2 * n, np3);
        for i in 0..n {
            if i > 0 {
                out.push(cx, src, 0.5 * (self.f[i - 1] + self.f[i]), singular);
            }
            out.f.push(self.f[i]);
            out.w.push(self.w[i]);
            out.cabin
                .extend_from_slice(&self.cabin[i * np3..(i + 1) * np3]);
            out.deck
                .extend_from_slice(&self.deck[i * np3..(i + 1) * np3]);
        }
        out
    }

    /// `∫ which[i, k] · g(weights_i) df` over `[lo, hi]` on the samples of `on`.
    #[allow(clippy::too_many_arguments)]
    fn integral(
        &self,
        on: &Subgrid,
        which: &[f64],
        k: usize,
        np3: usize,
        g: impl Fn(&Weights) -> f64,
        lo: f64,
        hi: f64,
    ) -> f64 {
        let idx = &on.idx;
        band_integral(
            &on.f,
            |j| which[idx[j] * np3 + k] * g(&self.w[idx[j]]),
            lo,
            hi,
        )
    }

    /// Per point and axis: velocity rms over `range` and the ISO 6954 value [mm/s], on the
    /// samples of `on`.
    fn measures(&self, on: &Subgrid, np3: usize, range: [f64; 2]) -> Vec<(f64, f64)> {
        let (lo, hi) = ISO6954_RANGE_HZ;
        (0..np3)
            .map(|k| {
                let v = self.integral(on, &self.cabin, k, np3, |w| w.w2, range[0], range[1]);
                let m = self.integral(on, &self.cabin, k, np3, |w| w.w2 * w.wm2, lo, hi);
                (1e3 * v.sqrt(), 1e3 * m.sqrt())
            })
            .collect()
    }

    /// Every sample, and every other one (both ends kept): the grid and its coarsening.
    fn all_and_every_other(&self) -> (Subgrid, Subgrid) {
        let n = self.f.len();
        let mut half: Vec<usize> = (0..n).step_by(2).collect();
        if n > 1 && half.last() != Some(&(n - 1)) {
            half.push(n - 1);
        }
        (self.subgrid((0..n).collect()), self.subgrid(half))
    }

    fn subgrid(&self, idx: Vec<usize>) -> Subgrid {
        Subgrid {
            f: idx.iter().map(|i| self.f[*i]).collect(),
            idx,
        }
    }
}

/// Some of the samples (ascending indices) with their frequencies, built once per check so
/// that each integral over them reads them without copying.
struct Subgrid {
    f: Vec<f64>,
    idx: Vec<usize>,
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
    let mut s = Samples::new(cx, src, &grid, singular);
    // The trapezoid on the grid against the trapezoid on every other point of it: their
    // difference is three times the grid's own error (Richardson), so a grid that agrees
    // with its coarsening to 0.5 % is converged well within it. Where not, halve and repeat.
    let mut halvings = 0;
    let (after, before, ch) = loop {
        let (all, half) = s.all_and_every_other();
        let fine = s.measures(&all, np3, range);
        let coarse = s.measures(&half, np3, range);
        let ch = change(&fine, &coarse);
        if ch <= CONVERGENCE_TOLERANCE || halvings == MAX_HALVINGS {
            break (fine, coarse, ch);
        }
        s = s.halved(cx, src, singular);
        halvings += 1;
    };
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
    let overlaps = |r: (f64, f64)| range[1] >= r.0 && range[0] <= r.1;
    let [lo, hi] = range;
    let all = s.subgrid((0..s.f.len()).collect());
    for (p, axes) in acc.iter_mut().enumerate() {
        for (a, x) in axes.iter_mut().enumerate() {
            let k = 3 * p + a;
            let rms = |which: &[f64], g: fn(&Weights) -> f64| {
                s.integral(&all, which, k, np3, g, lo, hi).sqrt()
            };
            let c = &mut x.comfort;
            if overlaps(ISO6954_RANGE_HZ) {
                let (l, h) = ISO6954_RANGE_HZ;
                let v = s.integral(&all, &s.cabin, k, np3, |w| w.w2 * w.wm2, l, h);
                c.v6954_sq += 1e6 * v;
                c.reached_6954 = true;
            }
            if overlaps(ISO2631_RANGE_HZ) {
                let (l, h) = ISO2631_RANGE_HZ;
                c.a2631_sq += s.integral(&all, &s.cabin, k, np3, |w| w.w4 * w.w2631(a), l, h);
                c.reached_2631 = true;
            }
            x.broadband.push(BroadbandResponse {
                input: label.to_string(),
                displacement_rms_mm: 1e3 * rms(&s.cabin, |_| 1.0),
                velocity_rms_mm_per_s: 1e3 * rms(&s.cabin, |w| w.w2),
                acceleration_rms_m_per_s2: rms(&s.cabin, |w| w.w4),
                deck_velocity_rms_mm_per_s: 1e3 * rms(&s.deck, |w| w.w2),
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
