//! Cross-method check: continuation (harmonic balance + arclength) against the
//! time-domain sweeps, on the same NSM isolator, within 1 % on the stable branches
//! away from the folds. Up and down sweeps sit on different stable branches inside the
//! hysteresis band; each sweep point is matched to the stable continuation branch closest
//! to it at its frequency.

use std::f64::consts::TAU;
use std::sync::Arc;

use analysis::nonlinear::continuation::{
    curve_1dof, ContinuationCurve, ContinuationOptions, CurveOutcome,
};
use analysis::nonlinear::model::{Oscillator1, PointOutcome};
use analysis::nonlinear::time_domain::{sweep_1dof, SweepDirection, TimeDomainOptions};
use analysis::nsm::SpringPreloadedNsm;
use analysis::NoControl;

/// 1 Hz on 1000 kg, k1 = 2 k_req, L = 0.3 m, Ls = 0.1 m (thesis §4.1.3 sizing), 3 % damping.
fn oscillator() -> Oscillator1 {
    let k_req = TAU * TAU * 1000.0;
    let (l, ls) = (0.3, 0.1);
    let nsm = SpringPreloadedNsm {
        main_stiffness_n_per_m: 2.0 * k_req,
        secondary_stiffness_n_per_m: k_req * l / 2.0 / ls,
        bar_length_m: l,
        preload_compression_m: ls,
    };
    Oscillator1 {
        mass_kg: 1000.0,
        damping_n_s_per_m: 2.0 * 0.03 * (1000.0 * k_req).sqrt(),
        element: Arc::new(nsm),
        stroke_limit_m: 0.95 * l,
        end_stop: None,
    }
}

/// Transmissibilities of every stable continuation segment bracketing `f_hz`, linearly
/// interpolated (the dense options keep that interpolation error near 1e-4).
fn stable_values_at(curve: &ContinuationCurve, f_hz: f64) -> Vec<f64> {
    curve
        .points
        .windows(2)
        .filter_map(|w| {
            let (p, q) = (&w[0], &w[1]);
            if p.stable != Some(true) || q.stable != Some(true) {
                return None;
            }
            let (fa, fb) = (
                p.frequency_hz.min(q.frequency_hz),
                p.frequency_hz.max(q.frequency_hz),
            );
            if f_hz < fa || f_hz > fb || fb == fa {
                return None;
            }
            let s = (f_hz - p.frequency_hz) / (q.frequency_hz - p.frequency_hz);
            Some(p.transmissibility? * (1.0 - s) + q.transmissibility? * s)
        })
        .collect()
}

#[test]
fn continuation_and_time_domain_agree_on_stable_branches() {
    let osc = oscillator();
    let a = 0.01;
    let opts = ContinuationOptions {
        max_log_frequency_step: 0.005,
        max_step: 0.05,
        ..ContinuationOptions::default()
    };
    let curve = curve_1dof(&osc, a, 0.2, 10.0, &opts);
    assert_eq!(curve.outcome, CurveOutcome::Completed);
    assert_eq!(curve.folds.len(), 2);
    let (f_down, f_up) = (curve.folds[0].frequency_hz, curve.folds[1].frequency_hz);
    // Frequencies across the resonance and the hysteresis band, plus the isolation tail.
    let mut freqs: Vec<f64> = (0..36)
        .map(|i| 0.5 + 0.05 * i as f64)
        .chain([3.0, 5.0, 8.0])
        .collect();
    freqs.extend((0..14).map(|i| 1.105 + 0.01 * i as f64));
    freqs.sort_by(f64::total_cmp);
    let td = TimeDomainOptions::default();
    let mut worst = 0.0_f64;
    let mut compared = 0;
    let mut in_band = [0usize; 2];
    for (k, dir) in [SweepDirection::Up, SweepDirection::Down]
        .into_iter()
        .enumerate()
    {
        let pts = sweep_1dof(&osc, a, &freqs, dir, &td, &NoControl).expect("time-domain sweep");
        for p in pts {
            if p.outcome != PointOutcome::Converged {
                continue;
            }
            let f = p.frequency_hz;
            // Away from the folds: 3 % in frequency, where the slow approach to the saddle-node
            // makes both methods' "steady state" ill-conditioned.
            if (f / f_down - 1.0).abs() < 0.03 || (f / f_up - 1.0).abs() < 0.03 {
                continue;
            }
            let t_td = p.transmissibility.unwrap();
            let cands = stable_values_at(&curve, f);
            let best = cands
                .iter()
                .map(|t| (t - t_td).abs() / t)
                .fold(f64::INFINITY, f64::min);
            assert!(
                best.is_finite(),
                "{dir:?} {f} Hz: no stable continuation branch"
            );
            if cands.len() > 1 {
                // Inside the band the up-sweep must sit on the upper (resonant) branch and
                // the down-sweep on the lower one.
                in_band[k] += 1;
                let hi = cands.iter().copied().fold(f64::MIN, f64::max);
                let lo = cands.iter().copied().fold(f64::MAX, f64::min);
                let on_upper = (t_td - hi).abs() < (t_td - lo).abs();
                assert_eq!(
                    on_upper,
                    dir == SweepDirection::Up,
                    "{dir:?} at {f} Hz: T {t_td}, branches {cands:?}"
                );
            }
            worst = worst.max(best);
            compared += 1;
        }
    }
    println!(
        "folds {f_up:.4}/{f_down:.4} Hz; {compared} time-domain points compared ({} up, {} down inside the hysteresis band); worst relative difference {worst:.2e}",
        in_band[0], in_band[1]
    );
    assert!(
        in_band[0] > 0 && in_band[1] > 0,
        "both sweeps must cross the two-branch band"
    );
    assert!(worst < 0.01);
}

