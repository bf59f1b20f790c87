//! Continuation speed targets: one full 1-DOF NSM curve over 0.2–10 Hz
//! under 5 ms; a 6-DOF heave curve of the four-mount NSM cabin under 100 ms.
//! Run: `cargo bench -p deckvib-analysis --bench continuation`. Figures in BENCHMARKS.md.

use std::f64::consts::TAU;
use std::hint::black_box;
use std::sync::Arc;

use analysis::nonlinear::continuation::{curve_1dof, curve_6dof, ContinuationOptions};
use analysis::nonlinear::model::{DuffingSpring, Oscillator1};
use criterion::{criterion_group, criterion_main, Criterion};

#[path = "../tests/validation/support.rs"]
mod support;
use support::{box_cabin, TestNsm};

fn bench(c: &mut Criterion) {
    let opts = ContinuationOptions::default();
    let n = TestNsm::thesis_like();
    let osc = Oscillator1 {
        mass_kg: 1000.0,
        damping_n_s_per_m: 2.0 * 0.03 * (1000.0 * n.k0()).sqrt(),
        element: Arc::new(n),
        stroke_limit_m: 0.95 * n.l,
        end_stop: None,
    };
    for a in [0.005, 0.010] {
        let curve = curve_1dof(&osc, a, 0.2, 10.0, &opts);
        let iters: usize = curve.diagnostics.iter().map(|d| d.newton_iterations).sum();
        eprintln!(
            "1-DOF NSM A = {a} m: {:?}, {} points, {} folds, {:.2} Newton iterations per point",
            curve.outcome,
            curve.points.len(),
            curve.folds.len(),
            iters as f64 / curve.points.len() as f64
        );
        c.bench_function(
            &format!("continuation_1dof_nsm_{}mm_0.2-10Hz", a * 1e3),
            |b| b.iter(|| curve_1dof(black_box(&osc), a, 0.2, 10.0, &opts)),
        );
    }
    let duff = Oscillator1 {
        mass_kg: 1000.0,
        damping_n_s_per_m: 2.0 * 0.02 * (1000.0 * TAU * TAU * 1000.0_f64).sqrt(),
        element: Arc::new(DuffingSpring {
            linear_stiffness_n_per_m: TAU * TAU * 1000.0,
            cubic_stiffness_n_per_m3: 1.0e6,
        }),
        stroke_limit_m: 10.0,
        end_stop: None,
    };
    let o = ContinuationOptions {
        stability: false,
        ..opts.clone()
    };
    c.bench_function("continuation_1dof_nsm_10mm_0.2-10Hz_no_stability", |b| {
        b.iter(|| curve_1dof(black_box(&osc), 0.010, 0.2, 10.0, &o))
    });
    c.bench_function("continuation_1dof_duffing_0.2-10Hz", |b| {
        b.iter(|| curve_1dof(black_box(&duff), 0.01, 0.2, 10.0, &opts))
    });
    // The tests' cabin without its named points: the bench times the curve itself.
    let mut cab = box_cabin().cabin;
    cab.points.clear();
    let curve = curve_6dof(&cab, 2, 0.005, 0.2, 10.0, &opts);
    eprintln!(
        "6-DOF heave A = 5 mm: {:?}, {} points, {} folds",
        curve.outcome,
        curve.points.len(),
        curve.folds.len()
    );
    let mut g = c.benchmark_group("continuation_6dof");
    g.sample_size(20);
    g.bench_function("heave_5mm_0.2-10Hz", |b| {
        b.iter(|| curve_6dof(black_box(&cab), 2, 0.005, 0.2, 10.0, &opts))
    });
    let curve10 = curve_6dof(&cab, 2, 0.010, 0.2, 10.0, &opts);
    eprintln!(
        "6-DOF heave A = 10 mm: {:?}, {} points, {} folds, {} bifurcations",
        curve10.outcome,
        curve10.points.len(),
        curve10.folds.len(),
        curve10.bifurcations.len()
    );
    g.bench_function("heave_10mm_0.2-10Hz", |b| {
        b.iter(|| curve_6dof(black_box(&cab), 2, 0.010, 0.2, 10.0, &opts))
    });
    g.bench_function("heave_5mm_0.2-10Hz_no_stability", |b| {
        let o = ContinuationOptions {
            stability: false,
            ..opts.clone()
        };
        b.iter(|| curve_6dof(black_box(&cab), 2, 0.005, 0.2, 10.0, &o))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
