//! The largest value of a function over an interval, located rather than sampled: a
//! resonance between two samples is otherwise under-read by the square of the sample spacing
//! over the half-power width (64 samples over a 2–4 Hz band read a mode of loss factor
//! 0.02, ζ ≈ 1 %, up to 12 % low: 1.1 % spacing against a 2 % half-power width).
//!
//! Method: log-spaced samples plus caller-given candidates (the natural frequencies inside
//! the interval, where a narrow peak hides), then every local maximum of the sampled
//! sequence refined by golden-section search on the bracket of its two neighbours. The best
//! value ever evaluated is returned, so the answer is never below the sampled maximum.

/// 1/φ, the golden-section ratio.
const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// Bracket width, relative to the frequency, at which golden-section search stops. Near a
/// peak the magnitude is flat to second order: a bracket of 1e-6·f reads a peak of
/// half-power width 2ζ·f to (1e-6 / 2ζ)², below 1e-6 relative even at ζ = 0.1 %.
pub const PEAK_REL_TOL: f64 = 1e-6;

/// Relative step of the probe beside an edge sample that is a local maximum: where `g`
/// falls into the interval from the edge, the edge is the maximum (a peak further inside
/// is a sampled local maximum or a candidate) and no search is run. Monotone bands — every
/// band above the modes — then cost one evaluation more than their samples.
const EDGE_PROBE: f64 = 1e-6;

/// Local maxima of the samples below this share of the largest sample are not refined. The
/// callers put every natural frequency inside the interval among the samples, so each
/// resonance is sampled within O(ζ²) of its peak, and a lower local maximum (a shoulder, a
/// second mode's flank, rounding noise in a decoupled axis) cannot overtake the largest
/// by refinement alone; searching them would only cost evaluations.
const REFINE_SHARE: f64 = 0.5;

/// The located maximum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Maximum {
    pub value: f64,
    pub at_hz: f64,
}