/// 25 mm: the up-branch runs out of stroke (continuation ends it there); the down-sweep of
/// the time domain stays on the isolation branch, which the continuation's return branch
/// (traced from f_stop down) gives. Same 1 % away from the fold and the stroke stop.
#[test]
fn stroke_limited_curve_return_branch_matches_the_down_sweep() {
    let osc = oscillator();
    let a = 0.025;
    let opts = ContinuationOptions {
        max_log_frequency_step: 0.005,
        max_step: 0.05,
        ..ContinuationOptions::default()
    };
    let curve = curve_1dof(&osc, a, 0.2, 10.0, &opts);
    let CurveOutcome::StrokeExceeded {
        frequency_hz: f_stroke,
        ..
    } = curve.outcome
    else {
        panic!("{:?}", curve.outcome)
    };
    let rb = curve.return_branch.as_ref().unwrap();
    let f_up = rb.folds[0].frequency_hz;
    let as_curve = ContinuationCurve {
        points: rb.points.clone(),
        folds: rb.folds.clone(),
        bifurcations: vec![],
        outcome: rb.outcome.clone(),
        diagnostics: vec![],
        return_branch: None,
    };
    let freqs: Vec<f64> = (0..21)
        .map(|i| 1.0 + 0.1 * i as f64)
        .chain([4.0, 6.0, 9.0])
        .collect();
    let pts = sweep_1dof(
        &osc,
        a,
        &freqs,
        SweepDirection::Down,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .expect("time-domain sweep");
    let (mut worst, mut n) = (0.0_f64, 0);
    for p in pts {
        let f = p.frequency_hz;
        if p.outcome != PointOutcome::Converged
            || (f / f_up - 1.0).abs() < 0.03
            || (f / f_stroke - 1.0).abs() < 0.03
        {
            continue;
        }
        let t_td = p.transmissibility.unwrap();
        let best = stable_values_at(&curve, f)
            .into_iter()
            .chain(stable_values_at(&as_curve, f))
            .map(|t| (t - t_td).abs() / t)
            .fold(f64::INFINITY, f64::min);
        assert!(best.is_finite(), "{f} Hz: no stable continuation branch");
        worst = worst.max(best);
        n += 1;
    }
    println!("25 mm: stroke stop {f_stroke:.4} Hz, jump-up fold {f_up:.4} Hz; {n} down-sweep points, worst {worst:.2e}");
    assert!(n > 10 && worst < 0.01);
}

/// 6-DOF cross-method check (added by the lead): the cabin of four 1 Hz NSM mounts (CoG 0.1 m
/// off centre so heave couples into pitch), 5 mm heave and surge base motion. Continuation's
/// stable branch, interpolated to each time-domain frequency, against the time-domain steady
/// state, away from the resonance band (0.85–1.5 Hz, where folds and the rocking instability
/// live). Tolerance 1 % (requirement) on every DOF whose transmissibility exceeds 1e-3 of the
/// excited one (smaller entries are rounding-level cross terms).
#[test]
fn six_dof_continuation_and_time_domain_agree_away_from_resonance() {
    use analysis::cabin::Cabin;
    use analysis::nonlinear::continuation::curve_6dof;
    use analysis::nonlinear::model::Cabin6;
    use analysis::nonlinear::time_domain::sweep_6dof;

    let m = 4000.0;
    let k_req = TAU * TAU * m / 4.0;
    let (l, ls) = (0.3, 0.1);
    let nsm = serde_json::json!({"main_stiffness_n_per_m": 2.0 * k_req,
        "secondary_stiffness_n_per_m": k_req * l / 2.0 / ls, "bar_length_m": l, "preload_compression_m": ls});
    let mounts: Vec<serde_json::Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            serde_json::json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                "stiffness_n_per_m": [k_req, k_req, 0.0], "damping_ratio": 0.03, "nsm": nsm})
        })
        .collect();
    let spec = serde_json::json!({"mass_kg": m, "cog_m": [0.1, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
        "mounts": mounts, "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]});
    let cabin = Cabin::from_json(&spec, "/cabin").unwrap();
    let c6 = Cabin6::from_cabin(&cabin);
    let freqs: Vec<f64> = [0.3, 0.45, 0.6, 0.75, 0.85, 1.5, 2.0, 3.0, 4.5, 6.0].to_vec();
    let mut worst = 0.0_f64;
    for base_dof in [2usize, 0] {
        let td = sweep_6dof(
            &c6,
            base_dof,
            0.005,
            &freqs,
            SweepDirection::Up,
            &TimeDomainOptions::default(),
            &NoControl,
        )
        .unwrap();
        // Fine frequency steps keep the linear interpolation between continuation points
        // well under the tolerance; the surge resonance (T ≈ 30 at 0.63 Hz) needs many points.
        let opts = ContinuationOptions {
            max_log_frequency_step: 0.01,
            max_points: 20_000,
            ..ContinuationOptions::default()
        };
        let curve = curve_6dof(&c6, base_dof, 0.005, 0.2, 8.0, &opts);
        for p in &td {
            assert_eq!(
                p.outcome,
                PointOutcome::Converged,
                "time domain at {} Hz",
                p.frequency_hz
            );
            let t_td = p.transmissibility.unwrap();
            // Stable continuation segment bracketing this frequency.
            let seg = curve.points.windows(2).find(|w| {
                let (a, b) = (
                    w[0].frequency_hz.min(w[1].frequency_hz),
                    w[0].frequency_hz.max(w[1].frequency_hz),
                );
                w[0].stable == Some(true)
                    && w[1].stable == Some(true)
                    && a <= p.frequency_hz
                    && p.frequency_hz <= b
                    && b > a
            });
            let w = seg.unwrap_or_else(|| {
                panic!(
                    "no stable continuation segment at {} Hz (base {base_dof})",
                    p.frequency_hz
                )
            });
            let s = (p.frequency_hz - w[0].frequency_hz) / (w[1].frequency_hz - w[0].frequency_hz);
            let (ta, tb) = (
                w[0].transmissibility.unwrap(),
                w[1].transmissibility.unwrap(),
            );
            for d in 0..6 {
                if t_td[d] < 1e-3 * t_td[base_dof] {
                    continue;
                }
                let t_c = ta[d] * (1.0 - s) + tb[d] * s;
                let e = (t_c - t_td[d]).abs() / t_td[d];
                worst = worst.max(e);
                assert!(
                    e < 0.01,
                    "base {base_dof}, DOF {d}, {} Hz: continuation {t_c} vs time domain {}",
                    p.frequency_hz,
                    t_td[d]
                );
            }
        }
    }
    eprintln!("VALIDATION six_dof_cross: worst relative difference {worst:.2e}");
}
