//! Validation of the linear 6-DOF model: modal analysis and transfer functions against closed
//! forms (thesis eq. 26–38, 43), analytic symmetric cabins, and invariants. Each test states
//! its tolerance and why; VALIDATION.md lists them with the figures obtained.

use analysis::cabin::Cabin;
use analysis::frf::{sdof_compliance, sdof_transmissibility, LinearSystem};
use analysis::modal;
use analysis::{Kind, NoControl};
use nalgebra::{Complex, Matrix2, Matrix3, Rotation3, Vector3};
use serde_json::{json, Value};

use crate::support::four_mount_cabin;

const PI: f64 = std::f64::consts::PI;
const G: f64 = analysis::STANDARD_GRAVITY_M_PER_S2;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn crel(a: Complex<f64>, b: Complex<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

fn cabin(v: &Value) -> Cabin {
    Cabin::from_json(v, "/cabin").expect("valid cabin")
}

fn heave_sdof_cabin(m: f64, kz_each: f64, cz_each: f64) -> Cabin {
    cabin(&four_mount_cabin(
        m,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        0.0,
        [3e5, 3e5, kz_each],
        json!({"damping_n_s_per_m": [0.0, 0.0, cz_each]}),
    ))
}

/// Thesis eq. 26–28 (with the sign of i for e^{+iΩt}) and eq. 34, 37–38: the heave DOF of a
/// symmetric cabin is an exact SDOF, `k = 4 kz`, `c = 4 cz`. Tolerance 1e-9 relative: a 6×6
/// complex LU in double precision at condition numbers ≤ 1e4 loses at most ~1e-12.
#[test]
fn sdof_closed_forms_eq_26_to_38() {
    let (m, kz, cz) = (4000.0, 1.0e6, 2.0e3);
    let c = heave_sdof_cabin(m, kz, cz);
    let sys = LinearSystem::new(&c).unwrap();
    let k = 4.0 * kz;
    let wn = (k / m).sqrt();
    let zeta = 4.0 * cz / (2.0 * (k * m).sqrt());
    let mut worst = 0.0_f64;
    for &r in &[0.01, 0.1, 0.5, 0.9, 0.99, 1.0, 1.01, 1.5, 3.0, 10.0, 100.0] {
        let f = r * wn / (2.0 * PI);
        let frf = sys.evaluate(f).unwrap();
        let h = frf.transmissibility[(2, 2)];
        let g = frf.compliance[(2, 2)];
        let h_ref = sdof_transmissibility(r, zeta);
        let g_ref = sdof_compliance(k, r, zeta);
        worst = worst.max(crel(h, h_ref)).max(crel(g, g_ref));
        // eq. 27: |H| from real and imaginary parts; textbook magnitude as an independent form.
        let mag = ((1.0 + (2.0 * zeta * r).powi(2))
            / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)))
        .sqrt();
        worst = worst.max(rel(h.norm(), mag));
        // eq. 37 (with the thesis' typo (2ζΩωn)² read as (2ζr)²): amplitude per unit F0.
        let amp = (1.0 / k) / ((1.0 - r * r).powi(2) + (2.0 * zeta * r).powi(2)).sqrt();
        worst = worst.max(rel(g.norm(), amp));
        // eq. 38: lag φ = atan2(2ζr, 1 − r²); e^{+iΩt} makes the phase −φ.
        let lag = (2.0 * zeta * r).atan2(1.0 - r * r);
        assert!(
            (g.arg() + lag).abs() < 1e-9,
            "compliance phase at r={r}: {} vs {}",
            g.arg(),
            -lag
        );
        // eq. 28's base-excitation phase: arg H = atan2(2ζr, 1) − atan2(2ζr, 1 − r²).
        let ph = (2.0 * zeta * r).atan2(1.0) - lag;
        assert!(
            (h.arg() - ph).abs() < 1e-9,
            "transmissibility phase at r={r}"
        );
    }
    eprintln!("VALIDATION sdof_closed_forms: worst relative error {worst:.2e}");
    assert!(worst < 1e-9, "worst relative error {worst:e}");
}

/// Thesis §2.1.2.3 / §2.2.1: high-frequency slopes of |H| are −2 (undamped) and −1 (heavily
/// damped) decades per decade. Exact slopes at r: −2r²/(r²−1) and → −1 + O(1/(ζr)²); over
/// r = 1e3…1e4 both are within 1e-5 of the asymptote, so 1e-4 is a safe tolerance.
#[test]
fn high_frequency_slopes() {
    let m: f64 = 4000.0;
    let kz: f64 = 1.0e6;
    let wn = (4.0 * kz / m).sqrt();
    let f = |r: f64| r * wn / (2.0 * PI);
    let slope = |c: &Cabin, dof: usize| {
        let sys = LinearSystem::new(c).unwrap();
        let h1 = sys.evaluate(f(1e3)).unwrap().transmissibility[(dof, dof)].norm();
        let h2 = sys.evaluate(f(1e4)).unwrap().transmissibility[(dof, dof)].norm();
        (h2 / h1).log10()
    };
    let undamped = heave_sdof_cabin(m, kz, 0.0);
    let s = slope(&undamped, 2);
    eprintln!("VALIDATION slopes: undamped {s:.7}");
    assert!((s + 2.0).abs() < 1e-4, "undamped slope {s}");
    // ζ = 2 (heavily damped): c = 2ζ√(km) over 4 mounts.
    let c_each = 2.0 * 2.0 * (4.0 * kz * m).sqrt() / 4.0;
    let damped = heave_sdof_cabin(m, kz, c_each);
    let s = slope(&damped, 2);
    eprintln!("VALIDATION slopes: zeta=2 {s:.7}");
    assert!((s + 1.0).abs() < 1e-4, "damped slope {s}");
}

