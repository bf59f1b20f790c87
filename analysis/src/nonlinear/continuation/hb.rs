//! Harmonic balance with alternating frequency–time (AFT) evaluation of the nonlinear forces,
//! for any number of DOFs.
//!
//! System (relative coordinates `y = q − q_b`, base `q_b = A sin(Ωt) e_j`):
//! `M ÿ + C ẏ + K y + Σ_e t_e F_e(t_eᵀ y) = Ω² A M e_j sin Ωt`.
//! Ansatz per DOF `y_i(θ) = a0 + Σ_{k=1..H} (a_k cos kθ + b_k sin kθ)`, `θ = Ωt`; Galerkin
//! projection on `1, cos kθ, sin kθ` (Krack & Gross, *Harmonic Balance for Nonlinear
//! Vibration Problems*, 2019, ch. 2–3). The nonlinear force harmonics come from `N` equally
//! spaced samples per period (AFT): sample `y_e(θ_j)`, evaluate `F_e` and `dF_e/dy`, project
//! back by the discrete Fourier sums. The Jacobian of those sums is analytic: with
//! `d_r = (1/N) Σ_j F'_e(y_j) e^{i r θ_j}` (orders `r ≤ 2H`) the product-to-sum identities give
//! every entry of `∂F̂/∂ŷ` exactly — the derivative of the *discrete* residual, so Newton
//! converges quadratically whatever the aliasing.
//!
//! Unknown vector (scaled): `u = [x̂, p]`, `x̂ = x / A` (harmonic coefficients over the base
//! amplitude, layout `x̂[i·(2H+1) + c]`, `c = 0: a0, 2k−1: a_k, 2k: b_k`) and `p = ln(f / 1 Hz)`.
//! The log-frequency parameter spaces points evenly on the log axis every plot uses.
//! Residuals are divided by `A·k_scale` so all equations are O(1).

use std::f64::consts::TAU;
use std::sync::Arc;

use crate::nonlinear::model::EndStop;
use crate::restoring::Restoring;

/// One nonlinear element: force `t F(tᵀ y)` with `t` its direction in DOF space.
#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub t: Vec<f64>,
    pub law: Arc<dyn Restoring>,
    pub stroke_limit_m: f64,
    pub end_stop: Option<EndStop>,
}

impl Element {
    /// Force and tangent stiffness including the end stop; `None` outside the law's domain
    /// (|y| ≥ L for an NSM) or if the law returns something non-finite.
    #[inline]
    pub(crate) fn force_stiffness(&self, y_m: f64) -> Option<(f64, f64)> {
        if y_m.abs() >= self.law.domain_limit_m() {
            return None;
        }
        let f = self.law.force_n(y_m)?;
        let k = self.law.stiffness_n_per_m(y_m)?;
        let (fc, kc) = self
            .end_stop
            .map_or((0.0, 0.0), |s| smooth_end_stop(&s, y_m));
        let (f, k) = (f + fc, k + kc);
        (f.is_finite() && k.is_finite()).then_some((f, k))
    }
}

impl Element {
    /// Tangent stiffness only (monodromy), with the same domain rule as `force_stiffness`.
    #[inline]
    pub(crate) fn stiffness(&self, y_m: f64) -> Option<f64> {
        if y_m.abs() >= self.law.domain_limit_m() {
            return None;
        }
        let k = self.law.stiffness_n_per_m(y_m)?
            + self.end_stop.map_or(0.0, |s| smooth_end_stop(&s, y_m).1);
        k.is_finite().then_some(k)
    }
}

/// `cos(kθ_m)`, `sin(kθ_m)` for `k = 1..=H` on an `nf`-point grid, row-major `[(k−1)·nf + m]`.
fn synthesis_tables(harmonics: usize, nf: usize) -> (Vec<f64>, Vec<f64>) {
    let mut c = vec![0.0; harmonics * nf];
    let mut s = vec![0.0; harmonics * nf];
    for k in 1..=harmonics {
        for m in 0..nf {
            let ang = TAU * ((k * m) % nf) as f64 / nf as f64;
            c[(k - 1) * nf + m] = ang.cos();
            s[(k - 1) * nf + m] = ang.sin();
        }
    }
    (c, s)
}

/// Relative width of the end-stop regularisation, `ε = END_STOP_SMOOTHING · gap`.
pub(crate) const END_STOP_SMOOTHING: f64 = 0.01;

