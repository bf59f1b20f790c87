//! H and G by modal superposition of the state-space form: where the model is a
//! frequency-independent viscous one (real constant `K`, viscous `C`, no hysteretic loss
//! factor, no `k′(f)`/`η(f)` table), the first-order system is diagonalised once and each
//! frequency costs a sum over its six pole pairs instead of a 6×6 complex elimination.
//!
//! In mass-normalised modal coordinates (`x = Φ q`, `D = ΦᵀCΦ`, thesis eq. 51–53) the state
//! matrix `A = [[0, I], [−Ω², −D]]` has the eigenvalues of `(λ² I + λ D + Ω²) x = 0`, and
//! because `D` and `Ω²` are symmetric its left eigenvectors are the transposed right ones: the
//! diagonalised first-order system gives `(s²I + sD + Ω²)⁻¹ = Σₖ xₖxₖᵀ / ((s − λₖ) nₖ)`,
//! `nₖ = xₖᵀ(2λₖI + D)xₖ`, over its twelve eigenvalues. The eigenpairs are the ones the modal
//! damping finds by Newton per mode (`modal::damping::newton_modes`), so
//! - `G(s) = Σₖ Rₖ / (s − λₖ)`, `Rₖ = (Φxₖ)(Φxₖ)ᵀ / nₖ`;
//! - `H(s) = G(s)(K + sC) = Σₖ Rₖ(K + λₖC) / (s − λₖ)` (exactly: `Σₖ Rₖ = 0`, the `1/s` term
//!   of `G ~ M⁻¹/s²`), so there is no cancellation against the identity at high frequency.
//!
//! `A` is real, so its poles come in conjugate pairs with conjugate residues; a pair sums to
//! `(−Q + iΩP) / ((|λ|² − Ω²) − 2iΩ Re λ)` with the real matrices `P = 2 Re R`,
//! `Q = 2 Re(R λ̄)`: four real multiply-adds per entry and pair at each frequency, in
//! contiguous planes the compiler vectorises.
//!
//! Used only where it is as accurate as the direct solve: every mode underdamped and damped
//! (six pairs, `Re λ < 0`, Newton settling on six distinct eigenvalues), and H and G at the six
//! resonances and two decades beyond both ends within 1e-11 of the direct solve.

use nalgebra::Complex;

use super::{solve_g_h, CMat6};
use crate::dof::Mat6;

/// `(i, j)` of the upper triangle of a 6×6, row by row.
const UPPER: [(usize, usize); 21] = {
    let mut out = [(0, 0); 21];
    let (mut i, mut u) = (0, 0);
    while i < 6 {
        let mut j = i;
        while j < 6 {
            out[u] = (i, j);
            u += 1;
            j += 1;
        }
        i += 1;
    }
    out
};

/// Largest normwise difference from the direct solve at the check frequencies.
const CHECK_TOLERANCE: f64 = 1e-11;

/// The pole–residue form of H and G, one set of pair coefficients per conjugate pole pair.
#[derive(Debug, Clone)]
pub struct Superposition {
    /// `|λ|²` of each pair.
    abs2: [f64; 6],
    /// `2 Re λ` of each pair.
    two_re: [f64; 6],
    /// `P` and `Q` of G per pair, the upper triangle row by row (G is symmetric: M, C and K
    /// are, so each residue `Rₖ` is).
    g_p: [[f64; 21]; 6],
    g_q: [[f64; 21]; 6],
    /// `P` and `Q` of H per pair.
    h_p: [[f64; 36]; 6],
    h_q: [[f64; 36]; 6],
}

impl Superposition {
    /// Diagonalises the model `(M, C, K)` (K real), or `None` where superposition would not
    /// be as accurate as the direct solve (see the module doc): the caller solves directly.
    pub fn new(mass: &Mat6, damping: &Mat6, stiffness: &Mat6) -> Option<Superposition> {
        let sol = crate::modal::solve(mass, stiffness).ok()?;
        let phi = sol.shapes;
        let d = crate::modal::damping::modal_damping(damping, &phi);
        let modes = crate::modal::damping::newton_modes(&d, &sol.eigenvalues)?;
        let mut out = Superposition {
            abs2: [0.0; 6],
            two_re: [0.0; 6],
            g_p: [[0.0; 21]; 6],
            g_q: [[0.0; 21]; 6],
            h_p: [[0.0; 36]; 6],
            h_q: [[0.0; 36]; 6],
        };
        for (pair, (l, x)) in modes.iter().enumerate() {
            let l = *l;
            if l.re.is_nan() || l.re >= 0.0 {
                return None;
            }
            // nₖ = xᵀ(2λ I + D)x; the residue of G is b bᵀ / nₖ = a bᵀ with b = Φ x, a = b / nₖ.
            let n: Complex<f64> = (0..6)
                .map(|i| {
                    x[i] * (x[i] * l * 2.0 + (0..6).map(|j| x[j] * d[(i, j)]).sum::<Complex<f64>>())
                })
                .sum();
            let bk: [Complex<f64>; 6] =
                std::array::from_fn(|i| (0..6).map(|j| x[j] * phi[(i, j)]).sum());
            let ak: [Complex<f64>; 6] = bk.map(|b| b / n);
            // c = (K + λC) b (both symmetric), so the residue of H is a cᵀ.
            let ck: [Complex<f64>; 6] = std::array::from_fn(|i| {
                (0..6)
                    .map(|j| bk[j] * (Complex::new(stiffness[(i, j)], 0.0) + l * damping[(i, j)]))
                    .sum()
            });
            let lc = l.conj();
            for (u, (i, j)) in UPPER.iter().enumerate() {
                let r = ak[*i] * bk[*j];
                out.g_p[pair][u] = 2.0 * r.re;
                out.g_q[pair][u] = 2.0 * (r * lc).re;
            }
            for (i, a) in ak.iter().enumerate() {
                for (j, c) in ck.iter().enumerate() {
                    let s = a * c;
                    out.h_p[pair][6 * i + j] = 2.0 * s.re;
                    out.h_q[pair][6 * i + j] = 2.0 * (s * lc).re;
                }
            }
            out.abs2[pair] = l.norm_sqr();
            out.two_re[pair] = 2.0 * l.re;
        }
        out.agrees_with_direct(mass, damping, stiffness)
            .then_some(out)
    }

