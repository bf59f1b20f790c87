//! Pivoted elimination of complex 6×6 systems on the stack: the transfer functions' hot path
//! (one call per frequency point) and the Newton steps of the damped eigenproblem share it.
use nalgebra::{Complex, SMatrix};

/// A complex 6×6 matrix (dynamic stiffness, compliance, transmissibility).
pub type CMat6 = SMatrix<Complex<f64>, 6, 6>;

/// `A⁻¹ [b₀ … b_R]` by Gaussian elimination with partial pivoting on the stack; `None` if a
/// pivot is exactly zero or a result is not finite. For a few right-hand sides this is
/// cheaper than [`solve_g_h`]'s whole inverse.
#[inline]
pub fn solve_columns<const R: usize>(
    a: &CMat6,
    rhs: [[Complex<f64>; 6]; R],
) -> Option<[[Complex<f64>; 6]; R]> {
    let mut m = [[Complex::new(0.0, 0.0); 6]; 6];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[(i, j)];
        }
    }
    let mut r = rhs;
    for col in 0..6 {
        let p = (col..6).max_by(|x, y| m[*x][col].norm_sqr().total_cmp(&m[*y][col].norm_sqr()))?;
        if m[p][col].norm_sqr() == 0.0 {
            return None;
        }
        m.swap(col, p);
        for v in r.iter_mut() {
            v.swap(col, p);
        }
        let inv = Complex::new(1.0, 0.0) / m[col][col];
        for row in col + 1..6 {
            let f = m[row][col] * inv;
            let pivot_row = m[col];
            for (x, t) in m[row][col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * *t;
            }
            for v in r.iter_mut() {
                let t = v[col];
                v[row] -= f * t;
            }
        }
    }
    for v in r.iter_mut() {
        for row in (0..6).rev() {
            let mut s = v[row];
            for (a, x) in m[row][row + 1..].iter().zip(&v[row + 1..]) {
                s -= *a * *x;
            }
            v[row] = s / m[row][row];
        }
    }
    r.iter()
        .flatten()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(r)
}

/// `G = A⁻¹` and `H = A⁻¹ B` in one Gauss–Jordan elimination with partial pivoting on the
/// augmented `[A | B | I]` (6×18), kept on the stack as separate real and imaginary planes.
///
/// Hand-written because it is the hot path (one call per frequency point): the split planes
/// let the compiler vectorise the row updates, which interleaved `Complex<f64>` (nalgebra's
/// `lu().try_inverse()` then `G·B`) does not. Tests compare it with nalgebra's LU to 1e-12.
/// `None` if a pivot is exactly zero (singular A).
#[inline]
pub fn solve_g_h(a: &CMat6, b: &CMat6) -> Option<(CMat6, CMat6)> {
    const N: usize = 6;
    const W: usize = 18;
    let mut re = [[0.0_f64; W]; N];
    let mut im = [[0.0_f64; W]; N];
    for i in 0..N {
        for j in 0..N {
            re[i][j] = a[(i, j)].re;
            im[i][j] = a[(i, j)].im;
            re[i][N + j] = b[(i, j)].re;
            im[i][N + j] = b[(i, j)].im;
        }
        re[i][2 * N + i] = 1.0;
    }
    for k in 0..N {
        // Partial pivoting on |re| + |im| (cheap and as robust as |z| for pivot choice).
        let mut p = k;
        let mut best = re[k][k].abs() + im[k][k].abs();
        for i in (k + 1)..N {
            let v = re[i][k].abs() + im[i][k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 {
            return None;
        }
        re.swap(k, p);
        im.swap(k, p);
        // Normalise the pivot row: row_k /= a_kk.
        let (ar, ai) = (re[k][k], im[k][k]);
        let d = ar * ar + ai * ai;
        let (vr, vi) = (ar / d, -ai / d);
        let (mut pr, mut pi) = (re[k], im[k]);
        for j in 0..W {
            let (x, y) = (pr[j], pi[j]);
            pr[j] = x * vr - y * vi;
            pi[j] = x * vi + y * vr;
        }
        re[k] = pr;
        im[k] = pi;
        // Eliminate column k from every other row: row_i −= a_ik · row_k.
        for i in 0..N {
            if i == k {
                continue;
            }
            let (fr, fi) = (re[i][k], im[i][k]);
            if fr == 0.0 && fi == 0.0 {
                continue;
            }
            let (ri, ii) = (&mut re[i], &mut im[i]);
            for j in 0..W {
                let (x, y) = (pr[j], pi[j]);
                ri[j] -= fr * x - fi * y;
                ii[j] -= fr * y + fi * x;
            }
        }
    }
    let mut g = CMat6::zeros();
    let mut h = CMat6::zeros();
    for i in 0..N {
        for j in 0..N {
            h[(i, j)] = Complex::new(re[i][N + j], im[i][N + j]);
            g[(i, j)] = Complex::new(re[i][2 * N + j], im[i][2 * N + j]);
        }
    }
    Some((g, h))
}
