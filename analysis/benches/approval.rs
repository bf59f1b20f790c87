//! The design-approval kinds on the Shanti Sagar XVI example: an `approval_check` with the
//! default 1,000-sample robustness rule (target < 100 ms on one core), and a `response` over
//! 2,000 frequencies at 5 points (target < 10 ms).
//!
//! `cargo bench -p deckvib-analysis --bench approval`

use criterion::{criterion_group, criterion_main, Criterion};
use serde_json::{json, Value};

use analysis::{run, Kind, NoControl};

fn design(name: &str) -> Value {
    let text = match name {
        "rubber" => include_str!("../../examples/shanti-sagar-xvi/design-rubber.json"),
        _ => include_str!("../../examples/shanti-sagar-xvi/design-nsm.json"),
    };
    serde_json::from_str(text).expect("example design parses")
}

/// The rubber cabin with five named points, a deck level on the cutter's blade passing and a
/// measured deck PSD on the 2,000-frequency grid.
fn response_input() -> Value {
    let d = design("rubber");
    let mut cabin = d["cabin"].clone();
    cabin["points"] = json!([
        {"name": "seat", "position_m": [0.5, 0.3, 1.2]},
        {"name": "console", "position_m": [1.5, 0.0, 1.0]},
        {"name": "roof_fp", "position_m": [2.0, 1.75, 2.8]},
        {"name": "roof_as", "position_m": [-2.0, -1.75, 2.8]},
        {"name": "floor", "position_m": [0.0, 0.0, 0.0]}
    ]);
    let mut vessel = d["vessel"].clone();
    vessel["sources"][0]["amplitude"] = json!({"value": 2.0, "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z"});
    let f: Vec<f64> = (0..2000)
        .map(|i| 0.5 * 200f64.powf(i as f64 / 1999.0))
        .collect();
    let v = vec![0.01; f.len()];
    let psd = json!({"name": "deck z", "kind": "measured", "quantity": "velocity", "metric": "psd",
        "unit": "(mm/s)^2/Hz", "direction": "z", "frequency_hz": f, "value": v});
    json!({"cabin": cabin, "vessel": vessel, "spectra": [{"spectrum": psd}]})
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("approval");
    g.sample_size(10);
    let rubber = design("rubber");
    let check_input =
        json!({"cabin": rubber["cabin"], "vessel": rubber["vessel"], "use": rubber["use"]});
    g.bench_function("approval_check_rubber_1000_samples", |b| {
        b.iter(|| run(Kind::ApprovalCheck, &check_input, &NoControl).unwrap())
    });
    let nsm = design("nsm");
    let nsm_input = json!({"cabin": nsm["cabin"], "vessel": nsm["vessel"], "use": nsm["use"]});
    g.bench_function("approval_check_nsm_1000_samples", |b| {
        b.iter(|| run(Kind::ApprovalCheck, &nsm_input, &NoControl).unwrap())
    });
    let resp = response_input();
    g.bench_function("response_2000f_5points", |b| {
        b.iter(|| run(Kind::Response, &resp, &NoControl).unwrap())
    });
    g.finish();
}

criterion_group!(approval, benches);
criterion_main!(approval);
