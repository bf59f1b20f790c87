use std::sync::Arc;

use analysis::nonlinear::model::*;
use analysis::nonlinear::time_domain::*;
use analysis::nsm::SpringPreloadedNsm;
use analysis::NoControl;

fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64)).collect()
}

#[test]
fn experiment() {
    let nsm = SpringPreloadedNsm { main_stiffness_n_per_m: 450.0, secondary_stiffness_n_per_m: 2000.0, bar_length_m: 0.1, preload_compression_m: (450.0 - 197.392088) * 0.1 / 2.0 / 2000.0 };
    let osc = oscillator_with_damping_ratio(5.0, Arc::new(nsm), 0.03, 0.095);
    let f = log_grid(0.2, 10.0, 200);
    for a in [0.005, 0.010, 0.025] {
        for dir in [SweepDirection::Up, SweepDirection::Down] {
            let t = std::time::Instant::now();
            let pts = sweep_1dof(&osc, a, &f, dir, &TimeDomainOptions::default(), &NoControl).unwrap();
            let el = t.elapsed();
            let nc = pts.iter().filter(|p| p.outcome == PointOutcome::NotConverged).count();
            let se = pts.iter().filter(|p| p.outcome == PointOutcome::StrokeExceeded).count();
            let (mut pk, mut fk) = (0.0, 0.0);
            for p in &pts { if let Some(t) = p.transmissibility { if t > pk { pk = t; fk = p.frequency_hz; } } }
            println!("A={a} {dir:?}: {el:?} notconv={nc} stroke={se} peak T={pk:.3} at {fk:.3} Hz");
        }
    }
}

#[test]
fn diag() {
    let nsm = SpringPreloadedNsm { main_stiffness_n_per_m: 450.0, secondary_stiffness_n_per_m: 2000.0, bar_length_m: 0.1, preload_compression_m: (450.0 - 197.392088) * 0.1 / 2.0 / 2000.0 };
    let osc = oscillator_with_damping_ratio(5.0, Arc::new(nsm), 0.03, 0.095);
    let f = log_grid(0.2, 10.0, 200);
    let pts = sweep_1dof(&osc, 0.01, &f, SweepDirection::Up, &TimeDomainOptions::default(), &NoControl).unwrap();
    let i = pts.iter().position(|p| p.outcome == PointOutcome::NotConverged).unwrap();
    // rerun from previous state: approximate by start None
    let prev = &pts[i - 1];
    println!("first nc at {} Hz, prev T={:?}", f[i], prev.transmissibility);
    let r = periodic_response_1dof(&osc, 0.01, f[i], None, &TimeDomainOptions::default());
    println!("{:?} periods {} steps {} peak {}", r.outcome, r.periods, r.steps, r.response_amplitude_m);
    let d = &r.period_changes_m;
    for k in (0..d.len()).step_by((d.len() / 40).max(1)) { print!("{:.2e} ", d[k]); }
    println!();
    for p in &pts[i-3..i+5] { println!("{:.3} {:?} {:?} {:?}", p.frequency_hz, p.outcome, p.transmissibility, p.relative_stroke_m); }
}
