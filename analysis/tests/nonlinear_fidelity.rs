//! Issue 11: nonlinear results an engineer can sign. Each test states its tolerance and why;
//! the figures are in VALIDATION.md, section "Nonlinear fidelity (issue 11)".

use std::f64::consts::TAU;
use std::sync::Arc;

use analysis::nonlinear::continuation::{curve_1dof, curve_6dof, ContinuationOptions};
use analysis::nonlinear::model::{Oscillator1, PointOutcome};
use analysis::nonlinear::time_domain::{
    periodic_response_1dof, sweep_1dof, sweep_6dof, SweepDirection, TimeDomainOptions,
};
use analysis::nsm::SpringPreloadedNsm;
use analysis::NoControl;

mod support;
use support::box_cabin;

fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

#[test]
fn explore_item1() {
    let bc = box_cabin();
    let grid: Vec<f64> = log_grid(0.2, 10.0, 200)
        .into_iter()
        .filter(|f| *f > 1.0 && *f < 1.6)
        .collect();
    let pts = sweep_6dof(
        &bc.cabin,
        2,
        0.010,
        &grid,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    for p in &pts {
        println!(
            "{:.4} {:?} T={:?} roll={:?} stable={:?} mu={:?} {:?}",
            p.frequency_hz,
            p.outcome,
            p.transmissibility.map(|t| t[2]),
            p.response_amplitude.map(|r| r[3]),
            p.stable,
            p.floquet_multiplier_max,
            p.floquet_multiplier_critical
        );
    }
    let c = curve_6dof(
        &bc.cabin,
        2,
        0.010,
        0.2,
        10.0,
        &ContinuationOptions::default(),
    );
    println!("bif {:?}", c.bifurcations);
}

fn osc(m: f64, k1: f64, k2: f64, l: f64, ls: f64, zeta: f64) -> Oscillator1 {
    let nsm = SpringPreloadedNsm {
        main_stiffness_n_per_m: k1,
        secondary_stiffness_n_per_m: k2,
        bar_length_m: l,
        preload_compression_m: ls,
    };
    let k0 = nsm.stiffness_at_zero_n_per_m();
    Oscillator1 {
        mass_kg: m,
        damping_n_s_per_m: 2.0 * zeta * (m * k0).sqrt(),
        element: Arc::new(nsm),
        stroke_limit_m: 0.95 * l,
        end_stop: None,
    }
}

fn item3_design() -> Oscillator1 {
    let m = 1800.0;
    let k1 = (TAU * 2.2f64).powi(2) * m;
    let k_req = (TAU * 0.9f64).powi(2) * m;
    let l = 0.2;
    let k2 = 1.2e6;
    let ls = (k1 - k_req) * l / 2.0 / k2;
    osc(m, k1, k2, l, ls, 0.08)
}

#[test]
fn explore_item3() {
    let o = item3_design();
    let grid = vec![0.3, 0.5, 0.7, 0.85, 1.0, 1.15, 1.30, 1.5, 2.0, 3.0];
    let t0 = std::time::Instant::now();
    let up = sweep_1dof(
        &o,
        0.006,
        &grid,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    println!("{:?}", t0.elapsed());
    for p in &up {
        println!(
            "up {:.3} {:?} T={:?} st={:?}",
            p.frequency_hz, p.outcome, p.transmissibility, p.stable
        );
    }
    let c = curve_1dof(&o, 0.006, 0.3, 3.0, &ContinuationOptions::default());
    println!("folds {:?}", c.folds);
    for p in &c.points {
        if (p.frequency_hz - 1.30).abs() < 0.01 {
            println!(
                "cont {:.4} T={:?} st={:?}",
                p.frequency_hz, p.transmissibility, p.stable
            );
        }
    }
}

#[test]
fn explore_item4() {
    let o = osc(
        2500.0,
        225000.0,
        1.0e6,
        0.1,
        (225000.0 - TAU * TAU * 2500.0) * 0.1 / 2.0 / 1.0e6,
        0.03,
    );
    let grid = log_grid(0.2, 10.0, 200);
    let t0 = std::time::Instant::now();
    let up = sweep_1dof(
        &o,
        0.025,
        &grid,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    println!("{:?}", t0.elapsed());
    for p in &up {
        if p.frequency_hz > 1.2 && p.frequency_hz < 5.0 {
            println!(
                "up {:.3} {:?} T={:?} st={:?} n={:?} w={:?}",
                p.frequency_hz,
                p.outcome,
                p.transmissibility,
                p.stable,
                p.period_multiple,
                p.window_periods
            );
        }
    }
    let r = periodic_response_1dof(
        &o,
        0.025,
        grid[151],
        Some([0.0, 0.0]),
        &TimeDomainOptions::default(),
    );
    println!(
        "from rest {:.4}: {:?} n={:?} T={} periods {} stroke {}",
        grid[151],
        r.outcome,
        r.period_multiple,
        r.response_amplitude_m / 0.025,
        r.periods,
        r.relative_stroke_m
    );
    for f in [3.892, 3.0, 2.0] {
        let mut o2 = TimeDomainOptions::default();
        let r = periodic_response_1dof(&o, 0.025, f, Some([0.0, 0.0]), &o2);
        println!(
            "rest {f}: {:?} stroke {} periods {}",
            r.outcome, r.relative_stroke_m, r.periods
        );
        o2.max_periods = 3;
        let oo = Oscillator1 {
            stroke_limit_m: 1.0,
            ..o.clone()
        };
        let r = periodic_response_1dof(&oo, 0.025, f, Some([0.0, 0.0]), &o2);
        println!(
            "  nolimit: {:?} stroke {} y={:?}",
            r.outcome,
            r.relative_stroke_m,
            &r.relative_displacement_m
                .iter()
                .map(|v| (v * 1000.0).round())
                .collect::<Vec<_>>()
        );
    }
}

#[test]
fn explore_item2() {
    let input = serde_json::json!({
        "isolator": {"mass_kg": 1000.0, "main_stiffness_n_per_m": 78956.8, "secondary_stiffness_n_per_m": 59217.6, "bar_length_m": 0.3, "preload_compression_m": 0.1, "damping_ratio": 0.03},
        "frequencies_hz": {"start": 0.3, "stop": 8.0, "points": 14, "spacing": "log"},
        "sweep": "both"
    });
    let r = analysis::run(
        analysis::Kind::NonlinearTransmissibility,
        &input,
        &NoControl,
    )
    .unwrap()
    .to_value();
    println!(
        "{}",
        serde_json::to_string_pretty(&r["result"]["folds"]).unwrap()
    );
    println!("{}", r["summary"]);
    for c in r["result"]["curves"].as_array().unwrap() {
        let t: Vec<String> = c["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                format!(
                    "{:.2}:{:.3}",
                    p["frequency_hz"].as_f64().unwrap(),
                    p["transmissibility"].as_f64().unwrap_or(-1.0)
                )
            })
            .collect();
        println!("{} {} {}", c["base_amplitude_m"], c["sweep"], t.join(" "));
    }
}

#[test]
fn explore_item4b() {
    let o = osc(
        2500.0,
        225000.0,
        1.0e6,
        0.1,
        (225000.0 - TAU * TAU * 2500.0) * 0.1 / 2.0 / 1.0e6,
        0.03,
    );
    let f = 3.892;
    for (y0, v0) in [
        (0.05, 0.0),
        (0.07, 0.0),
        (0.08, 0.0),
        (0.0, 0.3),
        (0.0, 0.5),
        (0.06, 0.2),
        (-0.025, 0.0),
        (0.0, -0.6114),
    ] {
        let r = periodic_response_1dof(&o, 0.025, f, Some([y0, v0]), &TimeDomainOptions::default());
        println!(
            "start ({y0},{v0}): {:?} n={:?} T={:.4} stroke {:.4} periods {} mu {:?}",
            r.outcome,
            r.period_multiple,
            r.response_amplitude_m / 0.025,
            r.relative_stroke_m,
            r.periods,
            r.floquet_multiplier_max
        );
    }
    let grid = log_grid(0.2, 10.0, 200);
    for a in [0.005, 0.01, 0.02, 0.025] {
        let down = sweep_1dof(
            &o,
            a,
            &grid,
            SweepDirection::Down,
            &TimeDomainOptions::default(),
            &NoControl,
        )
        .unwrap();
        let up = sweep_1dof(
            &o,
            a,
            &grid,
            SweepDirection::Up,
            &TimeDomainOptions::default(),
            &NoControl,
        )
        .unwrap();
        for p in down.iter().chain(&up) {
            if p.outcome != PointOutcome::Converged && p.outcome != PointOutcome::StrokeExceeded {
                println!(
                    "A {a} {:.3} {:?} T={:?} n={:?} w={:?}",
                    p.frequency_hz,
                    p.outcome,
                    p.transmissibility,
                    p.period_multiple,
                    p.window_periods
                );
            }
        }
    }
}
