//! Fixtures shared by the validation tests and the benches: the validation binary's
//! `support` module, and each bench's by path (`#[path = "../tests/validation/support.rs"]`), so a
//! design is written once and the benches measure exactly what the tests validate.
//! Each includer uses a subset, hence `dead_code` is allowed here.
#![allow(dead_code)]

use std::f64::consts::TAU;
use std::sync::Arc;

use analysis::cabin::Cabin;
use analysis::dof::{point_transform, Mat6, Vec6};
use analysis::nonlinear::model::{Cabin6, VerticalElement};
use analysis::nsm::SpringPreloadedNsm;
use analysis::restoring::Restoring;
use nalgebra::{Matrix3, Vector3};
use serde_json::{json, Value};

/// The 1 Hz isolator of the nonlinear tests: 1000 kg, k1 = 2 k_req, L = 0.3 m, Ls = 0.1 m
/// (thesis §4.1.3 sizing), so k(0) = k_req = (2π)²·1000 N/m.
pub fn nsm_1hz() -> SpringPreloadedNsm {
    let k_req = TAU * TAU * 1000.0;
    SpringPreloadedNsm {
        main_stiffness_n_per_m: 2.0 * k_req,
        secondary_stiffness_n_per_m: k_req * 0.3 / 2.0 / 0.1,
        bar_length_m: 0.3,
        preload_compression_m: 0.1,
    }
}

/// Test double of the spring-preloaded NSM (thesis eq. 69), written independently of
/// `analysis::nsm`: `F(y) = k1 y − 2 k2 (Ls − L(1 − √(1 − y²/L²))) (y/L)/√(1 − y²/L²)`, its
/// derivative written out (eq. 71 simplified), `None` for |y| ≥ L.
#[derive(Debug, Clone, Copy)]
pub struct TestNsm {
    pub k1: f64,
    pub k2: f64,
    pub ls: f64,
    pub l: f64,
}

impl TestNsm {
    /// The design of [`nsm_1hz`]: P = (k1 − k_req) L / 2 = k2 Ls (hardening because Ls < L).
    pub fn thesis_like() -> Self {
        let k_req = TAU * TAU * 1000.0;
        let (l, ls) = (0.3, 0.1);
        let p = (2.0 * k_req - k_req) * l / 2.0;
        Self {
            k1: 2.0 * k_req,
            k2: p / ls,
            ls,
            l,
        }
    }

    /// k(0) = k1 − 2 k2 Ls / L (thesis eq. 72).
    pub fn k0(&self) -> f64 {
        self.k1 - 2.0 * self.k2 * self.ls / self.l
    }
}

impl Restoring for TestNsm {
    fn force_n(&self, y: f64) -> Option<f64> {
        let s = y / self.l;
        if s.abs() >= 1.0 {
            return None;
        }
        let c = (1.0 - s * s).sqrt();
        Some(self.k1 * y - 2.0 * self.k2 * (self.ls - self.l * (1.0 - c)) * s / c)
    }
    fn stiffness_n_per_m(&self, y: f64) -> Option<f64> {
        // F = (k1 − 2k2) y + 2 k2 (L − Ls) s / c, s = y/L, c = √(1 − s²):
        // dF/dy = k1 − 2k2 + 2 k2 (L − Ls)/L · c⁻³.
        let s = y / self.l;
        if s.abs() >= 1.0 {
            return None;
        }
        let c = (1.0 - s * s).sqrt();
        Some(self.k1 - 2.0 * self.k2 + 2.0 * self.k2 * (self.l - self.ls) / self.l / (c * c * c))
    }
    fn domain_limit_m(&self) -> f64 {
        self.l
    }
}

/// Four identical mounts at (±a, ±b, h) below a box cabin's CoG at (0, 0, 1 m), each with the
/// extra fields of `mount_extra` (damping, loss factor, …), and a named point "chair".
pub fn four_mount_cabin(
    m: f64,
    boxm: [f64; 3],
    a: f64,
    b: f64,
    h: f64,
    k: [f64; 3],
    mount_extra: Value,
) -> Value {
    let zc = 1.0;
    let mounts: Vec<Value> = [(a, b), (a, -b), (-a, b), (-a, -b)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            let mut mt = json!({"name": format!("m{i}"), "position_m": [x, y, zc + h], "stiffness_n_per_m": k});
            if let Value::Object(extra) = &mount_extra {
                for (kk, v) in extra {
                    mt[kk] = v.clone();
                }
            }
            mt
        })
        .collect();
    json!({"mass_kg": m, "cog_m": [0.0, 0.0, zc], "box_m": boxm, "mounts": mounts,
           "points": [{"name": "chair", "position_m": [0.5, -0.3, zc + 0.4]}]})
}

/// The symmetric NSM box cabin with its linearised stiffness.
pub struct BoxCabin {
    pub cabin: Cabin6,
    /// K with every NSM replaced by k(0), for the linear reference.
    pub k_total: Mat6,
}

