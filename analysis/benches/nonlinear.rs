//! Time-domain nonlinear transmissibility and NSM sizing (targets):
//! 1 DOF, 200 log-spaced frequencies 0.2–10 Hz × 3 amplitudes × both sweeps under 1 s;
//! 6 DOF heave, 100 frequencies × 3 amplitudes (up-sweep) under 10 s.
//! Run: `cargo bench -p deckvib-analysis --bench nonlinear`. Figures in BENCHMARKS.md.
//!
//! The jobs run through `analysis::run` exactly as the worker calls it (rayon's global pool:
//! curves in parallel; each curve is sequential because every point starts from the previous
//! steady state).

use std::f64::consts::TAU;
use std::hint::black_box;
use std::sync::Arc;

use analysis::nonlinear::time_domain::{
    oscillator_with_damping_ratio, sweep_1dof, sweep_6dof, SweepDirection, TimeDomainOptions,
};
use analysis::{run, Kind, NoControl};
use criterion::{criterion_group, criterion_main, Criterion};
use serde_json::{json, Value};

#[path = "../tests/validation/support.rs"]
mod support;
use support::{box_cabin, nsm_1hz};

fn isolator_job() -> Value {
    let n = nsm_1hz();
    json!({
        "isolator": {"mass_kg": 1000.0, "main_stiffness_n_per_m": n.main_stiffness_n_per_m,
                     "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m,
                     "bar_length_m": 0.3, "preload_compression_m": 0.1},
        "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": 200},
        "sweep": "both"
    })
}

fn cabin_job() -> Value {
    let k_req = TAU * TAU * 1000.0;
    let n = nsm_1hz();
    let nsm = json!({"main_stiffness_n_per_m": n.main_stiffness_n_per_m, "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m, "bar_length_m": 0.3, "preload_compression_m": 0.1});
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [k_req, k_req, 0.0], "damping_ratio": 0.03, "nsm": nsm});
    json!({
        "cabin": {
            "mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
            "mounts": [mount("fwd-port", 1.2, 1.0), mount("fwd-stbd", 1.2, -1.0), mount("aft-port", -1.2, 1.0), mount("aft-stbd", -1.2, -1.0)],
            "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}, {"name": "corner", "position_m": [1.5, 1.25, 2.4]}]
        },
        "base_direction": "heave",
        "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": 100},
        "sweep": "up"
    })
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("nonlinear_time_domain");
    g.sample_size(10);
    let job = isolator_job();
    g.bench_function("1dof_job_200f_x3A_x2sweeps", |b| {
        b.iter(|| run(Kind::NonlinearTransmissibility, black_box(&job), &NoControl).unwrap())
    });
    let osc = oscillator_with_damping_ratio(1000.0, Arc::new(nsm_1hz()), 0.03, 0.285);
    let f: Vec<f64> = (0..200)
        .map(|i| 0.2 * 50f64.powf(i as f64 / 199.0))
        .collect();
    g.bench_function("1dof_one_curve_200f_10mm_up_serial", |b| {
        b.iter(|| {
            sweep_1dof(
                &osc,
                0.01,
                black_box(&f),
                SweepDirection::Up,
                &TimeDomainOptions::default(),
                &NoControl,
            )
            .unwrap()
        })
    });
    // Floquet overhead (target: at most 30 %): the same serial sweeps with and without the
    // multipliers; and the sub-steps' effect on the same 1-DOF curve.
    let no_floquet = TimeDomainOptions {
        floquet: false,
        ..TimeDomainOptions::default()
    };
    let no_substeps = TimeDomainOptions {
        substeps: false,
        ..TimeDomainOptions::default()
    };
    g.bench_function("1dof_one_curve_200f_10mm_up_serial_no_floquet", |b| {
        b.iter(|| {
            sweep_1dof(
                &osc,
                0.01,
                black_box(&f),
                SweepDirection::Up,
                &no_floquet,
                &NoControl,
            )
            .unwrap()
        })
    });
    g.bench_function("1dof_one_curve_200f_10mm_up_serial_no_substeps", |b| {
        b.iter(|| {
            sweep_1dof(
                &osc,
                0.01,
                black_box(&f),
                SweepDirection::Up,
                &no_substeps,
                &NoControl,
            )
            .unwrap()
        })
    });
    let bc = box_cabin();
    let f6: Vec<f64> = (0..100)
        .map(|i| 0.2 * 50f64.powf(i as f64 / 99.0))
        .collect();
    g.bench_function("6dof_box_heave_one_curve_100f_10mm_up_serial", |b| {
        b.iter(|| {
            sweep_6dof(
                &bc.cabin,
                2,
                0.01,
                black_box(&f6),
                SweepDirection::Up,
                &TimeDomainOptions::default(),
                &NoControl,
            )
            .unwrap()
        })
    });
    g.bench_function(
        "6dof_box_heave_one_curve_100f_10mm_up_serial_no_floquet",
        |b| {
            b.iter(|| {
                sweep_6dof(
                    &bc.cabin,
                    2,
                    0.01,
                    black_box(&f6),
                    SweepDirection::Up,
                    &no_floquet,
                    &NoControl,
                )
                .unwrap()
            })
        },
    );
    let job6 = cabin_job();
    g.bench_function("6dof_heave_job_100f_x3A_up", |b| {
        b.iter(|| {
            run(
                Kind::NonlinearTransmissibility,
                black_box(&job6),
                &NoControl,
            )
            .unwrap()
        })
    });
    g.finish();
    let sizing = json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "main_stiffness_n_per_m": 450.0,
                        "bar_length_m": 0.1, "secondary_stiffness_n_per_m": 2000.0, "stroke_m": 0.03});
    c.bench_function("nsm_sizing_report", |b| {
        b.iter(|| run(Kind::NsmSizing, black_box(&sizing), &NoControl).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
