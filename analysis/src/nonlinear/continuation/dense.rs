//! Small dense LU with partial pivoting on a preallocated row-major buffer.
//!
//! The continuation solves a bordered `(n+1)×(n+1)` system several times per curve point
//! (Newton corrector, tangent). nalgebra's `DMatrix::lu` allocates on every call; this keeps
//! one buffer per curve and factors in place, so the Newton loop does not allocate.

/// LU factors `P A = L U` of a square matrix, stored in place (unit-diagonal L below, U on and
/// above the diagonal), with the row permutation as a sequence of swaps.
#[derive(Debug, Clone)]
pub(crate) struct Lu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl Lu {
    pub(crate) fn new(n: usize) -> Self {
        Self {
            n,
            a: vec![0.0; n * n],
            piv: vec![0; n],
        }
    }

    /// The row-major `n×n` matrix to fill before [`Lu::factor`].
    pub(crate) fn matrix_mut(&mut self) -> &mut [f64] {
        &mut self.a
    }

    /// Factors in place. `false` when the matrix is singular to working precision (a pivot
    /// below 1e-14 of the largest entry) or holds a non-finite entry.
    pub(crate) fn factor(&mut self) -> bool {
        let n = self.n;
        let a = &mut self.a;
        let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        if !(scale.is_finite() && scale > 0.0) {
            return false;
        }
        let tiny = 1e-14 * scale;
        for k in 0..n {
            let mut p = k;
            let mut best = a[k * n + k].abs();
            for i in (k + 1)..n {
                let v = a[i * n + k].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best <= tiny {
                return false;
            }
            self.piv[k] = p;
            if p != k {
                for j in 0..n {
                    a.swap(k * n + j, p * n + j);
                }
            }
            let inv = 1.0 / a[k * n + k];
            let (top, bottom) = a.split_at_mut((k + 1) * n);
            let row_k = &top[k * n..(k + 1) * n];
            for row_i in bottom.chunks_exact_mut(n) {
                let f = row_i[k] * inv;
                row_i[k] = f;
                if f != 0.0 {
                    for (x, &y) in row_i[(k + 1)..].iter_mut().zip(&row_k[(k + 1)..]) {
                        *x -= f * y;
                    }
                }
            }
        }
        true
    }

    /// Solves `A x = b` in place with the factors of the last successful [`Lu::factor`].
    pub(crate) fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        let a = &self.a;
        for k in 0..n {
            b.swap(k, self.piv[k]);
        }
        for i in 1..n {
            let (done, rest) = b.split_at_mut(i);
            rest[0] -= dot(&a[i * n..i * n + i], done);
        }
        for i in (0..n).rev() {
            let (head, tail) = b.split_at_mut(i + 1);
            let s = head[i] - dot(&a[i * n + i + 1..(i + 1) * n], tail);
            head[i] = s / a[i * n + i];
        }
    }
}

/// Dot product with four independent accumulators: the substitutions are latency-bound
/// otherwise (one dependent add per element); this lets them pipeline.
#[inline]
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0_f64; 4];
    let (xc, xr) = x.split_at(x.len() - x.len() % 4);
    let (yc, yr) = y.split_at(xc.len());
    for (a, b) in xc.chunks_exact(4).zip(yc.chunks_exact(4)) {
        acc[0] += a[0] * b[0];
        acc[1] += a[1] * b[1];
        acc[2] += a[2] * b[2];
        acc[3] += a[3] * b[3];
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (a, b) in xr.iter().zip(yr) {
        s += a * b;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system_to_round_off() {
        // Zero leading pivot forces a row swap.
        let m = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x_true = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i] += m[i * 3 + j] * x_true[j];
            }
        }
        let mut lu = Lu::new(3);
        lu.matrix_mut().copy_from_slice(&m);
        assert!(lu.factor());
        lu.solve(&mut b);
        for (x, t) in b.iter().zip(x_true) {
            assert!((x - t).abs() < 1e-14, "{x} vs {t}");
        }
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut lu = Lu::new(2);
        lu.matrix_mut().copy_from_slice(&[1.0, 2.0, 2.0, 4.0]);
        assert!(!lu.factor());
    }
}