/// Symmetric box on 4 identical corner mounts in the CoG plane: all six DOFs decouple, with
/// analytic frequencies `ω² = K_ii / M_ii`; heave at √(4kz/m)/2π. Tolerance 1e-9 relative
/// (symmetric eigensolver accuracy ~1e-14 of the largest eigenvalue).
#[test]
fn symmetric_box_cabin_analytic_frequencies() {
    let (m, l) = (4000.0, [3.0, 2.5, 2.4]);
    let (a, b) = (1.2, 1.0);
    let k = [2e5, 3e5, 1e6];
    let c = cabin(&four_mount_cabin(m, l, a, b, 0.0, k, json!({})));
    let r = modal::analyse(&c).unwrap();
    let ixx = m * (l[1] * l[1] + l[2] * l[2]) / 12.0;
    let iyy = m * (l[0] * l[0] + l[2] * l[2]) / 12.0;
    let izz = m * (l[0] * l[0] + l[1] * l[1]) / 12.0;
    let expect = [
        ("surge", 4.0 * k[0] / m),
        ("sway", 4.0 * k[1] / m),
        ("heave", 4.0 * k[2] / m),
        ("roll", 4.0 * k[2] * b * b / ixx),
        ("pitch", 4.0 * k[2] * a * a / iyy),
        ("yaw", 4.0 * (k[0] * b * b + k[1] * a * a) / izz),
    ];
    for (name, w2) in expect {
        let f = w2.sqrt() / (2.0 * PI);
        let mode = r
            .modes
            .iter()
            .find(|md| md.dominant_dof == name)
            .expect(name);
        eprintln!(
            "VALIDATION symmetric_box {name}: {:.6} Hz, analytic {f:.6} Hz, rel {:.1e}",
            mode.frequency_hz,
            rel(mode.frequency_hz, f)
        );
        assert!(
            rel(mode.frequency_hz, f) < 1e-9,
            "{name}: {} vs {f}",
            mode.frequency_hz
        );
        assert!(rel(mode.frequency_cpm, 60.0 * f) < 1e-9);
        let j = analysis::dof::DOF_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap();
        assert!(
            (mode.kinetic_energy_percent[j] - 100.0).abs() < 1e-9,
            "{name} KE {:?}",
            mode.kinetic_energy_percent
        );
        assert!((mode.shape[j] - 1.0).abs() < 1e-15);
        assert!((mode.effective_mass_percent[j] - 100.0).abs() < 1e-9);
    }
    let heave = r
        .modes
        .iter()
        .find(|md| md.dominant_dof == "heave")
        .unwrap();
    assert!(rel(heave.frequency_hz, (4.0 * k[2] / m).sqrt() / (2.0 * PI)) < 1e-12);
    // Sorted ascending, indices 1..6.
    for (i, w) in r.modes.windows(2).enumerate() {
        assert!(w[0].frequency_hz <= w[1].frequency_hz);
        assert_eq!(w[0].index, i + 1);
    }
}

/// Mounts 1.0 m below the CoG couple surge and pitch (thesis eq. 49's B₁ kx terms). The 2×2
/// problem `K = [[4kx, −4kx h], [−4kx h, 4(kx h² + kz a²)]]`, `M = diag(m, Iyy)` has the
/// closed-form roots of `det(K − λM) = 0`. Tolerance 1e-9 relative.
#[test]
fn cog_offset_couples_surge_and_pitch() {
    let (m, l, a, b, h) = (4000.0, [3.0, 2.5, 2.4], 1.2, 1.0, 1.0);
    let k = [3e5, 3e5, 1e6];
    let c = cabin(&four_mount_cabin(m, l, a, b, -h, k, json!({})));
    let r = modal::analyse(&c).unwrap();
    let iyy = m * (l[0] * l[0] + l[2] * l[2]) / 12.0;
    let kk = Matrix2::new(
        4.0 * k[0],
        -4.0 * k[0] * h,
        -4.0 * k[0] * h,
        4.0 * (k[0] * h * h + k[2] * a * a),
    );
    // det(K − λM) = m Iyy λ² − (K11 Iyy + K22 m) λ + det K = 0.
    let (qa, qb, qc) = (
        m * iyy,
        -(kk[(0, 0)] * iyy + kk[(1, 1)] * m),
        kk.determinant(),
    );
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let lam = [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)];
    let surge = r
        .modes
        .iter()
        .find(|md| md.dominant_dof == "surge")
        .unwrap();
    let pitch = r
        .modes
        .iter()
        .find(|md| md.dominant_dof == "pitch")
        .unwrap();
    eprintln!(
        "VALIDATION cog_offset: surge {:.6} Hz (rel {:.1e}), pitch {:.6} Hz (rel {:.1e}), surge-mode KE {:.2} % surge / {:.2} % pitch",
        surge.frequency_hz,
        rel(surge.frequency_hz, lam[0].sqrt() / (2.0 * PI)),
        pitch.frequency_hz,
        rel(pitch.frequency_hz, lam[1].sqrt() / (2.0 * PI)),
        surge.kinetic_energy_percent[0],
        surge.kinetic_energy_percent[4]
    );
    assert!(rel(surge.frequency_hz, lam[0].sqrt() / (2.0 * PI)) < 1e-9);
    assert!(rel(pitch.frequency_hz, lam[1].sqrt() / (2.0 * PI)) < 1e-9);
    // The coupling shows in the energy: both modes carry surge and pitch, nothing else.
    for md in [surge, pitch] {
        assert!(
            md.kinetic_energy_percent[0] > 1.0 && md.kinetic_energy_percent[4] > 1.0,
            "{:?}",
            md.kinetic_energy_percent
        );
        assert!((md.kinetic_energy_percent[0] + md.kinetic_energy_percent[4] - 100.0).abs() < 1e-9);
    }
    // Surge mode rocks about a centre below the CoG: pitch and surge have opposite… the
    // sign follows from K12 < 0; check against the 2×2 eigenvector.
    let v = (kk[(0, 1)], lam[0] * m - kk[(0, 0)]); // (K − λM) v = 0, first row
    let ratio = v.1 / v.0; // θy per unit x
    assert!(
        rel(surge.shape[4], ratio) < 1e-9,
        "{} vs {ratio}",
        surge.shape[4]
    );
}