/// The end-stop contact spring of [`EndStop::force_and_stiffness`] with its corner rounded:
/// `F = k_c [r(y − g) − r(−y − g)]`, `r(d) = (d + √(d² + ε²)) / 2`, `ε = 1 % of the gap`.
/// Why: the exact law has a stiffness jump at |y| = g, so the AFT residual gets a kink every
/// time a sample crosses the gap, the discrete branch turns a corner there and Newton fails
/// at any step size (measured: tangent turns of 60° at steps of 1e-4). The rounded law is
/// C∞; it differs from the exact one by at most `k_c ε / 2 = k_c · 0.005 g` (at |y| = g)
/// and the difference vanishes away from the corner.
#[inline]
pub(crate) fn smooth_end_stop(stop: &EndStop, y_m: f64) -> (f64, f64) {
    let eps = END_STOP_SMOOTHING * stop.gap_m;
    let r = |d: f64| 0.5 * (d + (d * d + eps * eps).sqrt());
    let dr = |d: f64| 0.5 * (1.0 + d / (d * d + eps * eps).sqrt());
    let (dp, dm) = (y_m - stop.gap_m, -y_m - stop.gap_m);
    let kc = stop.contact_stiffness_n_per_m;
    (kc * (r(dp) - r(dm)), kc * (dr(dp) + dr(dm)))
}

/// The harmonic-balance residual of one forced system at a fixed base amplitude.
#[derive(Debug, Clone)]
pub(crate) struct HbSystem {
    pub ndof: usize,
    pub harmonics: usize,
    /// Coefficients per DOF, `2H + 1`.
    pub ncoef: usize,
    /// AFT samples per period.
    pub nsamp: usize,
    /// Row-major `ndof×ndof`.
    pub mass: Vec<f64>,
    pub damping: Vec<f64>,
    pub stiffness: Vec<f64>,
    /// `A M e_j` [N·s²]: the sin-1 forcing is `Ω²` times this.
    pub forcing: Vec<f64>,
    pub base_dof: usize,
    pub base_amplitude_m: f64,
    pub elements: Vec<Element>,
    /// `A·k_scale` [N]: divides every residual.
    pub residual_scale_n: f64,
    /// `cos(r θ_j)`, `sin(r θ_j)` for orders `r ≤ 2H`, row-major `[r·N + j]` (rows up to H
    /// synthesise, all rows project the tangent stiffness). Contiguous rows keep the AFT
    /// loops free of index arithmetic so they vectorise.
    cos_tab: Vec<f64>,
    sin_tab: Vec<f64>,
    /// Synthesis tables `cos(kθ_m)`, `sin(kθ_m)`, `k = 1..=H`, on the `peak_nf`-point grid.
    peak_nf: usize,
    peak_cos: Vec<f64>,
    peak_sin: Vec<f64>,
}

/// Buffers reused by every residual evaluation (no allocation in the Newton loop).
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub r: Vec<f64>,
    /// `∂R̂/∂x̂`, row-major `nx×nx`.
    pub jac: Vec<f64>,
    /// `∂R̂/∂p`.
    pub jp: Vec<f64>,
    ce: Vec<f64>,
    ys: Vec<f64>,
    fs: Vec<f64>,
    ks: Vec<f64>,
    dc: Vec<f64>,
    ds: Vec<f64>,
    je: Vec<f64>,
}

/// Frequency [rad/s] of the log-frequency parameter `p = ln(f / 1 Hz)`.
#[inline]
pub(crate) fn omega_of(p: f64) -> f64 {
    TAU * p.exp()
}

