//! The period map of a base-excited model: the minimal-polynomial extrapolation of its fixed
//! point ([`mpe`]) and the Floquet multipliers of a periodic orbit ([`floquet`]).

use super::{BaseExcited, Dense, TWO_PI};

/// Largest modulus of a fitted Poincaré multiplier for which an extrapolation is taken: the
/// fitted fixed point must be attracting, so a jump can never land on an unstable orbit.
const MAX_EXTRAPOLATION_MULTIPLIER: f64 = 0.995;
/// RK4 steps of the variational equation per fastest linearised natural period along the
/// orbit and per forcing period at least (as the continuation's Floquet step, VALIDATION C7).
const FLOQUET_STEPS_PER_NATURAL_PERIOD: f64 = 20.0;
const FLOQUET_MIN_STEPS_PER_PERIOD: usize = 32;
const FLOQUET_MAX_STEPS: usize = 20_000;

/// Minimal-polynomial extrapolation (Cabay & Jackson 1976; Sidi, *Vector Extrapolation
/// Methods*, ch. 1) of the period map from the k + 2 states `xs` at successive period ends:
/// with `u_i = x_{i+1} − x_i`, find `c` (c_k = 1) minimising `‖Σ c_i u_i‖` (weighted by
/// `1/scale`), then `s = Σ γ_i x_i`, `γ = c / Σ c`. Exact for a linear map with ≤ k
/// multipliers. The roots of `Σ c_i λ^i` estimate the multipliers; `None` unless all lie
/// inside [`MAX_EXTRAPOLATION_MULTIPLIER`] (an attracting fixed point) and `s` is finite.
pub(super) fn mpe<const N: usize>(xs: &[[f64; N]], scale: &[f64; N]) -> Option<[f64; N]> {
    use nalgebra::{DMatrix, DVector};
    let k = xs.len().checked_sub(2).filter(|k| *k >= 1)?;
    let u = |i: usize, r: usize| (xs[i + 1][r] - xs[i][r]) / scale[r];
    let um = DMatrix::<f64>::from_fn(N, k, |r, c| u(c, r));
    let rhs = DVector::<f64>::from_fn(N, |r, _| -u(k, r));
    let svd = crate::numerics::eigen::svd(um, true, true)?;
    let smax = svd.singular_values.iter().cloned().fold(0.0, f64::max);
    if smax.is_nan() || smax <= 0.0 {
        return None;
    }
    let c = svd.solve(&rhs, 1e-10 * smax).ok()?;
    // Multipliers: eigenvalues of the companion matrix of λ^k + c_{k−1} λ^{k−1} + … + c_0.
    let mut comp = DMatrix::<f64>::zeros(k, k);
    for i in 0..k {
        if i + 1 < k {
            comp[(i + 1, i)] = 1.0;
        }
        comp[(i, k - 1)] = -c[i];
    }
    if !c.iter().all(|x| x.is_finite()) {
        return None;
    }
    // A bounded Schur iteration: on some companion matrices it never converges (a 6-DOF sweep
    // hung there before it was bounded). No convergence means no extrapolation: the period
    // map is integrated instead.
    let radius = crate::numerics::eigen::complex_eigenvalues(comp)?
        .iter()
        .fold(0.0f64, |m, l| m.max(l.norm()));
    if radius.is_nan() || radius >= MAX_EXTRAPOLATION_MULTIPLIER {
        return None;
    }
    let sum: f64 = c.iter().sum::<f64>() + 1.0;
    let mut s = [0.0; N];
    for (i, x) in xs.iter().take(k + 1).enumerate() {
        let g = if i == k { 1.0 } else { c[i] } / sum;
        for r in 0..N {
            s[r] += g * x[r];
        }
    }
    s.iter().all(|v| v.is_finite()).then_some(s)
}

/// Largest Floquet multiplier `(|μ|, re, |im|)` of the periodic orbit given by the dense
/// output `segs` over `[t0, t0 + span]` (span = one period of the orbit): the monodromy of
/// the variational equation `δÿ = −M⁻¹K_t(y*(t)) δy − M⁻¹C δẏ` by RK4 from `Φ(0) = I`
/// (the same integrator as the continuation's, [`crate::numerics::monodromy`]), with the
/// tangent stiffness read on the integrated orbit. Steps: ≥ 32 per forcing period and ≥ 20
/// per fastest linearised natural period along the orbit (Gershgorin bound).
pub(super) fn floquet<const N: usize, S: BaseExcited<N>>(
    sys: &S,
    segs: &[Dense<N>],
    t0: f64,
    span: f64,
    periods: usize,
) -> Option<(f64, f64, f64)> {
    use crate::numerics::monodromy::{critical_multiplier, rk4_dynamic, rk4_fixed};
    let nd = sys.dofs();
    if segs.is_empty() || span <= 0.0 {
        return None;
    }
    let mut blk = vec![0.0; nd * nd];
    let minv_c = sys.minv_c();
    let rate = (0..nd)
        .map(|i| (0..nd).map(|l| minv_c[i * nd + l].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let mut w2 = 0.0f64;
    for d in segs {
        sys.tangent_minv_k(&d.at(d.t_old + d.h), &mut blk)?;
        for i in 0..nd {
            w2 = w2.max((0..nd).map(|l| blk[i * nd + l].abs()).sum::<f64>());
        }
    }
    let omega_max = w2.sqrt() + rate;
    let wanted = (FLOQUET_STEPS_PER_NATURAL_PERIOD * omega_max * span / TWO_PI).ceil();
    let lo = FLOQUET_MIN_STEPS_PER_PERIOD * periods.max(1);
    let steps = if wanted.is_finite() {
        (wanted as usize).clamp(lo, FLOQUET_MAX_STEPS.max(lo))
    } else {
        FLOQUET_MAX_STEPS.max(lo)
    };
    let h = span / steps as f64;
    let nstage = 2 * steps;
    let mut keff = vec![0.0; nstage * nd * nd];
    let mut seg = 0usize;
    for (m, out) in keff.chunks_exact_mut(nd * nd).enumerate() {
        let t = t0 + m as f64 * 0.5 * h;
        while seg + 1 < segs.len() && t > segs[seg].t_old + segs[seg].h {
            seg += 1;
        }
        sys.tangent_minv_k(&segs[seg].at(t), out)?;
    }
    let phi = match nd {
        1 => rk4_fixed::<1, 2>(&keff, minv_c, h, steps),
        6 => rk4_fixed::<6, 12>(&keff, minv_c, h, steps),
        _ => rk4_dynamic(nd, &keff, minv_c, h, steps),
    };
    critical_multiplier(&phi, 2 * nd)
}