    /// H and G at each resonance and two decades beyond both ends within [`CHECK_TOLERANCE`]
    /// of the direct solve.
    fn agrees_with_direct(&self, mass: &Mat6, damping: &Mat6, stiffness: &Mat6) -> bool {
        let w_min = self
            .abs2
            .iter()
            .fold(f64::INFINITY, |a, b| a.min(*b))
            .sqrt();
        let w_max = self.abs2.iter().fold(0.0_f64, |a, b| a.max(*b)).sqrt();
        let resonances = self.abs2.map(f64::sqrt);
        resonances
            .into_iter()
            .chain([0.01 * w_min, 100.0 * w_max])
            .all(|omega| {
                let b: CMat6 = stiffness.map(|x| Complex::new(x, 0.0))
                    + damping.map(|x| Complex::new(0.0, omega * x));
                let a: CMat6 = b - mass.map(|x| Complex::new(omega * omega * x, 0.0));
                let Some((g, h)) = solve_g_h(&a, &b) else {
                    return false;
                };
                let (gs, hs) = self.at(omega);
                normwise(&gs, &g) <= CHECK_TOLERANCE && normwise(&hs, &h) <= CHECK_TOLERANCE
            })
    }

    /// `(G, H)` at the angular frequency `omega` [rad/s]: the sum over the six pole pairs.
    ///
    /// On x86-64 with AVX2 the same code is compiled a second time for it and chosen at run
    /// time (the default target has SSE2 only, two lanes): the entry loops run four lanes
    /// wide. No FMA is enabled, so every operation and its order are the same and the two
    /// builds give the same bits (reports are byte-identical across machines).
    #[inline]
    pub fn at(&self, omega: f64) -> (CMat6, CMat6) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected on this CPU just now.
            return unsafe { self.at_avx2(omega) };
        }
        self.at_portable(omega)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn at_avx2(&self, omega: f64) -> (CMat6, CMat6) {
        self.at_portable(omega)
    }

    #[inline(always)]
    fn at_portable(&self, omega: f64) -> (CMat6, CMat6) {
        let mut g_re = [0.0_f64; 21];
        let mut g_im = [0.0_f64; 21];
        let mut h_re = [0.0_f64; 36];
        let mut h_im = [0.0_f64; 36];
        for p in 0..6 {
            // 1 / ((|λ|² − Ω²) − iΩ·2Re λ) = dr + i di
            let (den_re, den_im) = (self.abs2[p] - omega * omega, -omega * self.two_re[p]);
            let n = den_re * den_re + den_im * den_im;
            let (dr, di) = (den_re / n, -den_im / n);
            // (−Q + iΩP)(dr + i di): re = −Q dr − ΩP di, im = −Q di + ΩP dr.
            let (a, b, c, e) = (-dr, -omega * di, -di, omega * dr);
            let (gp, gq, hp, hq) = (&self.g_p[p], &self.g_q[p], &self.h_p[p], &self.h_q[p]);
            for u in 0..21 {
                g_re[u] += a * gq[u] + b * gp[u];
                g_im[u] += c * gq[u] + e * gp[u];
            }
            for idx in 0..36 {
                h_re[idx] += a * hq[idx] + b * hp[idx];
                h_im[idx] += c * hq[idx] + e * hp[idx];
            }
        }
        chop(&mut g_re, &mut g_im);
        chop(&mut h_re, &mut h_im);
        let mut g = CMat6::zeros();
        for (u, (i, j)) in UPPER.iter().enumerate() {
            g[(*i, *j)] = Complex::new(g_re[u], g_im[u]);
            g[(*j, *i)] = g[(*i, *j)];
        }
        let h = CMat6::from_fn(|i, j| Complex::new(h_re[6 * i + j], h_im[6 * i + j]));
        (g, h)
    }
}

/// Sets the parts below [`CHOP_BELOW`] of the matrix's largest part to exactly 0. Where the
/// cabin's symmetry decouples two DOFs the direct solve returns the exact zero, while the sum
/// over the pole pairs leaves rounding residue (~1e-17 of the largest entry) whose phase is
/// noise; a report should show the zero the physics has. The change is far inside the
/// method's stated 1e-11.
#[inline]
fn chop<const N: usize>(re: &mut [f64; N], im: &mut [f64; N]) {
    let max = re
        .iter()
        .chain(im.iter())
        .fold(0.0_f64, |a, x| a.max(x.abs()));
    let floor = CHOP_BELOW * max;
    for x in re.iter_mut().chain(im.iter_mut()) {
        if x.abs() < floor {
            *x = 0.0;
        }
    }
}

/// Relative size under which a part of a superposed entry is rounding residue (see [`chop`]).
const CHOP_BELOW: f64 = 1e-13;

/// `max |x − y| / max |y|` over the entries.
fn normwise(x: &CMat6, y: &CMat6) -> f64 {
    let scale = y.iter().fold(0.0_f64, |a, z| a.max(z.norm()));
    let diff = x
        .iter()
        .zip(y.iter())
        .fold(0.0_f64, |a, (p, q)| a.max((p - q).norm()));
    diff / scale
}