fn rotated_cabin(angle_deg: f64, convention: &str, flip: bool) -> Value {
    // An asymmetric layout, rotated as a whole about z: mounts, points and the inertia tensor.
    // Horizontal stiffness is isotropic (kx = ky), so the rotated mounts are the same springs.
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), angle_deg.to_radians());
    let cog = Vector3::new(0.1, -0.05, 1.3);
    let j = Matrix3::new(
        3500.0, 120.0, -80.0, 120.0, 4800.0, 60.0, -80.0, 60.0, 5200.0,
    );
    let jr = rot.matrix() * j * rot.matrix().transpose();
    let s = if flip { -1.0 } else { 1.0 };
    let mounts: Vec<Value> = [(1.3, 1.1, 0.0, 9e5), (1.1, -1.0, 0.05, 1.1e6), (-1.2, 0.9, 0.0, 1.0e6), (-1.4, -1.2, -0.05, 8e5), (0.0, 1.2, 0.1, 5e5)]
        .iter()
        .enumerate()
        .map(|(i, &(x, y, z, kz))| {
            let p = cog + rot * (Vector3::new(x, y, z) - cog);
            json!({"name": format!("m{i}"), "position_m": [p.x, p.y, p.z], "stiffness_n_per_m": [2.5e5, 2.5e5, kz]})
        })
        .collect();
    json!({"mass_kg": 4200.0, "cog_m": [cog.x, cog.y, cog.z], "inertia_convention": convention,
           "inertia_kg_m2": {"ixx": jr[(0,0)], "iyy": jr[(1,1)], "izz": jr[(2,2)],
                             "ixy": s * jr[(0,1)], "ixz": s * jr[(0,2)], "iyz": s * jr[(1,2)]},
           "mounts": mounts})
}

/// Products of inertia: rotating the whole system about z leaves the frequencies unchanged,
/// which only holds if the off-diagonal tensor entries enter M with the right sign. CAD
/// products (`inertia_convention: products`) are the negated entries. Tolerance 1e-9.
#[test]
fn products_of_inertia_and_convention() {
    let f = |v: &Value| -> Vec<f64> {
        modal::analyse(&cabin(v))
            .unwrap()
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .collect()
    };
    let base = f(&rotated_cabin(0.0, "tensor", false));
    let rotated = f(&rotated_cabin(30.0, "tensor", false));
    let products = f(&rotated_cabin(30.0, "products", true));
    let wrong = f(&rotated_cabin(30.0, "products", false));
    for i in 0..6 {
        assert!(
            rel(rotated[i], base[i]) < 1e-9,
            "mode {i}: {} vs {}",
            rotated[i],
            base[i]
        );
        assert!(rel(products[i], base[i]) < 1e-9);
    }
    // Feeding tensor entries as CAD products (sign wrong) changes the answer measurably.
    let max_dev = (0..6).map(|i| rel(wrong[i], base[i])).fold(0.0, f64::max);
    let rot_dev = (0..6)
        .map(|i| rel(rotated[i], base[i]).max(rel(products[i], base[i])))
        .fold(0.0, f64::max);
    eprintln!("VALIDATION products_of_inertia: rotated vs unrotated max rel {rot_dev:.1e}; wrong sign moves a frequency by {:.2} %", 100.0 * max_dev);
    assert!(
        max_dev > 1e-3,
        "sign convention had no effect ({max_dev:e})"
    );
}

/// Invariants on a general cabin (asymmetric, products of inertia, hysteretic + viscous):
/// Φᵀ M Φ = I, Φᵀ K Φ = Ω², KE rows and effective-mass columns sum to 100 %, H(0) = I,
/// G symmetric, G(0) = K⁻¹. Tolerances 1e-10–1e-12: pure rounding of 6×6 factorizations.
#[test]
fn invariants_of_a_general_cabin() {
    let mut v = rotated_cabin(17.0, "tensor", false);
    for (i, mt) in v["mounts"].as_array_mut().unwrap().iter_mut().enumerate() {
        mt["damping_n_s_per_m"] = json!([800.0 + 100.0 * i as f64, 900.0, 2500.0]);
        mt["loss_factor"] = json!(0.08);
    }
    v["points"] = json!([{"name": "chair", "position_m": [0.6, 0.2, 2.1]}]);
    let c = cabin(&v);
    let mm = c.mass_matrix();
    let kk = c.stiffness_matrix();
    let sol = modal::solve(&mm, &kk).unwrap();
    let phi = sol.shapes;
    let orth = phi.transpose() * mm * phi;
    let kdiag = phi.transpose() * kk * phi;
    for i in 0..6 {
        for j in 0..6 {
            let id = if i == j { 1.0 } else { 0.0 };
            assert!(
                (orth[(i, j)] - id).abs() < 1e-12,
                "ΦᵀMΦ[{i}{j}] = {}",
                orth[(i, j)]
            );
            let lam = if i == j { sol.eigenvalues[i] } else { 0.0 };
            assert!(
                (kdiag[(i, j)] - lam).abs() < 1e-10 * sol.eigenvalues[5],
                "ΦᵀKΦ[{i}{j}]"
            );
        }
    }
    let r = modal::analyse(&c).unwrap();
    for md in &r.modes {
        let s: f64 = md.kinetic_energy_percent.iter().sum();
        assert!((s - 100.0).abs() < 1e-10, "KE sum {s}");
        let n = md.shape_mass_normalized;
        let nv = nalgebra::SVector::<f64, 6>::from(n);
        assert!(((nv.transpose() * mm * nv)[0] - 1.0).abs() < 1e-12);
    }
    for j in 0..6 {
        let s: f64 = r.modes.iter().map(|md| md.effective_mass_percent[j]).sum();
        assert!(
            (s - 100.0).abs() < 1e-9,
            "effective mass column {j} sums to {s}"
        );
    }
    let sys = LinearSystem::new(&c).unwrap();
    let h0 = sys.evaluate(0.0).unwrap();
    let kc = sys.complex_stiffness(0.0).0;
    let kinv = kc.lu().try_inverse().unwrap();
    for i in 0..6 {
        for j in 0..6 {
            let id = if i == j { 1.0 } else { 0.0 };
            assert!(
                (h0.transmissibility[(i, j)] - Complex::new(id, 0.0)).norm() < 1e-12,
                "H(0)"
            );
            assert!(
                crel(h0.compliance[(i, j)], kinv[(i, j)]) < 1e-12 || kinv[(i, j)].norm() < 1e-20,
                "G(0) = K⁻¹"
            );
        }
    }
    for f in [0.7, 2.3, 5.0, 11.0, 40.0] {
        let g = sys.evaluate(f).unwrap().compliance;
        let scale = g.iter().map(|z| z.norm()).fold(0.0, f64::max);
        for i in 0..6 {
            for j in 0..6 {
                assert!(
                    (g[(i, j)] - g[(j, i)]).norm() < 1e-12 * scale,
                    "G not symmetric at {f} Hz"
                );
            }
        }
    }
}

