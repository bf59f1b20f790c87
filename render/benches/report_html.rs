//! `report.html` of a transmissibility report with 1,000 frequencies and 2 named points
//! (target: < 50 ms). `render` is the page from the typed report; `from_stored_text`
//! is what the server does per request: read the stored JSON text back typed, then render.

use analysis::{Kind, NoControl};
use criterion::{criterion_group, criterion_main, Criterion};
use serde_json::json;

fn input() -> serde_json::Value {
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05});
    json!({
        "cabin": {"name": "bench cabin", "mass_kg": 4000.0, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
            "mounts": [mount("fl", 1.2, 1.0), mount("fr", 1.2, -1.0), mount("al", -1.2, 1.0), mount("ar", -1.2, -1.0)],
            "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}, {"name": "bunk", "position_m": [-1.0, 0.8, 0.6]}]},
        "frequencies_hz": {"start": 0.5, "stop": 50.0, "points": 1000, "spacing": "log"}
    })
}

fn bench(c: &mut Criterion) {
    let input = input();
    let report = analysis::run(Kind::Transmissibility, &input, &NoControl).unwrap();
    let stored = serde_json::to_string(&report).unwrap();
    let meta = render::JobMeta {
        job_id: "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11".into(),
        ..Default::default()
    };
    let html = render::report_html(&meta, &input, &report);
    eprintln!(
        "report JSON {} bytes, report.html {} bytes",
        stored.len(),
        html.len()
    );
    let mut g = c.benchmark_group("report_html");
    g.sample_size(20);
    g.bench_function("transmissibility_1000f_2pt/render", |b| {
        b.iter(|| render::report_html(&meta, &input, &report))
    });
    g.bench_function("transmissibility_1000f_2pt/from_stored_text", |b| {
        b.iter(|| {
            let r = render::report_from_str(&stored).unwrap();
            render::report_html(&meta, &input, &r)
        })
    });
    g.bench_function("transmissibility_1000f_2pt/read_back_only", |b| {
        b.iter(|| render::report_from_str(&stored).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
