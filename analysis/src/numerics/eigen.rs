//! Bounded eigen- and singular-value decompositions.
//!
//! nalgebra's convenience constructors (`SymmetricEigen::new`, `Matrix::svd`,
//! `Matrix::complex_eigenvalues`) iterate without limit (`max_niter = 0`): on a matrix with a
//! NaN, an infinity or a badly scaled entry they may never return, and a job would run
//! forever. Every decomposition of the analysis goes through these wrappers, which cap the
//! iterations and answer `None` when the cap is hit; each caller turns that into an outcome
//! its report states (the parsers' bounds keep well-posed inputs far from it).
//!
//! Invariant: no unbounded decomposition (`SymmetricEigen::new`, `.svd(`, `SVD::new`,
//! `.complex_eigenvalues()`, `.symmetric_eigen()`, `Schur::new`) outside this module (a test
//! below reads the crate's sources).

use nalgebra::allocator::Allocator;
use nalgebra::linalg::{Schur, SymmetricEigen, SVD};
use nalgebra::{
    Complex, DefaultAllocator, Dim, DimDiff, DimMin, DimMinimum, DimSub, OMatrix, OVector, U1,
};

/// Iterations allowed to one decomposition. A well-scaled n×n problem converges in about 2–3
/// QR sweeps per eigenvalue (tens for the 12×12 state matrices here); a thousand is far above
/// that and still returns in microseconds when it does not converge.
pub const MAX_ITERATIONS: usize = 1_000;

/// Symmetric eigen-decomposition of `m`, or `None` if it has a non-finite entry or does not
/// converge within [`MAX_ITERATIONS`].
pub fn symmetric_eigen<D>(m: OMatrix<f64, D, D>) -> Option<SymmetricEigen<f64, D>>
where
    D: DimSub<U1>,
    DefaultAllocator:
        Allocator<D, D> + Allocator<DimDiff<D, U1>> + Allocator<D> + Allocator<DimDiff<D, U1>>,
{
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    SymmetricEigen::try_new(m, f64::EPSILON, MAX_ITERATIONS)
}

/// Eigenvalues of a general real square matrix (via its real Schur form), or `None` if it
/// has a non-finite entry or the Schur iteration does not converge within [`MAX_ITERATIONS`].
pub fn complex_eigenvalues<D>(m: OMatrix<f64, D, D>) -> Option<OVector<Complex<f64>, D>>
where
    D: DimSub<U1>,
    DefaultAllocator:
        Allocator<D, DimDiff<D, U1>> + Allocator<DimDiff<D, U1>> + Allocator<D, D> + Allocator<D>,
{
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    Some(Schur::try_new(m, f64::EPSILON, MAX_ITERATIONS)?.complex_eigenvalues())
}

/// Singular-value decomposition (real or complex entries), or `None` if it has a non-finite
/// entry or does not converge within [`MAX_ITERATIONS`].
pub fn svd<T, R, C>(m: OMatrix<T, R, C>, compute_u: bool, compute_v: bool) -> Option<SVD<T, R, C>>
where
    T: nalgebra::ComplexField<RealField = f64>,
    R: DimMin<C>,
    C: Dim,
    DimMinimum<R, C>: DimSub<U1>,
    DefaultAllocator: Allocator<R, C>
        + Allocator<C>
        + Allocator<R>
        + Allocator<DimDiff<DimMinimum<R, C>, U1>>
        + Allocator<DimMinimum<R, C>, C>
        + Allocator<R, DimMinimum<R, C>>
        + Allocator<DimMinimum<R, C>>,
{
    if !m.iter().all(|x| x.is_finite()) {
        return None;
    }
    SVD::try_new(m, compute_u, compute_v, f64::EPSILON, MAX_ITERATIONS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, SMatrix};

    /// The invariant of the module: every decomposition of the crate is a bounded one.
    #[test]
    fn no_unbounded_decomposition_outside_this_module() {
        let forbidden = [
            "SymmetricEigen::new(",
            ".svd(",
            "SVD::new(",
            ".complex_eigenvalues()",
            ".symmetric_eigen()",
            "Schur::new(",
            ".eigenvalues()",
        ];
        let mut found = Vec::new();
        let mut dirs = vec![std::path::PathBuf::from(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/src"
        ))];
        while let Some(d) = dirs.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    dirs.push(p);
                } else if p.extension().is_some_and(|x| x == "rs")
                    && !p.ends_with("numerics/eigen.rs")
                {
                    let text = std::fs::read_to_string(&p).unwrap();
                    for f in forbidden {
                        if text.contains(f) {
                            found.push(format!("{}: {f}", p.display()));
                        }
                    }
                }
            }
        }
        assert!(found.is_empty(), "unbounded decompositions: {found:#?}");
    }

    #[test]
    fn well_posed_matrices_decompose_as_nalgebra_does() {
        let a = Matrix3::new(4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0);
        let e = symmetric_eigen(a).unwrap();
        let mut got: Vec<f64> = e.eigenvalues.iter().copied().collect();
        let mut want: Vec<f64> = SymmetricEigen::new(a).eigenvalues.iter().copied().collect();
        got.sort_by(f64::total_cmp);
        want.sort_by(f64::total_cmp);
        assert_eq!(got, want);
        let s = svd(a, true, true).unwrap();
        assert!((s.singular_values.iter().product::<f64>() - a.determinant().abs()).abs() < 1e-12);
        // A rotation by 90°: eigenvalues ±i.
        let r = SMatrix::<f64, 2, 2>::new(0.0, -1.0, 1.0, 0.0);
        let l = complex_eigenvalues(r).unwrap();
        assert!(l
            .iter()
            .all(|z| (z.norm() - 1.0).abs() < 1e-14 && z.re.abs() < 1e-14));
    }

    /// What made a job run forever: entries that overflow, or are not numbers, return `None`
    /// at once instead of iterating without end.
    #[test]
    fn non_finite_and_overflowing_matrices_answer_none() {
        let big = f64::MAX;
        let a = Matrix3::new(big, big, 0.0, big, big, big, 0.0, big, big) * 4.0; // ∞ entries
        assert!(symmetric_eigen(a).is_none());
        assert!(complex_eigenvalues(a).is_none());
        assert!(svd(a, true, true).is_none());
        let n = Matrix3::from_element(f64::NAN);
        assert!(symmetric_eigen(n).is_none());
        assert!(complex_eigenvalues(n).is_none());
        assert!(svd(n, false, false).is_none());
        // Finite but near the largest double: the iterations overflow inside; the cap (or the
        // checks) still return, with an answer or with `None`.
        let huge = Matrix3::new(1e307, 3e306, 0.0, 3e306, 2e307, 1e306, 0.0, 1e306, 1.0);
        let _ = symmetric_eigen(huge);
        let _ = complex_eigenvalues(huge);
        let _ = svd(huge, true, true);
    }
}