/// Thesis §2.1.3 / §2.3: a 1 Hz linear system deflects g/(2π)² = 248.4 mm under gravity
/// (eq. 43). Statically indeterminate solve; loads sum to m g. Tolerance 1e-12 (a 6×6 solve).
#[test]
fn static_deflection_of_a_1_hz_system_is_248_mm() {
    let m = 4000.0;
    let kz = m * (2.0 * PI).powi(2) / 4.0;
    let c = cabin(&four_mount_cabin(
        m,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        -0.8,
        [2e5, 2e5, kz],
        json!({}),
    ));
    let r = modal::analyse(&c).unwrap();
    let heave = r
        .modes
        .iter()
        .find(|md| md.dominant_dof == "heave")
        .unwrap();
    assert!(rel(heave.frequency_hz, 1.0) < 1e-12);
    let delta = G / (2.0 * PI).powi(2);
    assert!((delta - 0.2484).abs() < 1e-4, "{delta}");
    eprintln!(
        "VALIDATION static_1hz: {:.4} mm (g/(2π)² = {:.4} mm)",
        r.mounts[0].static_deflection_m[2] * 1e3,
        delta * 1e3
    );
    for mt in &r.mounts {
        assert!(
            rel(mt.static_deflection_m[2], delta) < 1e-12,
            "{}",
            mt.static_deflection_m[2]
        );
        assert!(rel(mt.static_load_n[2], m * G / 4.0) < 1e-12);
    }
    let total: f64 = r.mounts.iter().map(|mt| mt.static_load_n[2]).sum();
    assert!(rel(total, m * G) < 1e-12);
}

/// Statically indeterminate load sharing: with the CoG off centre, the mounts nearer the CoG
/// carry more and the loads still balance weight and moment. Tolerance 1e-9 of m g.
#[test]
fn statics_balance_force_and_moment() {
    let mut v = four_mount_cabin(
        5000.0,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        -1.0,
        [3e5, 3e5, 1e6],
        json!({}),
    );
    v["cog_m"] = json!([0.3, -0.1, 1.0]);
    let c = cabin(&v);
    let r = modal::analyse(&c).unwrap();
    let w = 5000.0 * G;
    let mut f = Vector3::zeros();
    let mut mo = Vector3::zeros();
    for (mt, spec) in r.mounts.iter().zip(c.mounts()) {
        let load = Vector3::from(mt.static_load_n);
        f += load;
        mo += (spec.position_m - c.cog_m()).cross(&load);
    }
    assert!((f.z - w).abs() < 1e-9 * w && f.x.abs() < 1e-9 * w && f.y.abs() < 1e-9 * w);
    assert!(mo.norm() < 1e-9 * w, "moment {mo}");
    let fwd_port = r
        .mounts
        .iter()
        .find(|mt| mt.name == "m0")
        .unwrap()
        .static_load_n[2];
    let aft_stbd = r
        .mounts
        .iter()
        .find(|mt| mt.name == "m3")
        .unwrap()
        .static_load_n[2];
    assert!(fwd_port > aft_stbd);
}

/// Hysteretic damping (loss factor η): SDOF `H = (1 + iη) / (1 − r² + iη)`. Viscous and
/// hysteretic together: `H = (1 + iη + 2iζr) / (1 − r² + iη + 2iζr)`. Tolerance 1e-9.
#[test]
fn hysteretic_and_combined_damping() {
    let (m, kz, eta) = (4000.0, 1e6, 0.15);
    for cz in [0.0, 3000.0] {
        let mut v = four_mount_cabin(
            m,
            [3.0, 2.5, 2.4],
            1.2,
            1.0,
            0.0,
            [3e5, 3e5, kz],
            json!({"loss_factor": eta}),
        );
        for mt in v["mounts"].as_array_mut().unwrap() {
            mt["damping_n_s_per_m"] = json!([0.0, 0.0, cz]);
        }
        let c = cabin(&v);
        let sys = LinearSystem::new(&c).unwrap();
        let k = 4.0 * kz;
        let wn = (k / m).sqrt();
        let zeta = 4.0 * cz / (2.0 * (k * m).sqrt());
        for r in [0.2, 0.95, 1.0, 2.0, 7.0] {
            let h = sys.evaluate(r * wn / (2.0 * PI)).unwrap().transmissibility[(2, 2)];
            let num = Complex::new(1.0, eta + 2.0 * zeta * r);
            let den = Complex::new(1.0 - r * r, eta + 2.0 * zeta * r);
            assert!(crel(h, num / den) < 1e-9, "r={r} cz={cz}");
        }
    }
}

/// Cabin-level modal damping ratio: every mode gets exactly ζ, so the decoupled heave DOF is
/// the SDOF closed form with that ζ. Tolerance 1e-9.
#[test]
fn modal_damping_ratio_gives_sdof_heave() {
    let (m, kz) = (4000.0, 1e6);
    let mut v = four_mount_cabin(m, [3.0, 2.5, 2.4], 1.2, 1.0, 0.0, [3e5, 3e5, kz], json!({}));
    v["modal_damping_ratio"] = json!(0.04);
    let c = cabin(&v);
    let sys = LinearSystem::new(&c).unwrap();
    let wn = (4.0 * kz / m).sqrt();
    for r in [0.3, 1.0, 4.0] {
        let h = sys.evaluate(r * wn / (2.0 * PI)).unwrap().transmissibility[(2, 2)];
        assert!(crel(h, sdof_transmissibility(r, 0.04)) < 1e-9);
    }
}

