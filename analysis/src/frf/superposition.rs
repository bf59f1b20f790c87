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

/// Entries of one frequency's sum: G's upper triangle (21, row by row), then H (36, in
/// nalgebra's column-major storage order, so it is written out without a permutation).
const ENTRIES: usize = 21 + 36;

/// For each entry of G in column-major storage order, its place in the upper triangle.
const G_FROM_UPPER: [usize; 36] = {
    let mut out = [0; 36];
    let mut u = 0;
    while u < 21 {
        let (i, j) = UPPER[u];
        out[6 * j + i] = u;
        out[6 * i + j] = u;
        u += 1;
    }
    out
};

/// The pole–residue form of H and G, one set of pair coefficients per conjugate pole pair.
#[derive(Debug, Clone)]
pub struct Superposition {
    /// `|λ|²` of each pair.
    abs2: [f64; 6],
    /// `2 Re λ` of each pair.
    two_re: [f64; 6],
    /// `P` and `Q` per pair and entry ([`ENTRIES`]: G's upper triangle, G being symmetric as
    /// M, C and K are, then H).
    p: [[f64; ENTRIES]; 6],
    q: [[f64; ENTRIES]; 6],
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
            p: [[0.0; ENTRIES]; 6],
            q: [[0.0; ENTRIES]; 6],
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
                out.p[pair][u] = 2.0 * r.re;
                out.q[pair][u] = 2.0 * (r * lc).re;
            }
            for (i, a) in ak.iter().enumerate() {
                for (j, c) in ck.iter().enumerate() {
                    let s = a * c;
                    out.p[pair][21 + 6 * j + i] = 2.0 * s.re;
                    out.q[pair][21 + 6 * j + i] = 2.0 * (s * lc).re;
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
                let Some((gs, hs)) = self.at(omega) else {
                    return false;
                };
                normwise(&gs, &g) <= CHECK_TOLERANCE && normwise(&hs, &h) <= CHECK_TOLERANCE
            })
    }

    /// `(G, H)` at the angular frequency `omega` [rad/s]: the sum over the six pole pairs
    /// (see [`Superposition::at_into`]); `None` where an entry is not finite.
    pub fn at(&self, omega: f64) -> Option<(CMat6, CMat6)> {
        let (mut g, mut h) = (CMat6::zeros(), CMat6::zeros());
        self.at_into(omega, &mut g, &mut h).then_some((g, h))
    }

    /// Writes G and H at `omega` [rad/s] into `g` and `h` (every entry), and says whether
    /// all of them are finite. Writing in place spares the sweep two 576-byte copies per
    /// frequency.
    ///
    /// On x86-64 with AVX2 the same code is compiled a second time for it and chosen at run
    /// time (the default target has SSE2 only, two lanes): the entry loops run four lanes
    /// wide. No FMA is enabled, so every operation and its order are the same and the two
    /// builds give the same bits (reports are byte-identical across machines).
    #[inline]
    pub fn at_into(&self, omega: f64, g: &mut CMat6, h: &mut CMat6) -> bool {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected on this CPU just now.
            return unsafe { self.at_avx2(omega, g, h) };
        }
        self.at_portable(omega, g, h)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn at_avx2(&self, omega: f64, g: &mut CMat6, h: &mut CMat6) -> bool {
        self.at_portable(omega, g, h)
    }

    /// Entry by entry, the six pairs summed in order in registers (the sum of each entry is
    /// the same operations in the same order as pair by pair over stored planes, so the same
    /// bits, but each entry is loaded and stored once instead of six times), four entries a
    /// lane-width apart.
    #[inline(always)]
    fn at_portable(&self, omega: f64, g: &mut CMat6, h: &mut CMat6) -> bool {
        let (mut a, mut b, mut c, mut e) = ([0.0_f64; 6], [0.0_f64; 6], [0.0_f64; 6], [0.0_f64; 6]);
        for p in 0..6 {
            // 1 / ((|λ|² − Ω²) − iΩ·2Re λ) = dr + i di
            let (den_re, den_im) = (self.abs2[p] - omega * omega, -omega * self.two_re[p]);
            let n = den_re * den_re + den_im * den_im;
            let (dr, di) = (den_re / n, -den_im / n);
            // (−Q + iΩP)(dr + i di): re = −Q dr − ΩP di, im = −Q di + ΩP dr.
            (a[p], b[p], c[p], e[p]) = (-dr, -omega * di, -di, omega * dr);
        }
        let mut re = [0.0_f64; ENTRIES];
        let mut im = [0.0_f64; ENTRIES];
        for u in 0..ENTRIES {
            let (mut r, mut i) = (0.0_f64, 0.0_f64);
            for p in 0..6 {
                let (q, pp) = (self.q[p][u], self.p[p][u]);
                r += a[p] * q + b[p] * pp;
                i += c[p] * q + e[p] * pp;
            }
            re[u] = r;
            im[u] = i;
        }
        let finite = all_finite(&re) && all_finite(&im);
        let (g_re, h_re) = re.split_at_mut(21);
        let (g_im, h_im) = im.split_at_mut(21);
        chop(g_re, g_im);
        chop(h_re, h_im);
        for (z, &u) in g.as_mut_slice().iter_mut().zip(G_FROM_UPPER.iter()) {
            *z = Complex::new(g_re[u], g_im[u]);
        }
        for (z, (r, i)) in h
            .as_mut_slice()
            .iter_mut()
            .zip(h_re.iter().zip(h_im.iter()))
        {
            *z = Complex::new(*r, *i);
        }
        finite
    }
}

