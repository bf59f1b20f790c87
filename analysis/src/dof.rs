//! Degrees of freedom of the rigid cabin, in the fixed order used everywhere.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

/// 6×6 real matrix (mass, stiffness, damping about the CoG).
pub type Mat6 = SMatrix<f64, 6, 6>;
/// 6-vector in DOF order.
pub type Vec6 = SVector<f64, 6>;
/// 3×6 matrix mapping cabin DOFs to the translation of a point.
pub type Mat3x6 = SMatrix<f64, 3, 6>;

/// DOF names in JSON, in order `[surge x, sway y, heave z, roll rx, pitch ry, yaw rz]`.
pub const DOF_NAMES: [&str; 6] = ["surge", "sway", "heave", "roll", "pitch", "yaw"];
/// Axis names of a point translation.
pub const AXIS_NAMES: [&str; 3] = ["x", "y", "z"];

/// Skew-symmetric cross-product matrix: `skew(r) v = r × v`.
pub fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// Rigid-body kinematics of a point at `r = p − cog`: `u = T q`, `T = [I₃, −skew(r)]`
/// (small rotations: `u = x + θ × r = x − r × θ`). docs/design.md, Modal analysis.
pub fn point_transform(r: &Vector3<f64>) -> Mat3x6 {
    let mut t = Mat3x6::zeros();
    t.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&Matrix3::identity());
    t.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(r)));
    t
}
