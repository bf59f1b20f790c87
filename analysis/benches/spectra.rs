//! Spectrum sampling (target: any spectrum on 10,000 frequencies under 1 ms in the library).

use analysis::spectra::{moments, Normalisation, SeaState};
use criterion::{black_box, criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let f: Vec<f64> = (0..10_000).map(|i| 0.01 * 1.0005f64.powi(i)).collect();
    let sea = SeaState::jonswap(2.0, 10.0, Some(3.3), 0.07, 0.09, Normalisation::Integral).unwrap();
    let mut out = vec![0.0; f.len()];
    let mut g = c.benchmark_group("spectra");
    g.bench_function("jonswap_psd_10000_freqs", |b| {
        b.iter(|| {
            for (o, x) in out.iter_mut().zip(&f) {
                *o = sea.s_hz(*x);
            }
            black_box(&out);
        })
    });
    g.bench_function("jonswap_integral_normalisation_setup", |b| {
        b.iter(|| {
            SeaState::jonswap(
                black_box(2.0),
                10.0,
                Some(3.3),
                0.07,
                0.09,
                Normalisation::Integral,
            )
        })
    });
    let s: Vec<f64> = f.iter().map(|x| sea.s_hz(*x)).collect();
    g.bench_function("moments_10000_samples", |b| {
        b.iter(|| moments(black_box(&f), black_box(&s), 0.0, 1.0))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