/// Per-mount damping ratio: `c = 2ζ√(k·m/N)` per direction, so four mounts give the
/// heave SDOF exactly ζ. Tolerance 1e-9.
#[test]
fn mount_damping_ratio_definition() {
    let (m, kz) = (4000.0, 1e6);
    let v = four_mount_cabin(
        m,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        0.0,
        [3e5, 3e5, kz],
        json!({"damping_ratio": 0.05}),
    );
    let c = cabin(&v);
    assert!(
        rel(
            c.mounts()[0].damping_n_s_per_m[2],
            2.0 * 0.05 * (kz * m / 4.0).sqrt()
        ) < 1e-15
    );
    let sys = LinearSystem::new(&c).unwrap();
    let wn = (4.0 * kz / m).sqrt();
    let h = sys.evaluate(wn / (2.0 * PI)).unwrap().transmissibility[(2, 2)];
    assert!(crel(h, sdof_transmissibility(1.0, 0.05)) < 1e-9);
}

/// ISO 10846-style tables: a constant table equals a constant mount; between points the
/// interpolation is linear in log f (at the geometric mean: the arithmetic mean of the
/// values); each frequency uses k'(f)(1 + iη(f)), so heave follows the SDOF form with the
/// local k and η; outside the table the end value is held and flagged. Tolerance 1e-9.
#[test]
fn frequency_dependent_mounts() {
    let (m, k1, k2, e1, e2) = (4000.0, 1.0e6, 1.6e6, 0.1, 0.2);
    let table = json!({"frequencies_hz": [2.0, 20.0], "stiffness_n_per_m": [[3e5, 3e5, k1], [3e5, 3e5, k2]],
                       "loss_factor": [[0.0, 0.0, e1], [0.0, 0.0, e2]]});
    let mut v = four_mount_cabin(m, [3.0, 2.5, 2.4], 1.2, 1.0, 0.0, [0.0; 3], json!({}));
    for mt in v["mounts"].as_array_mut().unwrap() {
        mt.as_object_mut().unwrap().remove("stiffness_n_per_m");
        mt["dynamic_stiffness"] = table.clone();
    }
    // Without a reference frequency the modal analysis is undefined: named error.
    let err = Cabin::from_json(&v, "/cabin").unwrap_err();
    assert_eq!(err.errors[0].pointer, "/cabin/reference_frequency_hz");
    v["reference_frequency_hz"] = json!(2.0);
    let c = cabin(&v);
    let sys = LinearSystem::new(&c).unwrap();
    let fm = (2.0_f64 * 20.0).sqrt();
    let (k, eta, extra) = c.mounts()[0].stiffness_at(fm);
    assert!(rel(k[2], 0.5 * (k1 + k2)) < 1e-12 && rel(eta[2], 0.5 * (e1 + e2)) < 1e-12 && !extra);
    for f in [2.0, 3.3, fm, 11.0, 20.0] {
        let (k, eta, _) = c.mounts()[0].stiffness_at(f);
        let kt = 4.0 * k[2];
        let wn = (kt / m).sqrt();
        let r = 2.0 * PI * f / wn;
        let h = sys.evaluate(f).unwrap().transmissibility[(2, 2)];
        let href = Complex::new(1.0, eta[2]) / Complex::new(1.0 - r * r, eta[2]);
        assert!(crel(h, href) < 1e-9, "f={f}");
    }
    assert!(sys.evaluate(50.0).unwrap().extrapolated && !sys.evaluate(10.0).unwrap().extrapolated);
    // Modal at the reference frequency uses k'(2 Hz) = k1.
    let r = modal::analyse(&c).unwrap();
    let heave = r
        .modes
        .iter()
        .find(|md| md.dominant_dof == "heave")
        .unwrap();
    assert!(rel(heave.frequency_hz, (4.0 * k1 / m).sqrt() / (2.0 * PI)) < 1e-9);
    // A constant table is the constant mount, bit for bit.
    let flat = json!({"frequencies_hz": [1.0, 100.0], "stiffness_n_per_m": [[3e5, 3e5, k1], [3e5, 3e5, k1]]});
    for mt in v["mounts"].as_array_mut().unwrap() {
        mt["dynamic_stiffness"] = flat.clone();
    }
    let tab = LinearSystem::new(&cabin(&v)).unwrap();
    let cst = LinearSystem::new(&cabin(&four_mount_cabin(
        m,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        0.0,
        [3e5, 3e5, k1],
        json!({}),
    )))
    .unwrap();
    for f in [0.5, 3.0, 30.0] {
        assert_eq!(
            tab.evaluate(f).unwrap().transmissibility,
            cst.evaluate(f).unwrap().transmissibility
        );
    }
}

/// Named points: at 0 Hz the cabin follows the deck rigidly (H = I), so a point moves by
/// `T_p e_j` per unit base DOF j: a unit roll moves a point at r by `e_x × r`. Tolerance 1e-12.
#[test]
fn point_response_is_rigid_at_zero_frequency() {
    let c = cabin(&four_mount_cabin(
        4000.0,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        -0.9,
        [3e5, 2e5, 1e6],
        json!({"damping_ratio": 0.05}),
    ));
    let input = json!({"cabin": four_mount_cabin(4000.0, [3.0, 2.5, 2.4], 1.2, 1.0, -0.9, [3e5, 2e5, 1e6], json!({"damping_ratio": 0.05})),
                       "frequencies_hz": [0.0, 1.0, 10.0]});
    let rep = analysis::run(Kind::Transmissibility, &input, &NoControl).unwrap();
    let chair = &rep.result.to_value()["points"][0];
    assert_eq!(chair["name"], "chair");
    let r = c.points()[0].position_m - c.cog_m();
    for j in 0..6 {
        let mut e = [0.0; 6];
        e[j] = 1.0;
        let u = c.points()[0].transform * nalgebra::SVector::<f64, 6>::from(e);
        for axis in 0..3 {
            let mag = chair["magnitude"][0][axis][j].as_f64().unwrap();
            assert!((mag - u[axis].abs()).abs() < 1e-12, "axis {axis} base {j}");
        }
    }
    // unit roll: e_x × r = (0, −r_z, r_y)
    assert!((chair["magnitude"][0][1][3].as_f64().unwrap() - r.z.abs()).abs() < 1e-12);
    assert!((chair["magnitude"][0][2][3].as_f64().unwrap() - r.y.abs()).abs() < 1e-12);
}

