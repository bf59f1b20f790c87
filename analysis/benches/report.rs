//! Presenting and serialising a report (target, docs/design.md: a transmissibility report
//! for 1,000 frequencies and 2 named points is presented and written in under 5 ms), for the
//! default report (H and the points) and the full one (the compliance G too).
//! Run: `cargo bench -p deckvib-analysis --bench report`.
//!
//! The numbers (`result`) are computed once outside the loop; what is timed is what the
//! service does with them: `present_to_json` (summary, warnings and plots, and the report's
//! JSON, `result` written on a second thread meanwhile), and for comparison the same on one
//! thread (`present` then `serde_json::to_vec` of the whole report).

use analysis::kinds::transmissibility::TransmissibilityKind;
use analysis::kinds::AnalysisKind;
use analysis::{Kind, KindResult, NoControl, Report};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use serde_json::{json, Value};

/// The linear bench's 4-mount cabin (damped, coupled: CoG above the mounts) with two points.
fn input() -> serde_json::Value {
    let mounts: Vec<serde_json::Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05, "loss_factor": 0.05})
        })
        .collect();
    json!({"cabin": {"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
                     "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0, "ixy": 50.0, "ixz": -120.0},
                     "mounts": mounts,
                     "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]},
                                {"name": "corner", "position_m": [1.5, 1.25, 2.4]}]},
           "frequencies_hz": {"start": 0.1, "stop": 100.0, "points": 1000}})
}

fn benches(c: &mut Criterion) {
    // The default report (H and the named points) and the full one (the compliance G too).
    let mut full = input();
    full["outputs"] = serde_json::json!({"compliance": true});
    for (variant, raw) in [("default", input()), ("full", full)] {
        report_benches(c, variant, &raw);
    }
}

fn report_benches(c: &mut Criterion, variant: &str, raw: &Value) {
    let parsed = analysis::kinds::parse_input::<TransmissibilityKind>(raw).unwrap();
    let result = TransmissibilityKind::compute(&parsed, &NoControl).unwrap();
    let p = TransmissibilityKind::present(&parsed, &result);
    let mut report = Report {
        kind: Kind::Transmissibility,
        input_hash: analysis::report::input_hash("transmissibility", raw),
        summary: p.summary,
        result: KindResult::Transmissibility(result.clone()),
        plots: p.plots,
        warnings: p.warnings,
    };
    let bytes = serde_json::to_vec(&report).unwrap().len();
    let plot_bytes = serde_json::to_vec(&report.plots).unwrap().len();
    eprintln!("{variant} transmissibility report, 1,000 frequencies, 2 points: {bytes} bytes ({plot_bytes} of them plots)");
    let name = |what: &str| format!("report/transmissibility_1000_freqs_2_points_{variant}_{what}");
    c.bench_function(&name("present_and_to_vec"), |b| {
        b.iter(|| {
            let p = TransmissibilityKind::present(black_box(&parsed), black_box(&result));
            report.summary = p.summary;
            report.plots = p.plots;
            report.warnings = p.warnings;
            black_box(serde_json::to_vec(&report).unwrap())
        })
    });
    // What the worker does: `present_to_json` (the same bytes; `result` written on a second
    // rayon thread while the plots are built). Checked here to be the same text as above.
    assert_eq!(
        analysis::present_to_json::<TransmissibilityKind>(raw, &parsed, &result).json,
        serde_json::to_string(&report).unwrap()
    );
    c.bench_function(&name("present_to_json"), |b| {
        b.iter(|| {
            analysis::present_to_json::<TransmissibilityKind>(
                black_box(raw),
                black_box(&parsed),
                black_box(&result),
            )
        })
    });
    c.bench_function(&name("present_only"), |b| {
        b.iter(|| TransmissibilityKind::present(black_box(&parsed), black_box(&result)))
    });
    c.bench_function(&name("result_to_vec_only"), |b| {
        b.iter(|| serde_json::to_vec(black_box(&report.result)).unwrap())
    });
}

criterion_group!(report, benches);
criterion_main!(report);