/// Symmetric box cabin: 4000 kg, 3 × 2.5 × 2.5 m uniform box inertia, CoG at the centre,
/// four mounts at the bottom corners, horizontal springs 20 kN/m, one NSM per mount
/// vertically (sized for 1 Hz on 1000 kg), 3 % damping per direction on each mount.
pub fn box_cabin() -> BoxCabin {
    let m = 4000.0;
    let (lx, ly, lz) = (3.0, 2.5, 2.5);
    let mut mass = Mat6::zeros();
    for i in 0..3 {
        mass[(i, i)] = m;
    }
    mass[(3, 3)] = m * (ly * ly + lz * lz) / 12.0;
    mass[(4, 4)] = m * (lx * lx + lz * lz) / 12.0;
    mass[(5, 5)] = m * (lx * lx + ly * ly) / 12.0;
    let nsm = TestNsm::thesis_like();
    let k_h = 20_000.0;
    let c_h = 2.0 * 0.03 * (k_h * m / 4.0).sqrt();
    let c_v = 2.0 * 0.03 * (nsm.k0() * m / 4.0).sqrt();
    let mut k_lin = Mat6::zeros();
    let mut k_total = Mat6::zeros();
    let mut damping = Mat6::zeros();
    let mut elements = Vec::new();
    let mut points = Vec::new();
    for (name, sx, sy) in [
        ("fore_port", 1.0, 1.0),
        ("fore_stbd", 1.0, -1.0),
        ("aft_port", -1.0, 1.0),
        ("aft_stbd", -1.0, -1.0),
    ] {
        let r = Vector3::new(sx * lx / 2.0, sy * ly / 2.0, -lz / 2.0);
        let t = point_transform(&r);
        k_lin += t.transpose() * Matrix3::from_diagonal(&Vector3::new(k_h, k_h, 0.0)) * t;
        k_total += t.transpose() * Matrix3::from_diagonal(&Vector3::new(k_h, k_h, nsm.k0())) * t;
        damping += t.transpose() * Matrix3::from_diagonal(&Vector3::new(c_h, c_h, c_v)) * t;
        let t_z = Vec6::from_fn(|i, _| t[(2, i)]);
        elements.push(VerticalElement {
            mount_name: name.to_string(),
            t_z,
            element: Arc::new(nsm),
            stroke_limit_m: 0.95 * nsm.l,
            end_stop: None,
        });
        let top = Vector3::new(sx * lx / 2.0, sy * ly / 2.0, lz / 2.0);
        points.push((format!("{name}_top"), point_transform(&top)));
    }
    BoxCabin {
        cabin: Cabin6 {
            mass,
            damping,
            linear_stiffness: k_lin,
            vertical_elements: elements,
            points,
        },
        k_total,
    }
}

/// A deterministic spread of cabins: mass, CoG height, inertia, mount layout, per-axis
/// stiffness and per-axis dashpots drawn from a fixed linear congruential sequence.
pub fn random_cabins(n: usize) -> Vec<Cabin> {
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let mass = 1000.0 + 9000.0 * next();
            let (a, b) = (0.6 + 1.5 * next(), 0.5 + 1.2 * next());
            let mounts: Vec<Value> = [(a, b), (a, -b), (-a, b), (-a, -b)]
                .iter()
                .enumerate()
                .map(|(i, (x, y))| {
                    let k: Vec<f64> = (0..3).map(|_| 1e5 + 2e6 * next()).collect();
                    let c: Vec<f64> = (0..3).map(|_| 100.0 + 8000.0 * next().powi(2)).collect();
                    json!({"name": format!("m{i}"), "position_m": [x, y, -0.3 * next()],
                           "stiffness_n_per_m": k, "damping_n_s_per_m": c})
                })
                .collect();
            Cabin::from_json(&json!({"mass_kg": mass, "cog_m": [0.2 * next() - 0.1, 0.0, 0.5 + next()],
                          "inertia_kg_m2": {"ixx": mass * (1.0 + next()), "iyy": mass * (1.0 + next()),
                                            "izz": mass * (1.0 + next())},
                          "mounts": mounts}), "/cabin").expect("valid cabin")
        })
        .collect()
}

/// The cabin of `analysis/benches/linear.rs` with the mount fields `extra`.
pub fn bench_cabin(extra: Value) -> Cabin {
    let mounts: Vec<Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            let mut m = json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                               "stiffness_n_per_m": [4e5, 4e5, 1e6]});
            for (k, v) in extra.as_object().unwrap() {
                m[k] = v.clone();
            }
            m
        })
        .collect();
    Cabin::from_json(
        &json!({"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
                "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0, "ixy": 50.0, "ixz": -120.0},
                "mounts": mounts}),
        "/cabin",
    )
    .expect("valid cabin")
}
