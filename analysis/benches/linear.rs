//! Hot paths of the linear model (targets: modal < 5 µs for a 4-mount cabin;
//! transmissibility + compliance at 1,000 frequencies < 1 ms).
//! Run: `cargo bench -p deckvib-analysis --bench linear`.

use analysis::cabin::Cabin;
use analysis::frf::LinearSystem;
use analysis::{modal, NoControl};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use serde_json::json;

fn cabin() -> Cabin {
    cabin_with(json!({"damping_ratio": 0.05, "loss_factor": 0.05}))
}

/// The bench cabin with the mount damping fields `damping` (hysteretic + viscous in `cabin`;
/// viscous only for the superposition benches).
fn cabin_with(damping: serde_json::Value) -> Cabin {
    let mounts: Vec<_> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            let mut m = json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                               "stiffness_n_per_m": [4e5, 4e5, 1e6]});
            for (k, v) in damping.as_object().unwrap() {
                m[k] = v.clone();
            }
            m
        })
        .collect();
    let v = json!({"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
                   "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0, "ixy": 50.0, "ixz": -120.0},
                   "mounts": mounts,
                   "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]},
                              {"name": "corner", "position_m": [1.5, 1.25, 2.4]}]});
    Cabin::from_json(&v, "/cabin").unwrap()
}

fn grid(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| 0.1 * (1000.0_f64).powf(i as f64 / (n - 1) as f64))
        .collect()
}

fn benches(c: &mut Criterion) {
    let cab = cabin();
    c.bench_function("modal/eigen_only_4_mounts", |b| {
        let m = cab.mass_matrix();
        let k = cab.stiffness_matrix();
        b.iter(|| modal::solve(black_box(&m), black_box(&k)).unwrap())
    });
    {
        let (m, k, cm) = (
            cab.mass_matrix(),
            cab.stiffness_matrix(),
            cab.damping_matrix(),
        );
        let sol = modal::solve(&m, &k).unwrap();
        c.bench_function("modal/damping_projection_4_mounts", |b| {
            b.iter(|| modal::damping::project(black_box(&cm), &sol.shapes, &sol.eigenvalues))
        });
        let d = modal::damping::modal_damping(&cm, &sol.shapes);
        c.bench_function("modal/damping_newton_4_mounts", |b| {
            b.iter(|| modal::damping::newton_ratios(black_box(&d), &sol.eigenvalues))
        });
        c.bench_function("modal/damping_state_space_eigenvalues_4_mounts", |b| {
            b.iter(|| modal::damping_ratios(&m, &k, black_box(&cm), &sol.shapes))
        });
        c.bench_function("modal/statics_4_mounts", |b| {
            b.iter(|| modal::statics_with_cog(black_box(&cab)).unwrap())
        });
    }
    c.bench_function("modal/full_result_4_mounts", |b| {
        b.iter(|| modal::analyse(black_box(&cab)).unwrap())
    });
    // What a modal job's worker does with its input: parse, analyse, present, write the JSON.
    let modal_input = json!({"cabin": cabin_spec()});
    c.bench_function("modal/report_json_4_mounts", |b| {
        b.iter(|| {
            analysis::run_json(analysis::Kind::Modal, black_box(&modal_input), &NoControl).unwrap()
        })
    });

    let freqs = grid(1000);
    let sys = LinearSystem::new(&cab).unwrap();
    let mut out = Vec::with_capacity(1000);
    c.bench_function("frf/h_and_g_1000_freqs", |b| {
        b.iter(|| {
            sys.sweep(black_box(&freqs), &mut out, &NoControl).unwrap();
            black_box(&out);
        })
    });
    // A frequency-independent viscous model: modal superposition, and the direct solve on it.
    let viscous_cabin = cabin_with(json!({"damping_ratio": 0.05}));
    let viscous = LinearSystem::new(&viscous_cabin).unwrap();
    assert_eq!(
        viscous.method(),
        analysis::frf::FrfMethod::ModalSuperposition
    );
    c.bench_function("frf/h_and_g_1000_freqs_viscous_superposition", |b| {
        b.iter(|| {
            viscous
                .sweep(black_box(&freqs), &mut out, &NoControl)
                .unwrap();
            black_box(&out);
        })
    });
    c.bench_function("frf/h_and_g_1000_freqs_viscous_direct", |b| {
        b.iter(|| {
            out.clear();
            out.extend(
                black_box(&freqs)
                    .iter()
                    .map(|&f| viscous.evaluate_direct(f)),
            );
            black_box(&out);
        })
    });
    c.bench_function("frf/superposition_setup_4_mounts", |b| {
        b.iter(|| {
            LinearSystem::new(black_box(&cabin_with(json!({"damping_ratio": 0.05})))).unwrap()
        })
    });
    // Baseline for the hand-written elimination: nalgebra's LU inverse and G·B, same arithmetic.
    c.bench_function("frf/h_and_g_1000_freqs_nalgebra_lu_baseline", |b| {
        use analysis::frf::CMat6;
        use nalgebra::Complex;
        b.iter(|| {
            let mut acc = Complex::new(0.0, 0.0);
            for &f in black_box(&freqs) {
                let w = 2.0 * std::f64::consts::PI * f;
                let (k, _) = sys.complex_stiffness(f);
                let a: CMat6 = k - sys.mass.map(|x| Complex::new(w * w * x, 0.0))
                    + sys.damping.map(|x| Complex::new(0.0, w * x));
                let bm: CMat6 = k + sys.damping.map(|x| Complex::new(0.0, w * x));
                let g = a.lu().try_inverse().unwrap();
                let h = g * bm;
                acc += h[(2, 2)] + g[(2, 2)];
            }
            acc
        })
    });
    // The default result (H and the points) and the full one (G too: its magnitudes and
    // phases, 36,000 atan2 and hypot more).
    for (name, outputs) in [
        (
            "frf/default_result_1000_freqs_2_points",
            analysis::frf::TransmissibilityOutputs::default(),
        ),
        (
            "frf/full_result_1000_freqs_2_points",
            analysis::frf::TransmissibilityOutputs::ALL,
        ),
    ] {
        c.bench_function(name, |b| {
            b.iter(|| {
                analysis::frf::analyse(black_box(&cab), black_box(&freqs), outputs, &NoControl)
                    .unwrap()
            })
        });
    }
    let input = json!({"cabin": cabin_spec(), "frequencies_hz": {"start": 0.1, "stop": 100.0, "points": 1000}});
    c.bench_function("frf/report_json_1000_freqs", |b| {
        b.iter(|| {
            analysis::run(
                analysis::Kind::Transmissibility,
                black_box(&input),
                &NoControl,
            )
            .unwrap()
        })
    });
}

fn cabin_spec() -> serde_json::Value {
    let mounts: Vec<serde_json::Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05})
        })
        .collect();
    json!({"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
           "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0, "ixy": 50.0, "ixz": -120.0},
           "mounts": mounts,
           "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]})
}

criterion_group!(linear, benches);
criterion_main!(linear);