fn input_error(v: &Value) -> (String, String) {
    let e = analysis::run(Kind::Modal, &json!({"cabin": v}), &NoControl).unwrap_err();
    match e {
        analysis::AnalysisError::Invalid(e) => {
            (e.errors[0].pointer.clone(), e.errors[0].detail.clone())
        }
        other => panic!("expected invalid input, got {other:?}"),
    }
}

/// Bad input names the field and the rule, and nothing is computed.
#[test]
fn validation_names_field_and_rule() {
    let good = four_mount_cabin(
        4000.0,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        -0.9,
        [3e5, 3e5, 1e6],
        json!({}),
    );
    let case = |f: &dyn Fn(&mut Value)| {
        let mut v = good.clone();
        f(&mut v);
        input_error(&v)
    };
    let (p, d) = case(&|v| v["mass_kg"] = json!(-1.0));
    assert_eq!(p, "/cabin/mass_kg");
    assert!(d.contains("> 0"));
    let (p, _) = case(&|v| v["mass_kg"] = json!("heavy"));
    assert_eq!(p, "/cabin/mass_kg");
    let (p, _) = case(&|v| v["colour"] = json!("red"));
    assert_eq!(p, "/cabin/colour");
    let (p, _) = case(&|v| v["mounts"][2]["stifness_n_per_m"] = json!([1, 2, 3]));
    assert_eq!(p, "/cabin/mounts/2/stifness_n_per_m");
    let (p, d) = case(&|v| v["mounts"][1]["stiffness_n_per_m"][2] = json!(-5.0));
    assert_eq!(p, "/cabin/mounts/1/stiffness_n_per_m/2");
    assert!(d.contains("≥ 0"));
    let (p, d) = case(&|v| {
        v.as_object_mut().unwrap().remove("mass_kg");
    });
    assert_eq!(p, "/cabin/mass_kg");
    assert!(d.contains("missing"), "{d}");
    let (p, _) = case(&|v| v["mounts"] = json!([]));
    assert_eq!(p, "/cabin/mounts");
    let (p, d) = case(&|v| v["mounts"][3]["name"] = json!("m0"));
    assert_eq!(p, "/cabin/mounts/3/name");
    assert!(d.contains("unique"));
    // Non-positive-definite inertia and the triangle inequality.
    let (p, d) = case(&|v| {
        v.as_object_mut().unwrap().remove("box_m");
        v["inertia_kg_m2"] = json!({"ixx": 1000.0, "iyy": 1000.0, "izz": 1000.0, "ixy": 1500.0});
    });
    assert_eq!(p, "/cabin/inertia_kg_m2");
    assert!(d.contains("positive definite"), "{d}");
    let (p, d) = case(&|v| {
        v.as_object_mut().unwrap().remove("box_m");
        v["inertia_kg_m2"] = json!({"ixx": 1000.0, "iyy": 1000.0, "izz": 3000.0});
    });
    assert_eq!(p, "/cabin/inertia_kg_m2");
    assert!(d.contains("triangle"), "{d}");
    let (p, _) = case(&|v| {
        v["inertia_kg_m2"] = json!({"ixx": 1000.0, "iyy": 1000.0, "izz": 1000.0});
    });
    assert_eq!(p, "/cabin/box_m");
    // Mechanism: no horizontal stiffness leaves surge, sway and yaw free — named.
    let (p, d) = case(&|v| {
        for mt in v["mounts"].as_array_mut().unwrap() {
            mt["stiffness_n_per_m"] = json!([0.0, 0.0, 1e6]);
        }
    });
    assert_eq!(p, "/cabin/mounts");
    assert!(
        d.contains("mechanism") && d.contains("surge") && d.contains("sway") && d.contains("yaw"),
        "{d}"
    );
    assert!(!d.contains("heave") && !d.contains("roll"), "{d}");
    // Only x stiffness: sway free, but also yaw? yaw is restrained by kx·y² — only sway.
    let (_, d) = case(&|v| {
        for mt in v["mounts"].as_array_mut().unwrap() {
            mt["stiffness_n_per_m"] = json!([3e5, 0.0, 1e6]);
        }
    });
    assert!(
        d.contains("sway") && !d.contains("yaw") && !d.contains("surge"),
        "{d}"
    );
    // NaN cannot travel in JSON; a spec built in code is still checked.
    let mut spec: analysis::cabin::CabinSpec = serde_json::from_value(good.clone()).unwrap();
    spec.mass_kg = f64::NAN;
    spec.cog_m[1] = f64::INFINITY;
    let e = Cabin::from_spec(&spec, "/cabin").unwrap_err();
    let ptrs: Vec<&str> = e.errors.iter().map(|e| e.pointer.as_str()).collect();
    assert!(
        ptrs.contains(&"/cabin/mass_kg") && ptrs.contains(&"/cabin/cog_m/1"),
        "{ptrs:?}"
    );
}