impl HbSystem {
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        ndof: usize,
        harmonics: usize,
        nsamp: usize,
        mass: Vec<f64>,
        damping: Vec<f64>,
        stiffness: Vec<f64>,
        base_dof: usize,
        base_amplitude_m: f64,
        elements: Vec<Element>,
        peak_nf: usize,
    ) -> Self {
        let forcing = (0..ndof)
            .map(|i| base_amplitude_m * mass[i * ndof + base_dof])
            .collect();
        // Stiffness scale: the largest diagonal of K + Σ t tᵀ k_e(0), or the 1 Hz mass
        // stiffness if the linearised system is soft or unstable. Only scales the equations.
        let mut k_diag = (0..ndof)
            .map(|i| stiffness[i * ndof + i])
            .collect::<Vec<_>>();
        for e in &elements {
            let k0 = e.force_stiffness(0.0).map_or(0.0, |(_, k)| k);
            for (i, kd) in k_diag.iter_mut().enumerate() {
                *kd += e.t[i] * e.t[i] * k0;
            }
        }
        let m_scale = (0..ndof).fold(0.0_f64, |m, i| m.max(mass[i * ndof + i].abs())) * TAU * TAU;
        let k_scale = k_diag
            .iter()
            .fold(m_scale, |m, &k| m.max(k.abs()))
            .max(1e-300);
        let orders = 2 * harmonics + 1;
        let mut cos_tab = vec![0.0; orders * nsamp];
        let mut sin_tab = vec![0.0; orders * nsamp];
        for r in 0..orders {
            for j in 0..nsamp {
                // Reduce r·j mod N first so every entry is an exact table angle.
                let ang = TAU * ((r * j) % nsamp) as f64 / nsamp as f64;
                cos_tab[r * nsamp + j] = ang.cos();
                sin_tab[r * nsamp + j] = ang.sin();
            }
        }
        let (peak_cos, peak_sin) = synthesis_tables(harmonics, peak_nf);
        Self {
            ndof,
            harmonics,
            ncoef: 2 * harmonics + 1,
            nsamp,
            mass,
            damping,
            stiffness,
            forcing,
            base_dof,
            base_amplitude_m,
            elements,
            residual_scale_n: base_amplitude_m * k_scale,
            cos_tab,
            sin_tab,
            peak_nf,
            peak_cos,
            peak_sin,
        }
    }

    /// Number of harmonic unknowns (without the frequency).
    pub(crate) fn nx(&self) -> usize {
        self.ndof * self.ncoef
    }

    pub(crate) fn workspace(&self) -> Workspace {
        let nx = self.nx();
        Workspace {
            r: vec![0.0; nx],
            jac: vec![0.0; nx * nx],
            jp: vec![0.0; nx],
            ce: vec![0.0; self.ncoef],
            ys: vec![0.0; self.nsamp],
            fs: vec![0.0; self.nsamp],
            ks: vec![0.0; self.nsamp],
            dc: vec![0.0; 2 * self.harmonics + 1],
            ds: vec![0.0; 2 * self.harmonics + 1],
            je: vec![0.0; self.ncoef * self.ncoef],
        }
    }

    /// Coefficients [m] of element `e`'s deflection `tᵀ y` from the scaled unknowns.
    fn element_coefficients(&self, e: &Element, u: &[f64], ce: &mut [f64]) {
        let a = self.base_amplitude_m;
        ce.fill(0.0);
        for (l, &tl) in e.t.iter().enumerate() {
            if tl != 0.0 {
                let xl = &u[l * self.ncoef..(l + 1) * self.ncoef];
                for (c, &x) in ce.iter_mut().zip(xl) {
                    *c += tl * a * x;
                }
            }
        }
    }

    /// Values at the N AFT samples of a coefficient vector, into `ys`.
    #[inline]
    fn samples(&self, ce: &[f64], ys: &mut [f64]) {
        let n = self.nsamp;
        ys.fill(ce[0]);
        for k in 1..=self.harmonics {
            let (a, b) = (ce[2 * k - 1], ce[2 * k]);
            let crow = &self.cos_tab[k * n..(k + 1) * n];
            let srow = &self.sin_tab[k * n..(k + 1) * n];
            for ((y, &c), &s) in ys.iter_mut().zip(crow).zip(srow) {
                *y += a * c + b * s;
            }
        }
    }

    /// True when every AFT sample of every element lies inside its law's domain — the cheap
    /// check of the Newton step cut-back.
    pub(crate) fn in_domain(&self, u: &[f64], ws: &mut Workspace) -> bool {
        for e in &self.elements {
            self.element_coefficients(e, u, &mut ws.ce);
            self.samples(&ws.ce, &mut ws.ys);
            let lim = e.law.domain_limit_m();
            if !ws.ys.iter().all(|y| y.abs() < lim) {
                return false;
            }
        }
        true
    }

    /// Largest |tangent stiffness| of every element over the N AFT samples (for the
    /// monodromy step count); `None` outside the domain.
    pub(crate) fn element_max_stiffness(&self, u: &[f64], ws: &mut Workspace) -> Option<Vec<f64>> {
        let mut out = Vec::with_capacity(self.elements.len());
        for e in &self.elements {
            self.element_coefficients(e, u, &mut ws.ce);
            self.samples(&ws.ce, &mut ws.ys);
            let mut m = 0.0_f64;
            for &y in &ws.ys {
                m = m.max(e.stiffness(y)?.abs());
            }
            out.push(m);
        }
        Some(out)
    }

    /// Residual `R̂(u)` into `ws.r`, and with `jac` also `∂R̂/∂x̂` (`ws.jac`) and `∂R̂/∂p`
    /// (`ws.jp`). `false` when a sample leaves the domain or anything is non-finite.
    ///
    /// Long on purpose: the alternating-frequency-time loop (coefficients → samples →
    /// forces and tangents → coefficients) fills the residual and both Jacobians in one sweep
    /// over the time samples, on one workspace, allocating nothing.
    pub(crate) fn eval(&self, u: &[f64], ws: &mut Workspace, jac: bool) -> bool {
        let nd = self.ndof;
        let nc = self.ncoef;
        let nx = self.nx();
        let hmax = self.harmonics;
        let a = self.base_amplitude_m;
        let omega = omega_of(u[nx]);
        ws.r.fill(0.0);
        if jac {
            ws.jac.fill(0.0);
            ws.jp.fill(0.0);
        }
        // Linear part, harmonic by harmonic: dynamic stiffness K − k²Ω²M on (a_k, b_k),
        // damping kΩC coupling cos and sin (ẏ of a cos kθ is −kΩ a sin kθ).
        for i in 0..nd {
            for l in 0..nd {
                let m = self.mass[i * nd + l];
                let c = self.damping[i * nd + l];
                let k = self.stiffness[i * nd + l];
                if m == 0.0 && c == 0.0 && k == 0.0 {
                    continue;
                }
                let (i0, l0) = (i * nc, l * nc);
                ws.r[i0] += k * a * u[l0];
                if jac {
                    ws.jac[i0 * nx + l0] += k;
                }
                for h in 1..=hmax {
                    let hf = h as f64;
                    let hw = hf * omega;
                    let kd = k - hw * hw * m;
                    let (ic, is, lc, ls) = (i0 + 2 * h - 1, i0 + 2 * h, l0 + 2 * h - 1, l0 + 2 * h);
                    let (al, bl) = (a * u[lc], a * u[ls]);
                    ws.r[ic] += kd * al + hw * c * bl;
                    ws.r[is] += kd * bl - hw * c * al;
                    if jac {
                        ws.jac[ic * nx + lc] += kd;
                        ws.jac[ic * nx + ls] += hw * c;
                        ws.jac[is * nx + ls] += kd;
                        ws.jac[is * nx + lc] -= hw * c;
                        ws.jp[ic] += -2.0 * hf * hf * omega * m * al + hf * c * bl;
                        ws.jp[is] += -2.0 * hf * hf * omega * m * bl - hf * c * al;
                    }
                }
            }
            // Base forcing Ω² A M e_j on sin θ.
            ws.r[i * nc + 2] -= omega * omega * self.forcing[i];
            if jac {
                ws.jp[i * nc + 2] -= 2.0 * omega * self.forcing[i];
            }
        }
        // Nonlinear elements by AFT.
        let n = self.nsamp;
        let inv_n = 1.0 / n as f64;
        for e in &self.elements {
            self.element_coefficients(e, u, &mut ws.ce);
            self.samples(&ws.ce, &mut ws.ys);
            for j in 0..n {
                match e.force_stiffness(ws.ys[j]) {
                    Some((f, k)) => {
                        ws.fs[j] = f;
                        ws.ks[j] = k;
                    }
                    None => return false,
                }
            }
            // Force harmonics (discrete Fourier sums).
            let g0 = ws.fs.iter().sum::<f64>() * inv_n;
            for (i, &ti) in e.t.iter().enumerate() {
                if ti != 0.0 {
                    ws.r[i * nc] += ti * g0;
                }
            }
            for h in 1..=hmax {
                let crow = &self.cos_tab[h * n..(h + 1) * n];
                let srow = &self.sin_tab[h * n..(h + 1) * n];
                let (mut sc, mut ss) = (0.0, 0.0);
                for ((&f, &c), &s) in ws.fs.iter().zip(crow).zip(srow) {
                    sc += f * c;
                    ss += f * s;
                }
                let (gc, gs) = (2.0 * inv_n * sc, 2.0 * inv_n * ss);
                for (i, &ti) in e.t.iter().enumerate() {
                    if ti != 0.0 {
                        ws.r[i * nc + 2 * h - 1] += ti * gc;
                        ws.r[i * nc + 2 * h] += ti * gs;
                    }
                }
            }
            if !jac {
                continue;
            }
            // Harmonics of the tangent stiffness up to order 2H.
            for r in 0..=2 * hmax {
                let crow = &self.cos_tab[r * n..(r + 1) * n];
                let srow = &self.sin_tab[r * n..(r + 1) * n];
                let (mut sc, mut ss) = (0.0, 0.0);
                for ((&k, &c), &s) in ws.ks.iter().zip(crow).zip(srow) {
                    sc += k * c;
                    ss += k * s;
                }
                ws.dc[r] = sc * inv_n;
                ws.ds[r] = ss * inv_n;
            }
            self.tangent_block(ws);
            for (i, &ti) in e.t.iter().enumerate() {
                if ti == 0.0 {
                    continue;
                }
                for (l, &tl) in e.t.iter().enumerate() {
                    if tl == 0.0 {
                        continue;
                    }
                    let w = ti * tl;
                    for kc in 0..nc {
                        let row = (i * nc + kc) * nx + l * nc;
                        let src = &ws.je[kc * nc..(kc + 1) * nc];
                        for (dst, &v) in ws.jac[row..row + nc].iter_mut().zip(src) {
                            *dst += w * v;
                        }
                    }
                }
            }
        }
        let s = 1.0 / self.residual_scale_n;
        for v in ws.r.iter_mut() {
            *v *= s;
        }
        if jac {
            let sx = a * s;
            for v in ws.jac.iter_mut() {
                *v *= sx;
            }
            for v in ws.jp.iter_mut() {
                *v *= omega * s;
            }
            if !ws.jac.iter().chain(&ws.jp).all(|v| v.is_finite()) {
                return false;
            }
        }
        ws.r.iter().all(|v| v.is_finite())
    }

    /// `∂F̂/∂ŷ` of one element from the stiffness harmonics `dc`, `ds` (product-to-sum).
    fn tangent_block(&self, ws: &mut Workspace) {
        let nc = self.ncoef;
        let hmax = self.harmonics;
        let (dc, ds, je) = (&ws.dc, &ws.ds, &mut ws.je);
        je[0] = dc[0];
        for m in 1..=hmax {
            je[2 * m - 1] = dc[m];
            je[2 * m] = ds[m];
            je[(2 * m - 1) * nc] = 2.0 * dc[m];
            je[(2 * m) * nc] = 2.0 * ds[m];
        }
        for k in 1..=hmax {
            let (rc, rs) = ((2 * k - 1) * nc, (2 * k) * nc);
            for m in 1..=hmax {
                let d = k.abs_diff(m);
                let sgn_km = match k.cmp(&m) {
                    std::cmp::Ordering::Greater => 1.0,
                    std::cmp::Ordering::Less => -1.0,
                    std::cmp::Ordering::Equal => 0.0,
                };
                let (cc, cs) = (2 * m - 1, 2 * m);
                je[rc + cc] = dc[d] + dc[k + m];
                je[rc + cs] = ds[k + m] - sgn_km * ds[d];
                je[rs + cc] = ds[k + m] + sgn_km * ds[d];
                je[rs + cs] = dc[d] - dc[k + m];
            }
        }
    }

    /// Values at `θ_m = 2π m / nf` of a coefficient vector [same unit]: from the tables on the
    /// peak grid, otherwise by a rotation recurrence for `cos kθ, sin kθ` (error ~1e-15·64).
    pub(crate) fn synthesize(&self, coef: &[f64], nf: usize, out: &mut Vec<f64>) {
        out.clear();
        if nf == self.peak_nf {
            out.resize(nf, coef[0]);
            for k in 1..=self.harmonics {
                let (a, b) = (coef[2 * k - 1], coef[2 * k]);
                let crow = &self.peak_cos[(k - 1) * nf..k * nf];
                let srow = &self.peak_sin[(k - 1) * nf..k * nf];
                for ((y, &c), &s) in out.iter_mut().zip(crow).zip(srow) {
                    *y += a * c + b * s;
                }
            }
            return;
        }
        let (c1, s1) = ((TAU / nf as f64).cos(), (TAU / nf as f64).sin());
        let (mut c, mut s) = (1.0_f64, 0.0_f64);
        for m in 0..nf {
            // Advance the fundamental by one sample; re-seed exactly every 64 samples so the
            // recurrence error cannot accumulate.
            if m % 64 == 0 {
                let theta = TAU * m as f64 / nf as f64;
                (c, s) = (theta.cos(), theta.sin());
            } else {
                (c, s) = (c * c1 - s * s1, s * c1 + c * s1);
            }
            let mut y = coef[0];
            let (mut ck, mut sk) = (1.0, 0.0);
            for k in 1..=self.harmonics {
                let nck = ck * c - sk * s;
                sk = sk * c + ck * s;
                ck = nck;
                y += coef[2 * k - 1] * ck + coef[2 * k] * sk;
            }
            out.push(y);
        }
    }

    /// Physical coefficients [m] of DOF `i`'s relative motion.
    pub(crate) fn dof_coefficients(&self, u: &[f64], i: usize) -> Vec<f64> {
        u[i * self.ncoef..(i + 1) * self.ncoef]
            .iter()
            .map(|x| x * self.base_amplitude_m)
            .collect()
    }

    /// Peak |deflection| [m] of every element over `nf` samples of the period.
    pub(crate) fn element_peaks(&self, u: &[f64], nf: usize) -> Vec<f64> {
        let mut ce = vec![0.0; self.ncoef];
        let mut buf = Vec::with_capacity(nf);
        self.elements
            .iter()
            .map(|e| {
                self.element_coefficients(e, u, &mut ce);
                self.synthesize(&ce, nf, &mut buf);
                buf.iter().fold(0.0_f64, |m, y| m.max(y.abs()))
            })
            .collect()
    }

    /// Element coefficient vectors [m], one per element.
    pub(crate) fn all_element_coefficients(&self, u: &[f64]) -> Vec<Vec<f64>> {
        self.elements
            .iter()
            .map(|e| {
                let mut ce = vec![0.0; self.ncoef];
                self.element_coefficients(e, u, &mut ce);
                ce
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nonlinear::model::DuffingSpring;

    fn duffing_system(h: usize, n: usize) -> HbSystem {
        let law = Arc::new(DuffingSpring {
            linear_stiffness_n_per_m: 4.0e4,
            cubic_stiffness_n_per_m3: 3.0e8,
        });
        HbSystem::new(
            1,
            h,
            n,
            vec![1000.0],
            vec![400.0],
            vec![0.0],
            0,
            0.01,
            vec![Element {
                t: vec![1.0],
                law,
                stroke_limit_m: f64::INFINITY,
                end_stop: None,
            }],
            256,
        )
    }

    /// The analytic AFT Jacobian equals a central finite difference of the residual.
    #[test]
    fn aft_jacobian_matches_finite_differences() {
        for sys in [duffing_system(3, 16), duffing_system(5, 32)] {
            let nx = sys.nx();
            let mut u: Vec<f64> = (0..nx).map(|i| 0.3 * ((i as f64) * 1.7).sin()).collect();
            u.push(0.4_f64.ln());
            let mut ws = sys.workspace();
            assert!(sys.eval(&u, &mut ws, true));
            let (jac, jp) = (ws.jac.clone(), ws.jp.clone());
            let mut worst = 0.0_f64;
            for col in 0..=nx {
                let hstep = 1e-6;
                let mut up = u.clone();
                up[col] += hstep;
                let mut um = u.clone();
                um[col] -= hstep;
                assert!(sys.eval(&up, &mut ws, false));
                let rp = ws.r.clone();
                assert!(sys.eval(&um, &mut ws, false));
                for row in 0..nx {
                    let fd = (rp[row] - ws.r[row]) / (2.0 * hstep);
                    let an = if col < nx {
                        jac[row * nx + col]
                    } else {
                        jp[row]
                    };
                    worst = worst.max((fd - an).abs() / (1.0 + an.abs()));
                }
            }
            assert!(worst < 1e-6, "worst relative Jacobian error {worst}");
        }
    }

    #[test]
    fn synthesis_reproduces_a_trigonometric_polynomial() {
        let sys = duffing_system(3, 16);
        let coef = [0.1, 0.5, -0.2, 0.0, 0.3, 0.05, -0.07];
        let mut out = Vec::new();
        sys.synthesize(&coef, 200, &mut out);
        for (m, y) in out.iter().enumerate() {
            let th = TAU * m as f64 / 200.0;
            let exact = 0.1 + 0.5 * th.cos() - 0.2 * th.sin()
                + 0.3 * (2.0 * th).sin()
                + 0.05 * (3.0 * th).cos()
                - 0.07 * (3.0 * th).sin();
            assert!((y - exact).abs() < 1e-13);
        }
    }
}
