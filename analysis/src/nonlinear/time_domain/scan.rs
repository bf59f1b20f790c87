//! Extrema on the dense output: the largest |s| of every signal over a step (zeros of its rate
//! by the Illinois method), the stroke cut-off located in time, and the change of the sampled
//! waveform from one period to another.

use super::{BaseExcited, Dense};

/// Root of `r` in `[ta, tb]` (`r(ta)`, `r(tb)` of opposite signs) by the Illinois variant of
/// regula falsi. An extremum's value is flat in time (its error is ½ s'' δt²), and the rate
/// is nearly linear over one step, so 4 iterations (root to ~1e-6 of the step, value to
/// ~1e-12 relative) are all the value needs.
fn illinois(r: impl Fn(f64) -> f64, mut ta: f64, mut ra: f64, mut tb: f64, mut rb: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..4 {
        let t = (ta * rb - tb * ra) / (rb - ra);
        if !t.is_finite() {
            break;
        }
        let rt = r(t);
        if rt == 0.0 {
            return t;
        }
        if (rt > 0.0) == (ra > 0.0) {
            ta = t;
            ra = rt;
            if side == -1 {
                rb *= 0.5;
            }
            side = -1;
        } else {
            tb = t;
            rb = rt;
            if side == 1 {
                ra *= 0.5;
            }
            side = 1;
        }
    }
    let t = (ta * rb - tb * ra) / (rb - ra);
    if t.is_finite() {
        t
    } else {
        0.5 * (ta + tb)
    }
}

/// The largest |s| of every signal over one accepted step, located on the dense output: the
/// step end, and every zero of the signal's rate inside the step (an extremum of s). Also
/// the earliest time inside the step at which an element's |stroke| reaches its cut-off.
#[allow(clippy::too_many_arguments)]
pub(super) fn scan_step<const N: usize, S: BaseExcited<N>>(
    sys: &S,
    dense: &Dense<N>,
    x_start: &[f64; N],
    t_end: f64,
    x_end: &[f64; N],
    a: f64,
    w: f64,
    with_stroke_limit: bool,
    maxima: &mut [f64],
) -> Option<(usize, f64, f64)> {
    let dofs = sys.dofs();
    let t_start = dense.t_old;
    let first_el = dofs;
    let n_el = sys.elements();
    let mut event: Option<(usize, f64, f64)> = None;
    // The base's displacement and velocity at a time (one sin/cos per time, not per signal).
    let base = |t: f64| {
        let (s, c) = (w * t).sin_cos();
        (a * s, a * w * c)
    };
    let vb0 = base(t_start).1;
    let (zb1, vb1) = base(t_end);
    for (j, sig) in sys.signals().iter().enumerate() {
        let v_end = sig.value(x_end, dofs, zb1).abs();
        let (r0, r1) = (sig.rate(x_start, dofs, vb0), sig.rate(x_end, dofs, vb1));
        let mut step_max = (v_end, t_end);
        if (r0 > 0.0) != (r1 > 0.0) && r0 != 0.0 && r1 != 0.0 {
            let rate = |t: f64| sig.rate(&dense.at(t), dofs, base(t).1);
            let tr = illinois(rate, t_start, r0, t_end, r1);
            let v = sig.value(&dense.at(tr), dofs, base(tr).0).abs();
            if v > step_max.0 {
                step_max = (v, tr);
            }
        }
        if step_max.0 > maxima[j] {
            maxima[j] = step_max.0;
        }
        if with_stroke_limit && j >= first_el && j < first_el + n_el {
            let e = j - first_el;
            let cut = sys.stroke_cutoff_m(e);
            if step_max.0 >= cut {
                // Locate the crossing |s| = cut between the step start (inside: the previous
                // step passed) and the extremum (bisection, 40 halvings of the step).
                let g = |t: f64| sig.value(&dense.at(t), dofs, base(t).0).abs() - cut;
                let (mut lo, mut hi) = (t_start, step_max.1);
                if g(lo) >= 0.0 {
                    hi = lo;
                }
                for _ in 0..40 {
                    if hi - lo <= 1e-14 * hi.abs().max(1.0) {
                        break;
                    }
                    let mid = 0.5 * (lo + hi);
                    if g(mid) >= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                let v = sig.value(&dense.at(hi), dofs, base(hi).0).abs();
                if event.is_none_or(|(_, t, _)| hi < t) {
                    event = Some((e, hi, v));
                }
            }
        }
    }
    event
}

/// Largest change of the displacement waveform between two sampled periods.
pub(super) fn wave_diff<const N: usize>(p: &[[f64; N]], q: &[[f64; N]], dofs: usize) -> f64 {
    let mut d = 0.0f64;
    for (a, b) in p.iter().zip(q) {
        for i in 0..dofs {
            d = d.max((a[i] - b[i]).abs());
        }
    }
    d
}
