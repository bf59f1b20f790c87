//! The restoring-force law of a nonlinear elastic element: what the NSM mechanisms implement
//! and the nonlinear solvers consume. A leaf, so the mechanisms (`nsm`) and the solvers
//! (`nonlinear`) both depend on it and not on each other.

/// A nonlinear elastic element acting on one relative coordinate.
pub trait Restoring: Send + Sync + std::fmt::Debug {
    /// Restoring force `F(y)` [N] at relative displacement `y` [m]; `None` outside the domain
    /// where the law is defined (an NSM at |y| ≥ L), never NaN.
    fn force_n(&self, y_m: f64) -> Option<f64>;
    /// Tangent stiffness `dF/dy` [N/m]; `None` outside the domain.
    fn stiffness_n_per_m(&self, y_m: f64) -> Option<f64>;
    /// Half-width of the domain of definition [m] (bar length L of an NSM; `f64::INFINITY`
    /// for laws defined everywhere).
    fn domain_limit_m(&self) -> f64;
}
