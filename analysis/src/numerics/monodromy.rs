//! Monodromy matrix of a linear periodic second-order system `ÿ = −K_eff(t) y − M⁻¹C ẏ`
//! by classical RK4 from `Φ(0) = I` (the variational equation of a periodic orbit; Floquet
//! theory, Nayfeh & Balachandran, *Applied Nonlinear Dynamics*, 1995, §3.4 / §7.1). Shared by
//! the continuation's stability (along the harmonic-balance orbit) and the time domain's
//! (along the integrated orbit).

use nalgebra::{DMatrix, SMatrix};

/// Classical RK4 for `Ẏ = V`, `V̇ = −K_eff(t) Y − M⁻¹C V` from `Φ(0) = I`, with
/// stack-allocated fixed-size matrices (`NS = 2·ND`). Stage `m` of `K_eff` is at
/// `t = m h / 2`. Returns `Φ(T)` row-major.
pub fn rk4_fixed<const ND: usize, const NS: usize>(
    keff: &[f64],
    minv_c: &[f64],
    h: f64,
    steps: usize,
) -> Vec<f64> {
    let kmat =
        |m: usize| SMatrix::<f64, ND, ND>::from_row_slice(&keff[m * ND * ND..(m + 1) * ND * ND]);
    let mc = SMatrix::<f64, ND, ND>::from_row_slice(minv_c);
    let mut y = SMatrix::<f64, ND, NS>::zeros();
    let mut v = SMatrix::<f64, ND, NS>::zeros();
    for i in 0..ND {
        y[(i, i)] = 1.0;
        v[(i, ND + i)] = 1.0;
    }
    let nstage = 2 * steps;
    let f = |k: &SMatrix<f64, ND, ND>, y: &SMatrix<f64, ND, NS>, v: &SMatrix<f64, ND, NS>| {
        -(k * y + mc * v)
    };
    for s in 0..steps {
        let (k0, k1, k2) = (kmat(2 * s), kmat(2 * s + 1), kmat((2 * s + 2) % nstage));
        let (y1, v1) = (v, f(&k0, &y, &v));
        let (ya, va) = (y + y1 * (0.5 * h), v + v1 * (0.5 * h));
        let (y2, v2) = (va, f(&k1, &ya, &va));
        let (yb, vb) = (y + y2 * (0.5 * h), v + v2 * (0.5 * h));
        let (y3, v3) = (vb, f(&k1, &yb, &vb));
        let (yc, vc) = (y + y3 * h, v + v3 * h);
        let (y4, v4) = (vc, f(&k2, &yc, &vc));
        y += (y1 + (y2 + y3) * 2.0 + y4) * (h / 6.0);
        v += (v1 + (v2 + v3) * 2.0 + v4) * (h / 6.0);
    }
    let mut out = vec![0.0; NS * NS];
    for c in 0..NS {
        for i in 0..ND {
            out[i * NS + c] = y[(i, c)];
            out[(ND + i) * NS + c] = v[(i, c)];
        }
    }
    out
}

/// [`rk4_fixed`] for any DOF count, on heap matrices.
pub fn rk4_dynamic(nd: usize, keff: &[f64], minv_c: &[f64], h: f64, steps: usize) -> Vec<f64> {
    let ns = 2 * nd;
    let kmat = |m: usize| DMatrix::from_row_slice(nd, nd, &keff[m * nd * nd..(m + 1) * nd * nd]);
    let mc = DMatrix::from_row_slice(nd, nd, minv_c);
    let mut y = DMatrix::<f64>::zeros(nd, ns);
    let mut v = DMatrix::<f64>::zeros(nd, ns);
    for i in 0..nd {
        y[(i, i)] = 1.0;
        v[(i, nd + i)] = 1.0;
    }
    let nstage = 2 * steps;
    let f = |k: &DMatrix<f64>, y: &DMatrix<f64>, v: &DMatrix<f64>| -(k * y + &mc * v);
    for s in 0..steps {
        let (k0, k1, k2) = (kmat(2 * s), kmat(2 * s + 1), kmat((2 * s + 2) % nstage));
        let (y1, v1) = (v.clone(), f(&k0, &y, &v));
        let (ya, va) = (&y + &y1 * (0.5 * h), &v + &v1 * (0.5 * h));
        let (y2, v2) = (va.clone(), f(&k1, &ya, &va));
        let (yb, vb) = (&y + &y2 * (0.5 * h), &v + &v2 * (0.5 * h));
        let (y3, v3) = (vb.clone(), f(&k1, &yb, &vb));
        let (yc, vc) = (&y + &y3 * h, &v + &v3 * h);
        let (y4, v4) = (vc.clone(), f(&k2, &yc, &vc));
        y += (y1 + (y2 + y3) * 2.0 + y4) * (h / 6.0);
        v += (v1 + (v2 + v3) * 2.0 + v4) * (h / 6.0);
    }
    let mut out = vec![0.0; ns * ns];
    for c in 0..ns {
        for i in 0..nd {
            out[i * ns + c] = y[(i, c)];
            out[(nd + i) * ns + c] = v[(i, c)];
        }
    }
    out
}

/// The Floquet multiplier of largest modulus of a monodromy matrix (row-major `ns×ns`) as
/// `(|μ|, re, |im|)`; `None` when an entry or an eigenvalue is not finite, or the eigen-solver
/// does not converge within its cap.
pub fn critical_multiplier(phi: &[f64], ns: usize) -> Option<(f64, f64, f64)> {
    if phi.len() != ns * ns || !phi.iter().all(|v| v.is_finite()) {
        return None;
    }
    let (re, im) = if ns == 2 {
        let tr = phi[0] + phi[3];
        let det = phi[0] * phi[3] - phi[1] * phi[2];
        let disc = 0.25 * tr * tr - det;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            let (a, b) = (0.5 * tr + sq, 0.5 * tr - sq);
            (if a.abs() >= b.abs() { a } else { b }, 0.0)
        } else {
            (0.5 * tr, (-disc).sqrt())
        }
    } else {
        let m = DMatrix::from_row_slice(ns, ns, phi);
        let z = super::eigen::complex_eigenvalues(m)?.iter().copied().fold(
            nalgebra::Complex::new(0.0, 0.0),
            |acc, z| if z.norm() > acc.norm() { z } else { acc },
        );
        (z.re, z.im.abs())
    };
    (re.is_finite() && im.is_finite()).then_some((re.hypot(im), re, im))
}
