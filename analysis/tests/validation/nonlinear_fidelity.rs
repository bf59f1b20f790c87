//! "Nonlinear results an engineer can sign": stability of every time-domain point,
//! jumps only from hysteresis, branches kept on coarse grids, subharmonic and non-periodic
//! motion as outcomes, located extrema and stroke events, wording, modal damping ratios and
//! the linearised NSM note. Each test states its tolerance and why; the figures are in
//! VALIDATION.md, section "Nonlinear fidelity". Print them with
//! `cargo test -p deckvib-analysis --test nonlinear_fidelity -- --nocapture | grep VALIDATION`.

use std::f64::consts::TAU;
use std::sync::Arc;

use analysis::nonlinear::continuation::{
    curve_1dof, curve_6dof, BifurcationKind, ContinuationOptions,
};
use analysis::nonlinear::model::{CurvePoint, Oscillator1, PointOutcome};
use analysis::nonlinear::time_domain::{
    periodic_response_1dof, sweep_1dof, sweep_6dof, SweepDirection, TimeDomainOptions,
};
use analysis::nsm::SpringPreloadedNsm;
use analysis::{run, Kind, NoControl};
use serde_json::{json, Value};

use crate::support::{box_cabin, nsm_1hz};

fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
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

/// Classical RK4 of `m ÿ + c ẏ + F(y) = m A Ω² sin Ωt` with `steps` fixed steps per period,
/// written independently of `numerics::dopri5`: returns the state after `periods` periods
/// and, per period, the largest |z| = |y + A sin Ωt| and |y| over the steps.
fn rk4_1dof(
    o: &Oscillator1,
    a: f64,
    f_hz: f64,
    x0: [f64; 2],
    periods: usize,
    steps: usize,
) -> (Vec<[f64; 2]>, Vec<(f64, f64)>) {
    let w = TAU * f_hz;
    let rhs = |t: f64, x: [f64; 2]| -> [f64; 2] {
        let f = o.element.force_n(x[0]).expect("inside the bar length");
        [
            x[1],
            a * w * w * (w * t).sin() - (o.damping_n_s_per_m * x[1] + f) / o.mass_kg,
        ]
    };
    let h = 1.0 / f_hz / steps as f64;
    let mut x = x0;
    let mut t = 0.0;
    let mut maxima = Vec::with_capacity(periods);
    let mut ends = Vec::with_capacity(periods);
    for p in 0..periods {
        let (mut zmax, mut ymax) = (0.0f64, 0.0f64);
        for s in 0..steps {
            let k1 = rhs(t, x);
            let k2 = rhs(
                t + h / 2.0,
                [x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]],
            );
            let k3 = rhs(
                t + h / 2.0,
                [x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]],
            );
            let k4 = rhs(t + h, [x[0] + h * k3[0], x[1] + h * k3[1]]);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            // Time from the step count (no drift), so phase 0 is every period's end.
            t = p as f64 / f_hz + (s + 1) as f64 * h;
            zmax = zmax.max((x[0] + a * (w * t).sin()).abs());
            ymax = ymax.max(x[0].abs());
        }
        maxima.push((zmax, ymax));
        ends.push(x);
    }
    (ends, maxima)
}

// ---------------------------------------------------------------------------------------------
// Item 1: time-domain `stable` from Floquet multipliers, agreeing with continuation
// ---------------------------------------------------------------------------------------------

/// Continuation's |μ| at `f_hz` on the segment of monotone increasing frequency whose
/// transmissibility is nearest `t` (the branch the time-domain point is on), by linear
/// interpolation between the bracketing points; `None` if no segment brackets `f_hz`.
fn continuation_mu(
    curve: &analysis::nonlinear::continuation::ContinuationCurve6,
    dof: usize,
    f_hz: f64,
    t: f64,
) -> Option<(f64, f64)> {
    let mut best: Option<(f64, f64, f64)> = None;
    for (i, w) in curve.points.windows(2).enumerate() {
        let (p, q) = (&w[0], &w[1]);
        if !(p.frequency_hz <= f_hz && f_hz <= q.frequency_hz) {
            continue;
        }
        let (Some(tp), Some(tq)) = (p.transmissibility, q.transmissibility) else {
            continue;
        };
        let (Some(mp), Some(mq)) = (
            curve.diagnostics[i].floquet_multiplier_max,
            curve.diagnostics[i + 1].floquet_multiplier_max,
        ) else {
            continue;
        };
        let s = (f_hz - p.frequency_hz) / (q.frequency_hz - p.frequency_hz);
        let ti = tp[dof] + s * (tq[dof] - tp[dof]);
        let mi = mp + s * (mq - mp);
        let miss = (ti / t - 1.0).abs();
        if best.is_none_or(|b| miss < b.2) {
            best = Some((mi, ti, miss));
        }
    }
    best.map(|b| (b.0, b.1))
}