/// Whether every value is finite: `x · 0` is 0 for a finite `x` and NaN otherwise, summed in
/// four independent lanes (the order does not matter: any NaN makes the sum NaN), so the
/// test vectorises instead of being one chain of dependent additions.
#[inline(always)]
fn all_finite(xs: &[f64]) -> bool {
    let mut lanes = [0.0_f64; 4];
    let mut chunks = xs.chunks_exact(4);
    for c in &mut chunks {
        for k in 0..4 {
            lanes[k] += c[k] * 0.0;
        }
    }
    let rest: f64 = chunks.remainder().iter().map(|x| x * 0.0).sum();
    lanes.iter().sum::<f64>() + rest == 0.0
}

/// Sets the parts below [`CHOP_BELOW`] of the matrix's largest part to exactly 0. Where the
/// cabin's symmetry decouples two DOFs the direct solve returns the exact zero, while the sum
/// over the pole pairs leaves rounding residue (~1e-17 of the largest entry) whose phase is
/// noise; a report should show the zero the physics has. The change is far inside the
/// method's stated 1e-11.
#[inline]
fn chop(re: &mut [f64], im: &mut [f64]) {
    // Written as selects over each slice (no early exit, no chained iterators) so they
    // vectorise; a NaN is skipped by the comparisons, and `all_finite` has already said so.
    let mut max = 0.0_f64;
    for x in re.iter() {
        max = if x.abs() > max { x.abs() } else { max };
    }
    for x in im.iter() {
        max = if x.abs() > max { x.abs() } else { max };
    }
    let floor = CHOP_BELOW * max;
    for x in re.iter_mut() {
        *x = if x.abs() < floor { 0.0 } else { *x };
    }
    for x in im.iter_mut() {
        *x = if x.abs() < floor { 0.0 } else { *x };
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A coupled model the superposition takes: M with a rotational block, K = AAᵀ + diag,
    /// C = 0.02 K plus a non-proportional dashpot.
    fn model() -> (Mat6, Mat6, Mat6) {
        let mut m = Mat6::from_diagonal(&nalgebra::Vector6::new(
            4000.0, 4000.0, 4000.0, 2500.0, 3100.0, 3600.0,
        ));
        m[(3, 4)] = 120.0;
        m[(4, 3)] = 120.0;
        let a = Mat6::from_fn(|i, j| ((i * 7 + j * 3) % 5) as f64 * 1.0e2 - 150.0);
        let k = a * a.transpose() + Mat6::from_diagonal_element(2.0e5);
        let mut c = k * 0.02;
        c[(0, 0)] += 800.0;
        c[(2, 4)] += 300.0;
        c[(4, 2)] += 300.0;
        (m, c, k)
    }

    #[test]
    fn every_build_of_the_sum_gives_the_same_bits() {
        let (m, c, k) = model();
        let s = Superposition::new(&m, &c, &k).expect("underdamped, viscous: superposed");
        for n in 0..400 {
            let omega = 0.05 * 1.03_f64.powi(n);
            let (mut g, mut h) = (CMat6::zeros(), CMat6::zeros());
            let (mut gp, mut hp) = (CMat6::zeros(), CMat6::zeros());
            assert!(s.at_into(omega, &mut g, &mut h));
            assert!(s.at_portable(omega, &mut gp, &mut hp));
            let bits = |x: &CMat6| {
                x.iter()
                    .flat_map(|z| [z.re.to_bits(), z.im.to_bits()])
                    .collect::<Vec<_>>()
            };
            assert_eq!(bits(&g), bits(&gp), "G at {omega} rad/s");
            assert_eq!(bits(&h), bits(&hp), "H at {omega} rad/s");
            assert_eq!(g, g.transpose(), "G is symmetric");
        }
    }

    #[test]
    fn a_non_finite_entry_is_no_result() {
        assert!(all_finite(&[1.0, -2.0, 0.0, 3.0, 1e300, 5.0, 7.0]));
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for at in 0..7 {
                let mut xs = [1.0, -2.0, 0.0, 3.0, 1e300, 5.0, 7.0];
                xs[at] = bad;
                assert!(!all_finite(&xs), "{bad} at {at}");
            }
        }
    }
}