/// Log-spaced samples of `[lo, hi]` (edges included); one sample where `hi ≤ lo`.
pub fn log_samples(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi <= lo || lo <= 0.0 || n < 2 {
        return vec![lo.max(hi)];
    }
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// The sample frequencies of [`maximise`]: `n` log-spaced points of `[lo, hi]` merged with
/// the `candidates` inside it, sorted, without duplicates.
pub fn sample_points(lo: f64, hi: f64, n: usize, candidates: &[f64]) -> Vec<f64> {
    let mut f = log_samples(lo, hi, n);
    f.extend(candidates.iter().copied().filter(|c| *c > lo && *c < hi));
    f.sort_by(f64::total_cmp);
    f.dedup();
    f
}

/// Largest `g` over the interval sampled at `f` (sorted, from [`sample_points`]) with
/// values `v` (`None` where `g` is undefined, e.g. a singular dynamic stiffness): every
/// local maximum of the samples refined by golden section. `None` if no sample is defined.
pub fn refine_maximum(
    f: &[f64],
    v: &[Option<f64>],
    mut g: impl FnMut(f64) -> Option<f64>,
) -> Option<Maximum> {
    let mut best: Option<Maximum> = None;
    let take = |best: &mut Option<Maximum>, value: f64, at_hz: f64| {
        if best.is_none_or(|b| value > b.value) {
            *best = Some(Maximum { value, at_hz });
        }
    };
    for (i, vi) in v.iter().enumerate() {
        if let Some(x) = vi {
            take(&mut best, *x, f[i]);
        }
    }
    let top = best?.value;
    let n = f.len();
    for i in 0..n {
        let Some(vi) = v[i] else { continue };
        let left = if i > 0 { v[i - 1] } else { None };
        let right = if i + 1 < n { v[i + 1] } else { None };
        // A local maximum of the samples: no defined neighbour above it.
        if left.is_some_and(|l| l > vi) || right.is_some_and(|r| r > vi) {
            continue;
        }
        if vi < REFINE_SHARE * top {
            continue;
        }
        let a = if i > 0 { f[i - 1] } else { f[i] };
        let b = if i + 1 < n { f[i + 1] } else { f[i] };
        if b <= a {
            continue;
        }
        let edge = match (i == 0, i + 1 == n) {
            (true, false) => Some(f[i] * (1.0 + EDGE_PROBE)),
            (false, true) => Some(f[i] * (1.0 - EDGE_PROBE)),
            _ => None,
        };
        if let Some(x) = edge {
            match g(x) {
                Some(gx) if gx > vi => take(&mut best, gx, x),
                _ => continue,
            }
        }
        golden(a, b, &mut g, |value, at| take(&mut best, value, at));
    }
    best
}

/// The largest sample, unrefined (where the caller knows there is nothing to locate).
pub fn sampled_maximum(f: &[f64], v: &[Option<f64>]) -> Option<Maximum> {
    f.iter()
        .zip(v)
        .filter_map(|(f, v)| {
            v.map(|v| Maximum {
                value: v,
                at_hz: *f,
            })
        })
        .fold(None, |b: Option<Maximum>, m| match b {
            Some(b) if b.value >= m.value => Some(b),
            _ => Some(m),
        })
}

/// Largest `g` over `[lo, hi]`: [`sample_points`] then [`refine_maximum`].
pub fn maximise(
    lo: f64,
    hi: f64,
    n: usize,
    candidates: &[f64],
    mut g: impl FnMut(f64) -> Option<f64>,
) -> Option<Maximum> {
    let f = sample_points(lo, hi, n, candidates);
    let v: Vec<Option<f64>> = f.iter().map(|x| g(*x)).collect();
    refine_maximum(&f, &v, g)
}

/// Golden-section search for a maximum of `g` on `[a, b]`, reporting every evaluation to
/// `seen` (the caller keeps the best). Stops at a bracket of [`PEAK_REL_TOL`] × f, or where
/// `g` is undefined (a singular point: the samples around it stand).
fn golden(
    mut a: f64,
    mut b: f64,
    g: &mut impl FnMut(f64) -> Option<f64>,
    mut seen: impl FnMut(f64, f64),
) {
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (Some(mut gc), Some(mut gd)) = (g(c), g(d)) else {
        return;
    };
    seen(gc, c);
    seen(gd, d);
    // 60 iterations shrink any bracket by 0.618⁶⁰ ≈ 3e-13: the cap is never the stop.
    for _ in 0..60 {
        if b - a <= PEAK_REL_TOL * b {
            break;
        }
        if gc >= gd {
            b = d;
            d = c;
            gd = gc;
            c = b - INV_PHI * (b - a);
            let Some(x) = g(c) else { return };
            gc = x;
            seen(gc, c);
        } else {
            a = c;
            c = d;
            gc = gd;
            d = a + INV_PHI * (b - a);
            let Some(x) = g(d) else { return };
            gd = x;
            seen(gd, d);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |H| of an SDOF compliance peak: located to 1e-6 where 64 samples miss it by percents.
    #[test]
    fn a_narrow_peak_between_samples_is_located() {
        let (fn_, z) = (5.517, 0.002);
        let g = |f: f64| {
            let r = f / fn_;
            Some(1.0 / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2)).sqrt())
        };
        let exact_at = fn_ * (1.0 - 2.0 * z * z).sqrt();
        let exact = g(exact_at).unwrap();
        let f = log_samples(4.0, 8.0, 64);
        let sampled = f.iter().map(|x| g(*x).unwrap()).fold(0.0, f64::max);
        assert!(sampled < 0.9 * exact, "the samples alone miss the peak");
        let m = maximise(4.0, 8.0, 64, &[], g).unwrap();
        assert!(
            (m.value / exact - 1.0).abs() < 1e-6,
            "{} vs {exact}",
            m.value
        );
        assert!((m.at_hz / exact_at - 1.0).abs() < 1e-5);
    }

    #[test]
    fn a_monotone_interval_peaks_at_its_edge() {
        let m = maximise(2.0, 3.0, 5, &[], |f| Some(1.0 / f)).unwrap();
        assert_eq!(m.at_hz, 2.0);
        assert_eq!(m.value, 0.5);
    }

    #[test]
    fn undefined_everywhere_is_none() {
        assert_eq!(maximise(1.0, 2.0, 5, &[], |_| None), None);
    }
}
