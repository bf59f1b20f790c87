//! H and G by modal superposition of the state-space form against the direct solve (issue
//! 25): the same transfer matrices to 1e-10 of their largest entry at every frequency, on the
//! bench cabin and 400 random ones; the direct solve wherever the model is not
//! frequency-independent and viscous.

use analysis::cabin::Cabin;
use analysis::frf::{FrfMethod, LinearSystem};
use nalgebra::Complex;
use serde_json::{json, Value};

use crate::support::{bench_cabin, random_cabins};

/// `max |x − y| / max |y|` over the 36 entries.
fn normwise(x: &[Complex<f64>], y: &[Complex<f64>]) -> f64 {
    let scale = y.iter().fold(0.0_f64, |a, z| a.max(z.norm()));
    x.iter()
        .zip(y)
        .fold(0.0_f64, |a, (p, q)| a.max((p - q).norm()))
        / scale
}

/// The worst normwise difference of H and G between the two methods over 1,000 log-spaced
/// frequencies from 0.01 to 1,000 Hz and the cabin's undamped natural frequencies.
fn worst_difference(sys: &LinearSystem, cabin: &Cabin) -> f64 {
    let sol = analysis::modal::solve_cabin(cabin, "/cabin").unwrap();
    let naturals = sol.eigenvalues.map(|l| l.sqrt() / std::f64::consts::TAU);
    let grid = (0..1000).map(|i| 0.01 * 1e5_f64.powf(i as f64 / 999.0));
    grid.chain(naturals).fold(0.0_f64, |worst, f| {
        let s = sys.evaluate(f).expect("damped: never singular");
        let d = sys.evaluate_direct(f).expect("damped: never singular");
        worst
            .max(normwise(s.compliance.as_slice(), d.compliance.as_slice()))
            .max(normwise(
                s.transmissibility.as_slice(),
                d.transmissibility.as_slice(),
            ))
    })
}

#[test]
fn superposition_matches_the_direct_solve() {
    let bench = bench_cabin(json!({"damping_ratio": 0.05}));
    let sys = LinearSystem::new(&bench).unwrap();
    assert_eq!(sys.method(), FrfMethod::ModalSuperposition);
    let bench_worst = worst_difference(&sys, &bench);
    let (mut worst, mut superposed) = (0.0_f64, 0);
    for c in random_cabins(400) {
        let sys = LinearSystem::new(&c).unwrap();
        if sys.method() == FrfMethod::ModalSuperposition {
            superposed += 1;
            worst = worst.max(worst_difference(&sys, &c));
        }
    }
    println!("VALIDATION frf superposition: bench cabin {bench_worst:.3e}; {superposed} of 400 random cabins superposed, worst {worst:.3e}");
    assert!(
        bench_worst < 1e-10 && worst < 1e-10,
        "{bench_worst:e} {worst:e}"
    );
    assert!(
        superposed >= 300,
        "the random set exercises the superposition ({superposed})"
    );
}

#[test]
fn models_the_superposition_does_not_hold_for_solve_directly() {
    let hysteretic = bench_cabin(json!({"damping_ratio": 0.05, "loss_factor": 0.05}));
    assert_eq!(
        LinearSystem::new(&hysteretic).unwrap().method(),
        FrfMethod::DirectSolve
    );
    let undamped = bench_cabin(json!({}));
    assert_eq!(
        LinearSystem::new(&undamped).unwrap().method(),
        FrfMethod::DirectSolve
    );
    let overdamped = bench_cabin(json!({"damping_n_s_per_m": [2e5, 800.0, 2000.0]}));
    assert_eq!(
        LinearSystem::new(&overdamped).unwrap().method(),
        FrfMethod::DirectSolve
    );
    let table = json!({"frequencies_hz": [1.0, 10.0], "stiffness_n_per_m": [[4e5, 4e5, 1e6], [5e5, 5e5, 1.2e6]]});
    let mounts: Vec<Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| json!({"name": format!("m{i}"), "position_m": [x, y, 0.0], "dynamic_stiffness": table, "damping_ratio": 0.05}))
        .collect();
    let tabulated = Cabin::from_json(
        &json!({"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2], "reference_frequency_hz": 2.0,
                "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0}, "mounts": mounts}),
        "/cabin",
    )
    .expect("valid cabin");
    assert_eq!(
        LinearSystem::new(&tabulated).unwrap().method(),
        FrfMethod::DirectSolve
    );
}