/// The report contract: keys, array shapes, DOF order, sorted modes; the same
/// input gives the same report bit for bit.
#[test]
fn report_contract_and_determinism() {
    let cab = four_mount_cabin(
        4000.0,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        -0.9,
        [3e5, 3e5, 1e6],
        json!({"damping_ratio": 0.05}),
    );
    let input = json!({"cabin": cab});
    let a = analysis::run(Kind::Modal, &input, &NoControl).unwrap();
    let b = analysis::run(Kind::Modal, &input, &NoControl).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    assert_eq!(a.kind.as_str(), "modal");
    assert_eq!(a.input_hash.len(), 64);
    let a_result = a.result.to_value();
    let modes = a_result["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 6);
    for (i, md) in modes.iter().enumerate() {
        assert_eq!(md["index"], i + 1);
        for key in [
            "shape",
            "shape_mass_normalized",
            "kinetic_energy_percent",
            "effective_mass_percent",
        ] {
            assert_eq!(md[key].as_array().unwrap().len(), 6, "{key}");
        }
        assert!(md["frequency_cpm"].as_f64().unwrap() > 0.0);
        assert!(analysis::dof::DOF_NAMES.contains(&md["dominant_dof"].as_str().unwrap()));
    }
    let mounts = a_result["mounts"].as_array().unwrap();
    assert_eq!(mounts.len(), 4);
    assert_eq!(mounts[0]["static_load_n"].as_array().unwrap().len(), 3);
    assert!(!a.summary.is_empty() && a.plots.len() >= 2);
    for p in &a.plots {
        assert_eq!(p.spec["$schema"], analysis::plot::VEGA_LITE_SCHEMA);
        assert!(p.spec["data"]["values"].as_array().is_some());
    }

    // The default report holds H and the points; G is null unless `outputs` asks for it,
    // and then it holds the same numbers it would alone (the outputs change no digit).
    let default = json!({"cabin": input["cabin"], "frequencies_hz": {"start": 0.5, "stop": 50.0, "points": 7}});
    let d = analysis::run(Kind::Transmissibility, &default, &NoControl).unwrap();
    let d = d.result.to_value();
    assert!(d["compliance"].is_null());
    assert!(!d["points"].as_array().unwrap().is_empty());
    let mut input = default.clone();
    input["outputs"] = json!({"compliance": true});
    let t = analysis::run(Kind::Transmissibility, &input, &NoControl).unwrap();
    let r = &t.result.to_value();
    assert_eq!(d["transmissibility"], r["transmissibility"]);
    assert_eq!(d["points"], r["points"]);
    let no_points = json!({"cabin": input["cabin"], "frequencies_hz": default["frequencies_hz"],
                           "outputs": {"points": false}});
    let n = analysis::run(Kind::Transmissibility, &no_points, &NoControl).unwrap();
    assert_eq!(n.result.to_value()["points"], json!([]));
    assert_eq!(
        n.result.to_value()["transmissibility"],
        d["transmissibility"]
    );
    let unknown = json!({"cabin": input["cabin"], "frequencies_hz": default["frequencies_hz"],
                         "outputs": {"mobility": true}});
    assert!(analysis::validate(Kind::Transmissibility, &unknown).is_err());
    assert_eq!(r["frequencies_hz"].as_array().unwrap().len(), 7);
    for key in ["transmissibility", "compliance"] {
        for part in ["magnitude", "phase_deg"] {
            let m = r[key][part].as_array().unwrap();
            assert_eq!(m.len(), 7);
            assert_eq!(m[0].as_array().unwrap().len(), 6);
            assert_eq!(m[0][0].as_array().unwrap().len(), 6);
        }
    }
    let pts = r["points"].as_array().unwrap();
    assert_eq!(pts[0]["magnitude"][3].as_array().unwrap().len(), 3);
    assert_eq!(pts[0]["magnitude"][3][0].as_array().unwrap().len(), 6);
    let t2 = analysis::run(Kind::Transmissibility, &input, &NoControl).unwrap();
    assert_eq!(
        serde_json::to_string(&t).unwrap(),
        serde_json::to_string(&t2).unwrap()
    );
    assert_ne!(t.input_hash, a.input_hash);
    assert!(analysis::validate(Kind::Transmissibility, &input).is_ok());
}

/// An undamped system exactly at resonance has no finite response: the row is null and the
/// report warns, never NaN.
#[test]
fn undamped_resonance_is_reported_not_nan() {
    let (m, kz) = (4000.0, 1e6);
    let cab = four_mount_cabin(m, [3.0, 2.5, 2.4], 1.2, 1.0, 0.0, [3e5, 3e5, kz], json!({}));
    let fz = (4.0 * kz / m).sqrt() / (2.0 * PI);
    let input = json!({"cabin": cab, "frequencies_hz": [1.0, fz, 20.0]});
    let rep = analysis::run(Kind::Transmissibility, &input, &NoControl).unwrap();
    let text = serde_json::to_string(&rep).unwrap();
    assert!(!text.contains("NaN") && !text.contains("inf"));
    let rep_result = rep.result.to_value();
    let singular = rep_result["singular_frequencies_hz"].as_array().unwrap();
    // Exactly singular or so ill-conditioned it overflows: either way reported, not printed.
    if !singular.is_empty() {
        assert!(rep.result.to_value()["transmissibility"]["magnitude"][1].is_null());
        assert!(rep.warnings.iter().any(|w| w.contains("singular")));
    } else {
        assert!(
            rep.result.to_value()["transmissibility"]["magnitude"][1][2][2]
                .as_f64()
                .unwrap()
                > 1e6
        );
    }
    assert!(rep.warnings.iter().any(|w| w.contains("no damping")));
}

/// The hand-written elimination of the hot path against nalgebra's LU on an ill-conditioned
/// complex system (near resonance, light damping). Tolerance 1e-12 relative to the largest
/// entry: both are backward stable with partial pivoting.
#[test]
fn hot_path_solver_matches_nalgebra_lu() {
    let mut v = rotated_cabin(23.0, "tensor", false);
    for mt in v["mounts"].as_array_mut().unwrap() {
        mt["damping_ratio"] = json!(0.01);
        mt["loss_factor"] = json!(0.02);
    }
    let c = cabin(&v);
    let sys = LinearSystem::new(&c).unwrap();
    let fr = modal::analyse(&c)
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz)
        .collect::<Vec<_>>();
    for f in [0.0, 0.3, fr[0], fr[2] * 1.001, fr[5], 25.0, 400.0] {
        let w = 2.0 * PI * f;
        let (k, _) = sys.complex_stiffness(f);
        let a = k - sys.mass.map(|x| Complex::new(w * w * x, 0.0))
            + sys.damping.map(|x| Complex::new(0.0, w * x));
        let b = k + sys.damping.map(|x| Complex::new(0.0, w * x));
        let g_ref = a.lu().try_inverse().unwrap();
        let h_ref = g_ref * b;
        let frf = sys.evaluate(f).unwrap();
        let gs = g_ref.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let hs = h_ref.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(
            (frf.compliance - g_ref)
                .iter()
                .all(|z| z.norm() < 1e-12 * gs),
            "G at {f} Hz"
        );
        assert!(
            (frf.transmissibility - h_ref)
                .iter()
                .all(|z| z.norm() < 1e-12 * hs),
            "H at {f} Hz"
        );
    }
}