/// The issue's case: symmetric 4,000 kg box (3.0 × 2.5 × 2.5 m, CoG 1.25 m above the mount
/// plane) on four 1 Hz NSM mounts at (±1.5, ±1.25, 0) m, horizontal 2e4 N/m, ζ = 3 %, heave
/// 10 mm, up-sweep on the default 200-point grid (1.0–1.6 Hz of it). Every period-1 point's
/// |μ| agrees with continuation's on the same branch (5e-4: continuation's |μ| interpolated
/// linearly between its points, whose spacing near the fold is ~0.5 % in frequency and |μ|'s
/// curvature there is O(1) per Hz², so the interpolation error is a few 1e-4; both monodromies
/// integrate with RK4 at ≥ 20 steps per natural period, error ~2e-6, VALIDATION C7), so the
/// two methods' `stable` agree wherever |μ| is more than 2e-3 from 1. The points the issue
/// names (1.197, 1.220 Hz of this grid, roll and pitch exactly 0) are unstable, and the
/// interpolated |μ| = 1 crossing of the sweep is continuation's Neimark–Sacker bifurcation
/// (1e-3 in frequency: linear interpolation of |μ| across one 2 % grid step).
#[test]
fn time_domain_stability_is_floquet_and_agrees_with_continuation() {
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
    let cont = curve_6dof(
        &bc.cabin,
        2,
        0.010,
        0.2,
        10.0,
        &ContinuationOptions::default(),
    );
    let bif: Vec<_> = cont
        .bifurcations
        .iter()
        .filter(|b| b.kind == BifurcationKind::NeimarkSacker && !b.becomes_stable)
        .collect();
    assert_eq!(bif.len(), 1, "{:?}", cont.bifurcations);
    let f_ns = bif[0].frequency_hz;
    let mut worst = 0.0f64;
    let mut compared = 0;
    let mut unstable_seen = 0;
    for p in &pts {
        assert_eq!(p.outcome, PointOutcome::Converged, "{p:?}");
        let r = p.response_amplitude.unwrap();
        // A symmetric model never leaves its symmetric subspace: no rocking in the numbers …
        assert!(r[3].abs() < 1e-12 && r[4].abs() < 1e-12);
        let mu = p.floquet_multiplier_max.unwrap();
        assert_eq!(p.stable, Some(mu < 1.0));
        let t = p.transmissibility.unwrap()[2];
        let (mu_c, t_c) = continuation_mu(&cont, 2, p.frequency_hz, t).expect("bracketed");
        // Branch identification only (linear interpolation of the continuation's T next to
        // a fold errs by a few %; the methods' agreement on T is VALIDATION C9).
        assert!(
            (t / t_c - 1.0).abs() < 5e-2,
            "{} Hz: T {t} vs {t_c}",
            p.frequency_hz
        );
        worst = worst.max((mu - mu_c).abs());
        compared += 1;
        if (mu_c - 1.0).abs() > 2e-3 {
            assert_eq!(
                mu < 1.0,
                mu_c < 1.0,
                "{} Hz: |μ| {mu} vs {mu_c}",
                p.frequency_hz
            );
        }
        if p.stable == Some(false) {
            unstable_seen += 1;
        }
    }
    assert!(worst < 5e-4, "worst |μ| difference {worst}");
    // … but the issue's points are unstable to rocking.
    for f in [1.1966, 1.2203] {
        let p = pts
            .iter()
            .find(|p| (p.frequency_hz - f).abs() < 1e-3)
            .unwrap();
        assert_eq!(p.stable, Some(false), "{p:?}");
        assert!(p.floquet_multiplier_max.unwrap() > 1.01);
    }
    // Crossing of the sweep vs the continuation's bifurcation.
    let i = pts
        .windows(2)
        .position(|w| w[0].stable == Some(true) && w[1].stable == Some(false))
        .unwrap();
    let (m0, m1) = (
        pts[i].floquet_multiplier_max.unwrap(),
        pts[i + 1].floquet_multiplier_max.unwrap(),
    );
    let f_td = pts[i].frequency_hz
        + (1.0 - m0) / (m1 - m0) * (pts[i + 1].frequency_hz - pts[i].frequency_hz);
    assert!((f_td / f_ns - 1.0).abs() < 1e-3, "{f_td} vs {f_ns}");
    println!(
        "VALIDATION F1: {compared} points, worst |μ_td − μ_cont| {worst:.2e}; {unstable_seen} unstable; sweep crossing {f_td:.5} Hz vs continuation NS {f_ns:.5} Hz; |μ| at 1.1966 / 1.2203 Hz = {:.4} / {:.4}",
        pts.iter().find(|p| (p.frequency_hz - 1.1966).abs() < 1e-3).unwrap().floquet_multiplier_max.unwrap(),
        pts.iter().find(|p| (p.frequency_hz - 1.2203).abs() < 1e-3).unwrap().floquet_multiplier_max.unwrap()
    );
}

/// The issue's cabin as a job input (mount damping ratio 3 %, c = 2ζ√(k m/N) per direction:
/// with k(0) vertically this is the box cabin of the tests).
fn issue_cabin() -> Value {
    let k_req = TAU * TAU * 1000.0;
    let n = nsm_1hz();
    let nsm = json!({"main_stiffness_n_per_m": n.main_stiffness_n_per_m, "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m, "bar_length_m": 0.3, "preload_compression_m": 0.1});
    assert!((n.stiffness_at_zero_n_per_m() - k_req).abs() < 1e-6);
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [2.0e4, 2.0e4, 0.0], "damping_ratio": 0.03, "nsm": nsm});
    json!({
        "mass_kg": 4000.0, "cog_m": [0.0, 0.0, 1.25], "box_m": [3.0, 2.5, 2.5],
        "mounts": [mount("fore_port", 1.5, 1.25), mount("fore_stbd", 1.5, -1.25), mount("aft_port", -1.5, 1.25), mount("aft_stbd", -1.5, -1.25)]
    })
}

