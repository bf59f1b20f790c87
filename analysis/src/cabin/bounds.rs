//! Physical bounds of a cabin's numbers (docs/design.md, "Input bounds").
//!
//! Wide enough for any cabin on any vessel, narrow enough that the mass and stiffness matrices
//! stay well scaled: their entries stay within about 1e-3…1e18 of each other, so the
//! Cholesky factor, the eigen-solver and the time integrators meet no overflow, and the
//! fastest natural frequency (≤ √(k/m)/2π ≈ 160 kHz) keeps a time integration finite. A
//! value outside is refused at its pointer with the bound and the value.

use crate::error::Errors;

/// Mass [kg]: a chair-size test body up to a 10,000 t deckhouse (a dredger's is ~1,000 t).
pub const MASS_KG: (f64, f64) = (1.0, 1e7);
/// Any coordinate, box side or NSM bar length [m], in absolute value: the largest vessels are
/// ~400 m long.
pub const LENGTH_M: f64 = 1e3;
/// A mount's stiffness per axis, an NSM spring [N/m]: steel blocks are ~1e9–1e10 N/m.
pub const STIFFNESS_N_PER_M: f64 = 1e12;
/// A mount's viscous damping per axis [N·s/m].
pub const DAMPING_N_S_PER_M: f64 = 1e12;
/// Any entry of an inertia tensor [kg·m²]: the largest mass over a 100 m radius of gyration.
pub const INERTIA_KG_M2: f64 = 1e11;

/// Requires `|x| ≤ max` (x already checked finite): the error names the bound and the value.
pub(super) fn at_most(
    errs: &mut Errors,
    pointer: &str,
    x: f64,
    max: f64,
    unit: &str,
    what: &str,
) -> bool {
    errs.rule(
        pointer,
        x.abs() <= max,
        format!(
            "{what} must be within ±{max:e} {unit} (got {x:e} {unit}): larger values make the matrices too badly scaled to solve"
        ),
    )
}