/// An NSM as the vertical element (docs/design.md): dynamics use k(0) = k1 − 2 k2 Ls / L
/// in parallel with kz, statics use the main spring k1 alone — so a 1 Hz NSM cabin sits at
/// m g / (4 k1), not at the 248 mm a 1 Hz linear spring would need. Tolerance 1e-12.
#[test]
fn nsm_mount_uses_k0_dynamically_and_k1_statically() {
    let m = 4000.0;
    let k_req = m * (2.0 * PI).powi(2) / 4.0; // per mount, 1 Hz heave
    let k1 = 4.0 * k_req; // main spring: 4× stiffer → static deflection 62 mm
    let l = 0.1;
    let k2 = 2.0e5;
    let ls = (k1 - k_req) * l / (2.0 * k2); // P = (k1 − k_req) L / 2, Ls = P / k2 (thesis §4.1.3)
    let nsm = json!({"main_stiffness_n_per_m": k1, "secondary_stiffness_n_per_m": k2,
                     "bar_length_m": l, "preload_compression_m": ls});
    let c = cabin(&four_mount_cabin(
        m,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        0.0,
        [3e4, 3e4, 0.0],
        json!({"nsm": nsm}),
    ));
    assert!(
        rel(
            c.mounts()[0].nsm.unwrap().stiffness_at_zero_n_per_m(),
            k_req
        ) < 1e-12
    );
    let r = modal::analyse(&c).unwrap();
    let heave = r
        .modes
        .iter()
        .find(|md| md.dominant_dof == "heave")
        .unwrap();
    assert!(
        rel(heave.frequency_hz, 1.0) < 1e-12,
        "{}",
        heave.frequency_hz
    );
    let delta = m * G / (4.0 * k1);
    for mt in &r.mounts {
        assert!(rel(mt.static_deflection_m[2], delta) < 1e-12);
        assert!(rel(mt.static_load_n[2], m * G / 4.0) < 1e-12);
    }
    eprintln!("VALIDATION nsm_mount: heave {:.6} Hz, static deflection {:.2} mm (a linear 1 Hz spring: 248.41 mm)", heave.frequency_hz, delta * 1e3);
    let sys = LinearSystem::new(&c).unwrap();
    let h = sys.evaluate(2.0).unwrap().transmissibility[(2, 2)];
    assert!(crel(h, sdof_transmissibility(2.0, 0.0)) < 1e-9);
}

/// A mechanism (no horizontal stiffness) is bad input for every cabin kind: `validate` (the
/// kind's parse) rejects it, naming the free DOFs, so it never becomes a job.
#[test]
fn every_cabin_kind_rejects_a_mechanism_in_validate() {
    let mut cab = four_mount_cabin(
        4000.0,
        [3.0, 2.5, 2.4],
        1.2,
        1.0,
        -0.9,
        [3e5, 3e5, 1e6],
        json!({}),
    );
    for mt in cab["mounts"].as_array_mut().unwrap() {
        mt["stiffness_n_per_m"] = json!([0.0, 0.0, 1e6]);
    }
    for (kind, input) in [
        (Kind::Modal, json!({"cabin": cab})),
        (
            Kind::Transmissibility,
            json!({"cabin": cab, "frequencies_hz": [1.0, 2.0]}),
        ),
        (
            Kind::NsmSizing,
            json!({"cabin": cab, "target_frequency_hz": 1.0, "allowable_static_deflection_m": 0.01,
                   "secondary_stiffness_n_per_m": 2e4, "stroke_m": 0.02}),
        ),
    ] {
        let e = analysis::validate(kind, &input).unwrap_err();
        assert_eq!(e.errors[0].pointer, "/cabin/mounts", "{kind:?}: {e}");
        let d = &e.errors[0].detail;
        assert!(
            d.contains("mechanism") && d.contains("surge") && d.contains("yaw"),
            "{kind:?}: {d}"
        );
    }
}

/// `transmit` and `translation_columns` (one solve with one or three right-hand sides) equal
/// the columns of `evaluate`'s H (the Gauss–Jordan inverse) on an off-centre cabin with
/// viscous and hysteretic mounts.
#[test]
fn one_solve_equals_the_columns_of_h() {
    let cabin = Cabin::from_json(
        &json!({"mass_kg": 4000.0, "cog_m": [0.1, -0.2, 0.9], "box_m": [3.0, 2.5, 2.4],
            "mounts": [
                {"name": "a", "position_m": [1.2, 1.0, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05},
                {"name": "b", "position_m": [1.2, -1.0, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05},
                {"name": "c", "position_m": [-1.2, 1.0, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "loss_factor": 0.1},
                {"name": "d", "position_m": [-1.2, -1.0, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05}]}),
        "",
    )
    .unwrap();
    let sys = LinearSystem::new(&cabin).unwrap();
    let e = [0.3, -0.2, 1.0, 0.01, 0.02, -0.03].map(|x| Complex::new(x, 0.1 * x));
    for f in [0.3, 2.0, 3.7, 8.0, 40.0] {
        let h = sys.evaluate(f).unwrap().transmissibility;
        let x = sys.transmit(f, &e).unwrap();
        let c = sys.translation_columns(f).unwrap();
        for i in 0..6 {
            let want: Complex<f64> = (0..6).map(|j| h[(i, j)] * e[j]).sum();
            assert!(
                (x[i] - want).norm() < 1e-12 * (1.0 + want.norm()),
                "{f} {i}"
            );
            for (a, col) in c.iter().enumerate() {
                assert!((col[i] - h[(i, a)]).norm() < 1e-12 * (1.0 + h[(i, a)].norm()));
            }
        }
    }
}