/// Through the job: the report carries the bifurcation (time domain and continuation, same
/// kind, 1e-3 apart in frequency), a warning that names it, and the summary quotes no peak
/// on the branch it marks unstable (the quoted peak frequency lies below the bifurcation and
/// the quoted value is the largest stable one).
#[test]
fn job_report_carries_bifurcations_and_quotes_no_unstable_peak() {
    let grid: Vec<f64> = log_grid(0.2, 10.0, 200)
        .into_iter()
        .filter(|f| *f > 1.0 && *f < 1.3)
        .collect();
    let mut results = Vec::new();
    for method in ["time_domain", "continuation"] {
        let input = json!({"cabin": issue_cabin(), "base_direction": "heave", "base_amplitudes_m": [0.01],
                           "frequencies_hz": grid, "sweep": "up", "method": method});
        let r = run(Kind::NonlinearTransmissibility, &input, &NoControl).unwrap();
        let res = r.result.to_value();
        let b = res["bifurcations"].as_array().unwrap().clone();
        let first = b
            .iter()
            .find(|b| b["becomes_stable"] == false)
            .expect("a loss of stability")
            .clone();
        assert_eq!(first["kind"], "neimark_sacker");
        let f_b = first["frequency_hz"].as_f64().unwrap();
        assert!(
            r.warnings
                .iter()
                .any(|w| w.contains("loses stability") && w.contains(&format!("{f_b:.3} Hz"))),
            "{:?}",
            r.warnings
        );
        if method == "time_domain" {
            let pts = res["curves"][0]["points"].as_array().unwrap();
            let stable_max = pts
                .iter()
                .filter(|p| p["stable"] == true)
                .map(|p| p["transmissibility"][2].as_f64().unwrap())
                .fold(0.0, f64::max);
            let unstable_max = pts
                .iter()
                .filter(|p| p["stable"] == false)
                .map(|p| p["transmissibility"][2].as_f64().unwrap())
                .fold(0.0, f64::max);
            assert!(
                unstable_max > stable_max,
                "the unstable branch is higher: the test can fail"
            );
            assert!(
                r.summary.contains(&format!("peak {stable_max:.2}")),
                "{}",
                r.summary
            );
            assert!(!r.summary.contains(&format!("peak {unstable_max:.2}")));
            assert!(r.warnings.iter().any(|w| w.contains("mark unstable")));
            println!("VALIDATION F2: time-domain bifurcation {f_b:.4} Hz; quoted peak {stable_max:.2} (unstable branch up to {unstable_max:.2})");
        }
        results.push(f_b);
    }
    assert!((results[0] / results[1] - 1.0).abs() < 1e-3, "{results:?}");
    println!(
        "VALIDATION F2: continuation bifurcation {:.4} Hz",
        results[1]
    );
}

// ---------------------------------------------------------------------------------------------
// Item 2: jumps only where the sweeps disagree
// ---------------------------------------------------------------------------------------------

