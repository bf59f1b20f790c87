//! Small numeric helpers shared by the numerics and the kinds' presentation (a leaf: imports
//! nothing of the crate).

/// Smallest and largest of `values` (`(∞, −∞)` when empty): the ranges quoted in summaries
/// and spread warnings.
pub fn min_max(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
}
