//! Spectrum sampling (target: any spectrum on 10,000 frequencies under 1 ms in the library).

use analysis::spectra::{moments, Normalisation, Quantity, SeaState, Spectrum};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use serde_json::{json, Value};

/// A vessel response on a JONSWAP sea state: an RAO table of `nf` frequencies (0.03–0.5 Hz)
/// × `nh` headings (0–360°), all six DOFs non-zero, sampled 12 m off its reference point.
fn vessel_response(nf: usize, nh: usize) -> Spectrum {
    let fs: Vec<f64> = (0..nf)
        .map(|i| 0.03 + 0.47 * i as f64 / (nf - 1) as f64)
        .collect();
    let hs: Vec<f64> = (0..nh).map(|h| 360.0 * h as f64 / nh as f64).collect();
    let dof = |k: usize| {
        let a: Vec<Vec<f64>> = (0..nh)
            .map(|h| {
                (0..nf)
                    .map(|i| 0.2 + 0.01 * ((k + h + i) % 17) as f64)
                    .collect()
            })
            .collect();
        let p: Vec<Vec<f64>> = (0..nh)
            .map(|h| {
                (0..nf)
                    .map(|i| -180.0 + 7.0 * ((3 * k + h + i) % 50) as f64)
                    .collect()
            })
            .collect();
        json!({"amplitude": a, "phase_deg": p})
    };
    let mut rao =
        json!({"reference_point_m": [0.0, 0.0, 0.0], "frequencies_hz": fs, "headings_deg": hs});
    for (k, name) in ["surge", "sway", "heave", "roll", "pitch", "yaw"]
        .iter()
        .enumerate()
    {
        rao[*name] = dof(k);
    }
    let body: Value = json!({"kind": "vessel_response", "heading_deg": 150.0,
        "position_m": [-12.0, 4.0, 6.0], "rao": rao,
        "sea_state": {"kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0, "gamma": 3.3}});
    Spectrum::from_json(&body, "").unwrap()
}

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
    // Spectrum::samples, what `GET /spectra/{id}/samples` calls, on 10,000 frequencies
    // inside the tables' range (target < 1 ms for any spectrum).
    let fv: Vec<f64> = (0..10_000)
        .map(|i| 0.03 + 0.47 * i as f64 / 9_999.0)
        .collect();
    let jonswap = Spectrum::Sea(sea);
    g.bench_function("samples_jonswap_10000_freqs", |b| {
        b.iter(|| jonswap.samples(black_box(&fv), Some(Quantity::Acceleration), None))
    });
    for (nf, nh) in [(3, 2), (40, 12)] {
        let vr = vessel_response(nf, nh);
        for (dof, name) in [(2, "heave"), (3, "roll")] {
            g.bench_function(
                format!("samples_vessel_response_{nf}x{nh}_{name}_10000_freqs"),
                |b| b.iter(|| vr.samples(black_box(&fv), None, Some(dof))),
            );
        }
    }
    let measured = Spectrum::from_json(
        &json!({"kind": "measured", "quantity": "acceleration", "metric": "psd", "unit": "(m/s^2)^2/Hz",
            "direction": "z", "frequency_hz": (1..=2000).map(|i| 0.25 * i as f64).collect::<Vec<_>>(),
            "value": (1..=2000).map(|i| 1e-4 / i as f64).collect::<Vec<_>>()}),
        "",
    )
    .unwrap();
    let fm: Vec<f64> = (0..10_000)
        .map(|i| 0.25 + 499.75 * i as f64 / 9_999.0)
        .collect();
    g.bench_function("samples_measured_psd_2000_lines_10000_freqs", |b| {
        b.iter(|| measured.samples(black_box(&fm), Some(Quantity::Velocity), None))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