/// The issue's 14-point grid (0.3 … 8 Hz, log) on the 1 Hz NSM of the examples at 5, 10 and
/// 25 mm, both sweeps. Neighbouring points on the steep flanks differ by more than 2× (the
/// old rule's jumps; asserted, so the test fails if that rule came back), yet the up- and
/// down-sweeps agree there, so no jump is reported. The one reported jump lies where they
/// disagree (25 mm, down-sweep jumping up onto the branch the up-sweep followed), and its
/// grid interval brackets a fold that continuation locates on the 25 mm curve (its return
/// branch: the jump-up fold). Exact (counts and brackets).
#[test]
fn jumps_come_from_hysteresis_not_from_grid_spacing() {
    let input = json!({
        "isolator": {"mass_kg": 1000.0, "main_stiffness_n_per_m": 78956.8, "secondary_stiffness_n_per_m": 59217.6, "bar_length_m": 0.3, "preload_compression_m": 0.1, "damping_ratio": 0.03},
        "frequencies_hz": {"start": 0.3, "stop": 8.0, "points": 14, "spacing": "log"},
        "sweep": "both"
    });
    let r = run(Kind::NonlinearTransmissibility, &input, &NoControl).unwrap();
    let res = r.result.to_value();
    // The old rule (neighbours > 2× apart, same sweep) would have flagged these intervals.
    let mut old_rule = 0;
    for c in res["curves"].as_array().unwrap() {
        let t: Vec<Option<f64>> = c["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["transmissibility"].as_f64())
            .collect();
        for w in t.windows(2) {
            if let (Some(a), Some(b)) = (w[0], w[1]) {
                if a > 2.0 * b || b > 2.0 * a {
                    old_rule += 1;
                }
            }
        }
    }
    assert!(old_rule >= 6, "{old_rule}");
    let folds = res["folds"].as_array().unwrap();
    assert_eq!(folds.len(), 1, "{folds:?}");
    let j = &folds[0];
    assert_eq!(j["sweep"], "down");
    assert_eq!(j["kind"], "jump_up");
    assert_eq!(j["base_amplitude_m"], 0.025);
    let (lo, hi) = (
        j["next_frequency_hz"].as_f64().unwrap(),
        j["frequency_hz"].as_f64().unwrap(),
    );
    // Continuation of the same isolator at 25 mm: a fold of the return branch in [lo, hi].
    let n = nsm_1hz();
    let o = osc(
        1000.0,
        n.main_stiffness_n_per_m,
        n.secondary_stiffness_n_per_m,
        0.3,
        0.1,
        0.03,
    );
    let c = curve_1dof(&o, 0.025, 0.3, 8.0, &ContinuationOptions::default());
    let mut all_folds: Vec<f64> = c.folds.iter().map(|f| f.frequency_hz).collect();
    if let Some(rb) = &c.return_branch {
        all_folds.extend(rb.folds.iter().map(|f| f.frequency_hz));
    }
    assert!(
        all_folds.iter().any(|f| *f > lo && *f < hi),
        "{all_folds:?} vs [{lo}, {hi}]"
    );
    assert!(
        r.summary
            .contains("Jumps: 25 mm jumps up between 1.37 and 1.06 Hz"),
        "{}",
        r.summary
    );
    println!("VALIDATION F3: {old_rule} grid intervals > 2× apart, 1 jump reported (25 mm down, {hi:.3} → {lo:.3} Hz); continuation folds {all_folds:?}");
}

// ---------------------------------------------------------------------------------------------
// Item 3: branches not lost on coarse grids
// ---------------------------------------------------------------------------------------------

/// The issue's design: m = 1,800 kg, k1 = (2π·2.2)² m, L = 0.2 m, k2 = 1.2e6 N/m, Ls sized
/// for 0.9 Hz (thesis eq. 72–76: P = (k1 − k_req) L / 2, Ls = P / k2), ζ = 8 %, 6 mm.
fn item3_design() -> Oscillator1 {
    let m = 1800.0;
    let k1 = (TAU * 2.2f64).powi(2) * m;
    let k_req = (TAU * 0.9f64).powi(2) * m;
    let (l, k2) = (0.2, 1.2e6);
    let ls = (k1 - k_req) * l / 2.0 / k2;
    osc(m, k1, k2, l, ls, 0.08)
}

/// The up-sweep on a coarse 10-point grid keeps the upper branch up to 1.30 Hz, 0.06 % below
/// continuation's fold (1.3008 Hz): T(1.30) against the continuation curve ending exactly at
/// 1.30 Hz (2e-3: both solve to 1e-4 steady tolerance / 1e-8 Newton, and near the fold the
/// time-domain point converges slowest), and every coarse point equals the fine-grid sweep's
/// point at the same frequency (1e-3: the same branch, each to the steady tolerance 1e-4
/// times the slow-decay factor near the fold).
#[test]
fn coarse_grid_keeps_the_branch_of_a_fine_grid() {
    let o = item3_design();
    let coarse = vec![0.3, 0.5, 0.7, 0.85, 1.0, 1.15, 1.30, 1.5, 2.0, 3.0];
    let opts = TimeDomainOptions::default();
    let up = sweep_1dof(&o, 0.006, &coarse, SweepDirection::Up, &opts, &NoControl).unwrap();
    let c = curve_1dof(&o, 0.006, 0.3, 1.30, &ContinuationOptions::default());
    let last = c.points.last().unwrap();
    assert_eq!(last.frequency_hz, 1.30);
    let t_c = last.transmissibility.unwrap();
    let full = curve_1dof(&o, 0.006, 0.3, 3.0, &ContinuationOptions::default());
    let f_fold = full.folds[0].frequency_hz;
    assert!(f_fold > 1.30 && f_fold < 1.302, "{f_fold}");
    let p130 = up.iter().find(|p| p.frequency_hz == 1.30).unwrap();
    let t_td = p130.transmissibility.unwrap();
    assert!((t_td / t_c - 1.0).abs() < 2e-3, "{t_td} vs {t_c}");
    assert_eq!(p130.stable, Some(true));
    // Fine grid (200 log points plus the coarse ones).
    let mut fine = log_grid(0.3, 3.0, 200);
    fine.extend(&coarse);
    fine.sort_by(f64::total_cmp);
    fine.dedup();
    let upf = sweep_1dof(&o, 0.006, &fine, SweepDirection::Up, &opts, &NoControl).unwrap();
    let mut worst = 0.0f64;
    for p in &up {
        let q: &CurvePoint = upf
            .iter()
            .find(|q| q.frequency_hz == p.frequency_hz)
            .unwrap();
        let d = (p.transmissibility.unwrap() / q.transmissibility.unwrap() - 1.0).abs();
        worst = worst.max(d);
    }
    assert!(worst < 1e-3, "coarse vs fine {worst}");
    println!("VALIDATION F4: T(1.30 Hz) time domain {t_td:.4} vs continuation {t_c:.4} (fold {f_fold:.5} Hz); coarse vs fine grid worst {worst:.1e}");
}

// ---------------------------------------------------------------------------------------------
// Item 4: subharmonic motion as an outcome with its true maximum
// ---------------------------------------------------------------------------------------------

/// The thesis prototype scaled to 2,500 kg (k1 = 225 kN/m, k2 = 1 MN/m, L = 0.1 m, Ls sized
/// for 1 Hz, ζ = 3 %): at 10 mm and 3.892 Hz, started from rest relative to the deck (as a
/// sweep restarts after a stroke exceedance), it settles on a 1/3 subharmonic (period 3T) that
/// coexists with the period-1 isolation orbit. Against a long independent integration (RK4,
/// 4,000 fixed steps per period, 1,500 periods): the motion repeats after 3 periods (state
/// change over 3 periods < 1e-6 of the amplitude) and not after 1 or 2 (> 1e-2), and the
/// reported max |z|/A over the 3 periods matches the integration's (1e-4: RK4 at h = T/4000
/// has a global error ~1e-8 and locates the max to (πh/T)²/2 ~ 3e-7; the time domain locates
/// extrema on its dense output to ~1e-8). The period-1 number of the last period alone
/// differs from it (asserted > 1 %), which the old report would have quoted.
#[test]
fn subharmonic_is_reported_with_its_period_and_true_maximum() {
    let k1 = 225_000.0;
    let ls = (k1 - TAU * TAU * 2500.0) * 0.1 / 2.0 / 1.0e6;
    let o = osc(2500.0, k1, 1.0e6, 0.1, ls, 0.03);
    let (a, f) = (0.010, 3.892);
    let r = periodic_response_1dof(&o, a, f, Some([0.0, 0.0]), &TimeDomainOptions::default());
    assert_eq!(r.outcome, PointOutcome::Subharmonic, "{:?}", r.outcome);
    assert_eq!(r.period_multiple, Some(3));
    assert_eq!(r.window_periods, 3);
    assert!(r.floquet_multiplier_max.unwrap() < 1.0);
    let t_td = r.response_amplitude_m / a;
    let n_per = 1500;
    let (ends, maxima) = rk4_1dof(&o, a, f, [0.0, 0.0], n_per, 4000);
    // The state at the period ends repeats after 3 periods, not after 1 or 2.
    let amp = maxima[n_per - 6..].iter().map(|m| m.0).fold(0.0, f64::max);
    let rep = |k: usize| {
        (0..k)
            .map(|j| (ends[n_per - 1 - j][0] - ends[n_per - 1 - j - k][0]).abs())
            .fold(0.0, f64::max)
    };
    assert!(rep(3) < 1e-6 * amp, "period 3: {}", rep(3));
    for k in [1, 2] {
        assert!(rep(k) > 1e-2 * amp, "period {k}: {}", rep(k));
    }
    let t_rk = amp / a;
    assert!((t_td / t_rk - 1.0).abs() < 1e-4, "{t_td} vs {t_rk}");
    let one_period = maxima[n_per - 1].0 / a;
    assert!(
        (one_period / t_rk - 1.0).abs() > 1e-2,
        "{one_period} vs {t_rk}"
    );
    // The isolating period-1 orbit at the same frequency (linearised start).
    let p1 = periodic_response_1dof(&o, a, f, None, &TimeDomainOptions::default());
    assert_eq!(p1.outcome, PointOutcome::Converged);
    println!(
        "VALIDATION F5: {f} Hz, {} mm from rest: period {}T, max |z|/A {t_td:.5} (RK4 1,500 periods: {t_rk:.5}, one period alone {one_period:.4}); coexisting period-1 orbit T = {:.4}",
        a * 1e3,
        r.period_multiple.unwrap(),
        p1.response_amplitude_m / a
    );
}

/// Through the job, an up-sweep that meets subharmonic motion (after the stroke restarts): those points carry
/// `outcome: subharmonic`, `converged: false`, `period_multiple` and `window_periods`; the
/// summary quotes no peak from them and counts them; a warning lists them; the plot draws
/// them as points of their own layer, not on the steady-state line.
#[test]
fn job_reports_subharmonic_points_apart() {
    let input = json!({
        "isolator": {"mass_kg": 2500.0, "main_stiffness_n_per_m": 225000.0, "secondary_stiffness_n_per_m": 1.0e6, "bar_length_m": 0.1,
                     "preload_compression_m": (225000.0 - TAU * TAU * 2500.0) * 0.1 / 2.0 / 1.0e6, "damping_ratio": 0.03},
        "base_amplitudes_m": [0.01],
        "frequencies_hz": {"start": 0.5, "stop": 10.0, "points": 40, "spacing": "log"},
        "sweep": "up"
    });
    let r = run(Kind::NonlinearTransmissibility, &input, &NoControl).unwrap();
    let res = r.result.to_value();
    let pts = res["curves"][0]["points"].as_array().unwrap();
    let sub: Vec<&Value> = pts
        .iter()
        .filter(|p| p["outcome"] == "subharmonic")
        .collect();
    assert!(!sub.is_empty());
    for p in &sub {
        assert_eq!(p["converged"], false);
        assert!(p["period_multiple"].as_u64().unwrap() >= 2);
        assert_eq!(p["window_periods"], p["period_multiple"]);
    }
    assert_eq!(
        res["outcomes"]["subharmonic"].as_u64().unwrap() as usize,
        sub.len()
    );
    let sub_max = sub
        .iter()
        .map(|p| p["transmissibility"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(
        !r.summary.contains(&format!("peak {sub_max:.2}")),
        "{}",
        r.summary
    );
    assert!(r
        .summary
        .contains(&format!("{} settled on a subharmonic", sub.len())));
    assert!(r.warnings.iter().any(|w| w.contains("subharmonic")));
    let plot = &r.plots[0].spec;
    let layer1 = plot["layer"][1]["data"]["values"].as_array().unwrap();
    assert_eq!(
        layer1
            .iter()
            .filter(|v| v["outcome"] == "subharmonic")
            .count(),
        sub.len()
    );
    // The line layer holds period-1 points only, each on a branch segment.
    assert!(plot["layer"][0]["data"]["values"]
        .as_array()
        .unwrap()
        .iter()
        .all(|v| v["branch"].is_string() && v["segment"].is_u64() && v.get("outcome").is_none()));
    println!(
        "VALIDATION F6: {} of {} points subharmonic (largest max |z|/A {sub_max:.3}, not quoted)",
        sub.len(),
        pts.len()
    );
}

// ---------------------------------------------------------------------------------------------
// Item 5: stroke and extrema located on the dense output
// ---------------------------------------------------------------------------------------------

/// The 1 Hz NSM at 25 mm and 1.6 Hz, on the branch near its stroke (|y| ≈ 0.9 L, where the
/// mechanism stiffens sharply and the peak is spiky). The reported peak |y| and |z| equal
/// an independent fine integration of the same orbit (RK4 from the reported phase-0 state,
/// 20,000 steps per period; 1e-6: the orbit is converged to 1e-4 of its amplitude per
/// period but the state it was read from is the same, so only integration and location
/// errors remain, ~1e-8). The 64 samples alone fall short (asserted: by more than 1e-4),
/// which was the old figure. And with the stroke limit set between the sampled maximum and the
/// true one, the point is `stroke_exceeded` at the located crossing (the limit, 1e-9).
#[test]
fn stroke_and_peaks_are_located_on_the_dense_output() {
    let n = nsm_1hz();
    let o = osc(
        1000.0,
        n.main_stiffness_n_per_m,
        n.secondary_stiffness_n_per_m,
        0.3,
        0.1,
        0.03,
    );
    let (a, f) = (0.025, 1.6);
    let grid = log_grid(1.0, f, 40);
    let up = sweep_1dof(
        &o,
        a,
        &grid,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    assert_eq!(up.last().unwrap().outcome, PointOutcome::Converged);
    let r = periodic_response_1dof(&o, a, f, None, &TimeDomainOptions::default());
    // The branch of the sweep: start from it (the linearised start may land elsewhere).
    let r = if (r.response_amplitude_m / a - up.last().unwrap().transmissibility.unwrap()).abs()
        < 1e-2
    {
        r
    } else {
        // Walk up the branch point by point with the public single-point call.
        let mut start = None;
        let mut last = None;
        for &g in &grid {
            let s = periodic_response_1dof(&o, a, g, start, &TimeDomainOptions::default());
            start = Some(s.final_state);
            last = Some(s);
        }
        last.unwrap()
    };
    assert_eq!(r.outcome, PointOutcome::Converged);
    let (_, maxima) = rk4_1dof(&o, a, f, r.final_state, 1, 20_000);
    let (z_rk, y_rk) = maxima[0];
    let dy = (r.relative_stroke_m / y_rk - 1.0).abs();
    let dz = (r.response_amplitude_m / z_rk - 1.0).abs();
    assert!(dy < 1e-6 && dz < 1e-6, "stroke {dy:.2e}, |z| {dz:.2e}");
    let sampled = r
        .relative_displacement_m
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let short = 1.0 - sampled / y_rk;
    assert!(short > 1e-4, "sampled max short by only {short:.2e}");
    // Stroke limit between the sampled and the true maximum.
    let limit = 0.5 * (sampled + y_rk);
    let mut o2 = o.clone();
    o2.stroke_limit_m = limit;
    let s = periodic_response_1dof(
        &o2,
        a,
        f,
        Some(r.final_state),
        &TimeDomainOptions::default(),
    );
    assert_eq!(s.outcome, PointOutcome::StrokeExceeded);
    assert!(
        (s.relative_stroke_m / limit - 1.0).abs() < 1e-9,
        "{} vs {limit}",
        s.relative_stroke_m
    );
    println!(
        "VALIDATION F7: |y| {:.7} m vs RK4 {y_rk:.7} ({dy:.1e}), |z| {:.7} vs {z_rk:.7} ({dz:.1e}); 64 samples short by {short:.2e}; limit {limit:.6} m located to {:.1e}",
        r.relative_stroke_m,
        r.response_amplitude_m,
        (s.relative_stroke_m / limit - 1.0).abs()
    );
}

// ---------------------------------------------------------------------------------------------
// Item 6: words
// ---------------------------------------------------------------------------------------------

/// A constant-preload sizing report never mentions preload springs (summary, warnings, the
/// model statement); a spring-preloaded one still states its spring model. Close modes are
/// "ill-conditioned", never "not unique". Exact (text).
#[test]
fn reports_use_the_right_words() {
    let r = run(
        Kind::NsmSizing,
        &json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "allowable_static_deflection_m": 0.05,
                "max_deflection_ratio": 0.4, "variant": "constant_preload", "stroke_m": 0.04}),
        &NoControl,
    )
    .unwrap();
    let text = format!(
        "{} {} {}",
        r.summary,
        r.warnings.join(" "),
        r.result.to_value()["preload_spring_model"]
    )
    .to_lowercase();
    assert!(!text.contains("preload spring"), "{text}");
    assert!(text.contains("constant preload"));
    let r = run(
        Kind::NsmSizing,
        &json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "main_stiffness_n_per_m": 450.0,
                "bar_length_m": 0.1, "secondary_stiffness_n_per_m": 2000.0, "stroke_m": 0.03}),
        &NoControl,
    )
    .unwrap();
    assert!(r
        .warnings
        .iter()
        .any(|w| w.contains("model assumption — preload springs attached")));
    // Square mount pattern under a square box: roll = pitch, surge = sway.
    let mount = |x: f64, y: f64, n: &str| json!({"name": n, "position_m": [x, y, 0.0], "stiffness_n_per_m": [2.0e5, 2.0e5, 4.0e5]});
    let cabin = json!({"mass_kg": 4000.0, "cog_m": [0.0, 0.0, 0.0], "box_m": [2.5, 2.5, 2.4],
                       "mounts": [mount(1.0, 1.0, "a"), mount(1.0, -1.0, "b"), mount(-1.0, 1.0, "c"), mount(-1.0, -1.0, "d")]});
    let r = run(Kind::Modal, &json!({"cabin": cabin}), &NoControl).unwrap();
    let w = r.warnings.join(" ");
    assert!(w.contains("ill-conditioned"), "{w}");
    assert!(!w.contains("not unique"));
}

