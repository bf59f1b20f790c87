//! The modes' damping ratios by modal projection against the damped eigenproblem (issue 25):
//! the projection is exact for proportional damping, its second-order error estimate bounds
//! the difference otherwise, and the damped eigenproblem runs where the estimate exceeds 1e-6.

use analysis::cabin::Cabin;
use analysis::modal::{self, damping, DampingMethod};
use serde_json::{json, Value};

use crate::support::{bench_cabin, random_cabins};

fn cabin(v: &Value) -> Cabin {
    Cabin::from_json(v, "/cabin").expect("valid cabin")
}

/// ζ of every mode by both methods, and the projection's assessment.
fn both(c: &Cabin) -> ([f64; 6], [f64; 6], damping::Projection, DampingMethod) {
    let m = c.mass_matrix();
    let k = c.stiffness_matrix();
    let sol = modal::solve(&m, &k).unwrap();
    let cm = c.damping_matrix();
    let exact = modal::damping_ratios(&m, &k, &cm, &sol.shapes).map(|z| z.unwrap());
    let p = damping::project(&cm, &sol.shapes, &sol.eigenvalues);
    let (_, d) = modal::mode_damping(&m, &k, &cm, &sol);
    (p.ratios, exact, p, d.method)
}

fn max_diff(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (0..6).map(|r| (a[r] - b[r]).abs()).fold(0.0, f64::max)
}

/// Dashpots proportional to the springs (`C = αK`) and the cabin's classical modal damping
/// make `ΦᵀCΦ` diagonal: the projection is taken and is exact (agrees with the 12×12
/// state-space eigenvalues to 1e-12, rounding of the two eigen-solvers).
#[test]
fn proportional_damping_is_projected_exactly() {
    let prop = bench_cabin(json!({"damping_n_s_per_m": [800.0, 800.0, 2000.0]}));
    let (p, exact, a, method) = both(&prop);
    assert_eq!(method, DampingMethod::ModalProjection);
    assert!(a.non_proportionality < 1e-12, "{}", a.non_proportionality);
    assert!(max_diff(&p, &exact) < 1e-12, "{:e}", max_diff(&p, &exact));

    let mounts: Vec<Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| json!({"name": format!("m{i}"), "position_m": [x, y, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6]}))
        .collect();
    let v = json!({"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
        "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0, "ixy": 50.0, "ixz": -120.0},
        "modal_damping_ratio": 0.04, "mounts": mounts});
    let r = modal::analyse(&cabin(&v)).unwrap();
    assert_eq!(r.damping.method, DampingMethod::ModalProjection);
    for m in &r.modes {
        assert!(
            (m.damping_ratio.unwrap() - 0.04).abs() < 1e-12,
            "{:?}",
            m.damping_ratio
        );
    }
}

/// The projection's acceptance: over 400 random cabins (non-proportional dashpots of every
/// size), wherever it is taken its ratios are within the stated 1e-4 of the damped
/// eigenproblem, and wherever the modes barely mix the true error is within the safety factor
/// of the second-order estimate.
#[test]
fn projection_is_taken_only_within_its_tolerance() {
    let (mut taken, mut worst_taken, mut worst_ratio) = (0, 0.0_f64, 0.0_f64);
    for c in random_cabins(400) {
        let (p, exact, a, method) = both(&c);
        let err = max_diff(&p, &exact);
        let est = a.error_estimate.expect("underdamped cabins");
        if a.mixing <= damping::MIXING_LIMIT && est > 1e-12 {
            worst_ratio = worst_ratio.max(err / est);
            assert!(
                err <= damping::ESTIMATE_SAFETY * est,
                "error {err:e} against estimate {est:e}"
            );
        }
        if method == DampingMethod::ModalProjection {
            taken += 1;
            worst_taken = worst_taken.max(err);
            assert!(err <= damping::PROJECTION_TOLERANCE, "{err:e}");
        }
    }
    println!("VALIDATION modal damping: projection taken for {taken} of 400 random cabins, worst error there {worst_taken:.3e}; worst error/estimate {worst_ratio:.2}");
    assert!(
        taken >= 10,
        "the random set exercises the projection ({taken})"
    );
}

/// Newton's method per mode solves the same damped eigenproblem as the 12×12 state-space
/// eigenvalues: on 400 random cabins it settles for every one and agrees to 1e-10.
#[test]
fn newton_per_mode_matches_the_state_space_eigenvalues() {
    let mut worst = 0.0_f64;
    for c in random_cabins(400) {
        let m = c.mass_matrix();
        let k = c.stiffness_matrix();
        let sol = modal::solve(&m, &k).unwrap();
        let cm = c.damping_matrix();
        let exact = modal::damping_ratios(&m, &k, &cm, &sol.shapes).map(|z| z.unwrap());
        let d = damping::modal_damping(&cm, &sol.shapes);
        let z = damping::newton_ratios(&d, &sol.eigenvalues).expect("Newton settles");
        worst = worst.max(max_diff(&z, &exact));
    }
    println!("VALIDATION modal damping: Newton against the 12x12 eigenvalues, worst {worst:.3e}");
    assert!(worst < 1e-10, "{worst:e}");
}

/// The bench cabin: per-mount ζ = 5 % (c ∝ √k per axis, not proportional) is projected, within
/// 1e-4 of the damped eigenproblem; one mount axis 25× more damped than the others is not,
/// and the damped eigenproblem's ratios are what the result carries.
#[test]
fn the_method_follows_the_damping() {
    let mild = bench_cabin(json!({"damping_ratio": 0.05}));
    let (p, exact, a, method) = both(&mild);
    assert_eq!(method, DampingMethod::ModalProjection);
    let err = max_diff(&p, &exact);
    println!(
        "VALIDATION modal damping: bench cabin kappa {:.3} estimate {:.3e} error {err:.3e}",
        a.non_proportionality,
        a.error_estimate.unwrap()
    );
    assert!(err <= damping::PROJECTION_TOLERANCE);
    let r = modal::analyse(&mild).unwrap();
    assert_eq!(r.damping.method, DampingMethod::ModalProjection);
    assert_eq!(r.damping.projection_error_estimate, a.error_estimate);

    let strong = bench_cabin(json!({"damping_n_s_per_m": [20000.0, 800.0, 2000.0]}));
    let (p, exact, _, method) = both(&strong);
    assert_eq!(method, DampingMethod::DampedEigenproblem);
    assert!(
        max_diff(&p, &exact) > 1e-2,
        "the projection would have been wrong"
    );
    let r = modal::analyse(&strong).unwrap();
    let got: [f64; 6] = std::array::from_fn(|i| r.modes[i].damping_ratio.unwrap());
    assert!(
        max_diff(&got, &exact) < 1e-10,
        "{:e}",
        max_diff(&got, &exact)
    );
}

/// An overdamped mode has no projection estimate and no Newton start: the 12×12 eigenvalues
/// run and the mode's ratio is null (as before the projection arrived).
#[test]
fn an_overdamped_mode_falls_back_to_the_state_space_eigenvalues() {
    let c = bench_cabin(json!({"damping_n_s_per_m": [2e5, 800.0, 2000.0]}));
    let r = modal::analyse(&c).unwrap();
    assert_eq!(r.damping.method, DampingMethod::DampedEigenproblem);
    assert!(r.damping.projection_error_estimate.is_none());
    assert!(r.modes.iter().any(|m| m.damping_ratio.is_none()));
}