// ---------------------------------------------------------------------------------------------
// Damping they can see
// ---------------------------------------------------------------------------------------------

fn modal(cabin: Value) -> (Value, Vec<String>, String) {
    let r = run(Kind::Modal, &json!({"cabin": cabin}), &NoControl).unwrap();
    (r.result.to_value(), r.warnings, r.summary)
}

fn zetas(res: &Value) -> Vec<Option<f64>> {
    res["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["damping_ratio"].as_f64())
        .collect()
}

/// Modal damping ratios from the damped eigenproblem. Closed forms (1e-9: a 12×12 real Schur
/// decomposition in double precision, errors ~1e-13): (a) classical modal damping
/// `modal_damping_ratio` ζ = 5 % on an asymmetric cabin gives every mode exactly ζ
/// (proportional damping diagonalises in the undamped modes); (b) per-mount `damping_ratio`
/// 3 % on four equal mounts in the CoG plane gives the decoupled heave mode exactly 3 %
/// (c = 2ζ√(k m/4) per mount, the SDOF with 4k, 4c), and the rocking and horizontal modes
/// their own ratios ζ·√(k_dir/k_z)-type values (checked: roll of a symmetric cabin, where
/// the mount dashpots give ζ_roll = 4 c_z b²/(2 I_xx ω_roll) in closed form). (c) The
/// asymmetric cabin with per-mount 3 % spreads widely: warned, naming both ends.
#[test]
fn modal_damping_ratios_from_the_damped_eigenproblem() {
    let m = 4000.0;
    let (kx, kz) = (1.0e5, 4.0e5);
    let mount = |x: f64, y: f64, z: f64, n: &str, extra: Value| {
        let mut v =
            json!({"name": n, "position_m": [x, y, z], "stiffness_n_per_m": [kx, 1.5 * kx, kz]});
        if let Value::Object(e) = extra {
            for (k, val) in e {
                v[k] = val;
            }
        }
        v
    };
    // (b) symmetric, mounts in the CoG plane.
    let (a, b) = (1.2, 1.0);
    let sym = json!({"mass_kg": m, "cog_m": [0.0, 0.0, 0.0], "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount(a, b, 0.0, "a", json!({"damping_ratio": 0.03})), mount(a, -b, 0.0, "b", json!({"damping_ratio": 0.03})),
                   mount(-a, b, 0.0, "c", json!({"damping_ratio": 0.03})), mount(-a, -b, 0.0, "d", json!({"damping_ratio": 0.03}))]});
    let (res, _, summary) = modal(sym);
    let modes = res["modes"].as_array().unwrap();
    let heave = modes
        .iter()
        .find(|md| md["dominant_dof"] == "heave")
        .unwrap();
    let zh = heave["damping_ratio"].as_f64().unwrap();
    assert!((zh - 0.03).abs() < 1e-9, "{zh}");
    let roll = modes
        .iter()
        .find(|md| md["dominant_dof"] == "roll")
        .unwrap();
    let ixx = m * (2.5f64 * 2.5 + 2.4 * 2.4) / 12.0;
    let cz = 2.0 * 0.03 * (kz * m / 4.0).sqrt();
    let w_roll = (4.0 * kz * b * b / ixx).sqrt();
    let z_roll = 4.0 * cz * b * b / (2.0 * ixx * w_roll);
    let zr = roll["damping_ratio"].as_f64().unwrap();
    assert!((zr / z_roll - 1.0).abs() < 1e-9, "{zr} vs {z_roll}");
    assert!(summary.contains("(ζ 3.0 %)"), "{summary}");
    // (a) and (c): asymmetric (CoG 0.3 m forward, 1.1 m above the mounts, a stiffer mount).
    let asym = |extra: Value, modal_zeta: Option<f64>| {
        let mut c = json!({"mass_kg": m, "cog_m": [0.3, 0.0, 1.1], "box_m": [3.0, 2.5, 2.4],
            "mounts": [mount(a, b, 0.0, "a", extra.clone()), mount(a, -b, 0.0, "b", extra.clone()),
                       mount(-a, b, 0.0, "c", extra.clone()), mount(-a, -b, 0.0, "d", extra.clone())]});
        c["mounts"][0]["stiffness_n_per_m"] = json!([2.0 * kx, 1.5 * kx, 1.6 * kz]);
        if let Some(z) = modal_zeta {
            c["modal_damping_ratio"] = json!(z);
        }
        c
    };
    let (res, _, _) = modal(asym(json!({}), Some(0.05)));
    for z in zetas(&res) {
        assert!((z.unwrap() - 0.05).abs() < 1e-9, "{z:?}");
    }
    let (res, warnings, _) = modal(asym(json!({"damping_ratio": 0.03}), None));
    let z: Vec<f64> = zetas(&res).into_iter().map(|z| z.unwrap()).collect();
    let (lo, hi) = z
        .iter()
        .fold((1.0f64, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
    assert!(hi > 2.0 * lo, "{z:?}");
    assert!(warnings
        .iter()
        .any(|w| w.contains("modal damping ratios spread widely")
            && w.contains(&format!("{:.1} %", lo * 100.0))));
    println!("VALIDATION F8: heave {zh:.12}, roll {zr:.6} vs {z_roll:.6}; asymmetric per-mount 3 %: {:?}", z.iter().map(|v| format!("{:.2} %", v * 100.0)).collect::<Vec<_>>());
}

// ---------------------------------------------------------------------------------------------
// Linearised NSM cabins
// ---------------------------------------------------------------------------------------------

/// A transmissibility report of an NSM cabin says the NSMs enter at k(0), with the linear
/// range of the sizing (the `nsm_sizing` kind's `linear_range_m` for the same mechanism,
/// 1e-6 relative: both bisect the same ±10 % band, to ~1e-15 L and ~1e-12 L) and the deck heave
/// up to which it holds: z_lin / max |H_zz − 1| for this symmetric cabin (heave decoupled, so
/// the mount deflection per unit heave is |H_zz − 1|; 1e-9 from the closed-form SDOF
/// `|H − 1| = r² / |1 − r² + 2iζr|` on the same grid). It claims no isolation unconditionally:
/// the summary sends the reader to the nonlinear analysis.
#[test]
fn linearised_nsm_cabin_report_states_its_range() {
    let k_req = TAU * TAU * 1000.0;
    let n = nsm_1hz();
    let nsm = json!({"main_stiffness_n_per_m": n.main_stiffness_n_per_m, "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m, "bar_length_m": 0.3, "preload_compression_m": 0.1});
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 1.2], "stiffness_n_per_m": [k_req, k_req, 0.0], "damping_ratio": 0.03, "nsm": nsm});
    let cabin = json!({"mass_kg": 4000.0, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("a", 1.2, 1.0), mount("b", 1.2, -1.0), mount("c", -1.2, 1.0), mount("d", -1.2, -1.0)]});
    let grid = log_grid(0.2, 10.0, 101);
    let r = run(
        Kind::Transmissibility,
        &json!({"cabin": cabin, "frequencies_hz": grid}),
        &NoControl,
    )
    .unwrap();
    let s = run(
        Kind::NsmSizing,
        &json!({"mass_kg": 1000.0, "main_stiffness_n_per_m": n.main_stiffness_n_per_m, "bar_length_m": 0.3,
                "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m, "preload_compression_m": 0.1, "stroke_m": 0.1}),
        &NoControl,
    )
    .unwrap();
    let z_lin = s.result.to_value()["linear_range_m"].as_f64().unwrap();
    let rel_max = grid
        .iter()
        .map(|f| {
            let rr = f / 1.0;
            let d = nalgebra::Complex::new(1.0 - rr * rr, 2.0 * 0.03 * rr);
            rr * rr / d.norm()
        })
        .fold(0.0, f64::max);
    let a_max = z_lin / rel_max;
    assert!(r.summary.contains("linearised at k(0)"), "{}", r.summary);
    assert!(
        r.summary.contains(&format!("±{:.1} mm", z_lin * 1e3)),
        "{}",
        r.summary
    );
    assert!(
        r.summary.contains(&format!("about ±{:.1} mm", a_max * 1e3)),
        "{} (expected {:.3} mm)",
        r.summary,
        a_max * 1e3
    );
    assert!(r.summary.contains("not confirmed here"));
    assert!(r
        .warnings
        .iter()
        .any(|w| w.contains("k(0)") && w.contains("nonlinear_transmissibility")));
    println!("VALIDATION F9: linear range ±{:.3} mm, deck heave up to ±{:.3} mm (max |H − 1| = {rel_max:.3})", z_lin * 1e3, a_max * 1e3);
}
