//! Time-domain nonlinear transfer functions: linear limits against the SDOF
//! closed form, a Duffing oscillator against first-order harmonic balance (backbone and
//! jumps), the energy balance over a period, the thesis trends, the 6-DOF cabin, the job.
//! Grids are small: these run in the debug (opt-level 1) build.

use std::f64::consts::TAU;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use analysis::nonlinear::model::*;
use analysis::nonlinear::time_domain::*;
use analysis::nsm::SpringPreloadedNsm;
use analysis::{run, AnalysisError, Control, Kind, NoControl};
use serde_json::{json, Value};

use crate::support::nsm_1hz;

fn log_grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// |H| = √((1 + (2ζr)²) / ((1 − r²)² + (2ζr)²)), thesis eq. 27.
fn sdof_t(r: f64, z: f64) -> f64 {
    ((1.0 + (2.0 * z * r).powi(2)) / ((1.0 - r * r).powi(2) + (2.0 * z * r).powi(2))).sqrt()
}

/// Largest relative deviation of the sweep's transmissibility from the SDOF closed form.
fn worst_vs_linear(pts: &[CurvePoint], f0_hz: f64, zeta: f64) -> f64 {
    pts.iter()
        .map(|p| {
            assert!(p.converged(), "{p:?}");
            let t = p.transmissibility.unwrap();
            (t / sdof_t(p.frequency_hz / f0_hz, zeta) - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

/// Linear limit 1: k2 = 0 makes the NSM the linear main spring. Required tolerance 0.5 %; the
/// solver's own error (steady tolerance 1e-4, rtol 1e-8, refined peak) is ~1e-4.
#[test]
fn linear_limit_k2_zero_matches_sdof_closed_form() {
    let nsm = SpringPreloadedNsm {
        secondary_stiffness_n_per_m: 0.0,
        bar_length_m: 1.0,
        ..nsm_1hz()
    };
    let osc = oscillator_with_damping_ratio(1000.0, Arc::new(nsm), 0.03, 0.95);
    let f0 = (nsm.main_stiffness_n_per_m / 1000.0).sqrt() / TAU;
    let f = [0.3, 0.8, 1.2, 1.35, 1.414, 1.5, 1.7, 2.5, 5.0];
    let pts = sweep_1dof(
        &osc,
        0.005,
        &f,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    let worst = worst_vs_linear(&pts, f0, 0.03);
    println!("k2 = 0: worst relative deviation {worst:.2e}");
    assert!(worst < 5e-3, "{worst}");
}

/// Linear limit 2: amplitude → 0. At A = 10 µm the relative motion is ≤ 0.2 mm, |z|/L < 1e-3,
/// so the cubic term changes k by < 3 k3 z² / k0 ~ 1e-6: the k(0) closed form must hold to 0.5 %.
#[test]
fn linear_limit_small_amplitude_matches_k0_closed_form() {
    let osc = oscillator_with_damping_ratio(1000.0, Arc::new(nsm_1hz()), 0.03, 0.285);
    let f = [0.3, 0.9, 1.0, 1.05, 1.3, 3.0];
    for dir in [SweepDirection::Up, SweepDirection::Down] {
        let pts = sweep_1dof(
            &osc,
            1e-5,
            &f,
            dir,
            &TimeDomainOptions::default(),
            &NoControl,
        )
        .unwrap();
        let worst = worst_vs_linear(&pts, 1.0, 0.03);
        println!("A → 0 ({dir:?}): worst relative deviation {worst:.2e}");
        assert!(worst < 5e-3, "{worst}");
        // Points come back in ascending frequency whatever the direction.
        assert!(pts
            .windows(2)
            .all(|w| w[0].frequency_hz < w[1].frequency_hz));
    }
}

/// First-order harmonic balance of the base-excited Duffing oscillator in the relative
/// coordinate, `m ÿ + c ẏ + k y + k3 y³ = m A Ω² sin Ωt`, y ≈ Y sin(Ωt − φ):
/// `((k + ¾ k3 Y² − m Ω²)² + (cΩ)²) Y² = (m A Ω²)²`. For a given Y this is a quadratic in
/// s = Ω²; returns its positive roots.
fn hb_frequencies(m: f64, c: f64, k: f64, k3: f64, a: f64, y: f64) -> Vec<f64> {
    let kk = k + 0.75 * k3 * y * y;
    let qa = m * m * (1.0 - a * a / (y * y));
    let qb = c * c - 2.0 * kk * m;
    let qc = kk * kk;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 || qa <= 0.0 {
        return vec![];
    }
    [
        (-qb - disc.sqrt()) / (2.0 * qa),
        (-qb + disc.sqrt()) / (2.0 * qa),
    ]
    .into_iter()
    .filter(|s| *s > 0.0)
    .map(|s| s.sqrt())
    .collect()
}

/// Duffing oscillator against first-order harmonic balance: the up-sweep jumps down where the
/// HB curve's upper branch turns (its right fold), the down-sweep jumps up at the lower fold,
/// and on the upper branch the amplitude matches HB. Tolerances: the fold must lie between
/// the two grid points of the jump, widened by 1 % for HB's truncation error (ε = ¾k3Y²/k
/// ≈ 0.5 here; the third harmonic is ~ε/32 of the response); amplitudes within 1.5 %.
#[test]
fn duffing_jumps_and_backbone_match_harmonic_balance() {
    let (m, k, zeta) = (1.0, TAU * TAU, 0.03);
    let k3 = 4.0 * k; // per m²: ¾ k3 Y² / k = 3 Y² with Y in m
    let c = 2.0 * zeta * (m * k).sqrt();
    let a = 0.02;
    let osc = Oscillator1 {
        mass_kg: m,
        damping_n_s_per_m: c,
        element: Arc::new(DuffingSpring {
            linear_stiffness_n_per_m: k,
            cubic_stiffness_n_per_m3: k3,
        }),
        stroke_limit_m: 10.0,
        end_stop: None,
    };
    // HB curve: scan Y on the right branch; the local min of Ω is the lower fold (jump up on a
    // down-sweep), the following local max the upper fold (jump down on an up-sweep).
    // Both roots per Y: `left` (below the backbone — the resonant upper branch of an
    // up-sweep lies here up to the tip) and `right` (above it: the unstable middle branch and
    // the lower branch).
    let mut left: Vec<(f64, f64)> = Vec::new();
    let mut right: Vec<(f64, f64)> = Vec::new();
    let mut y = a * 1.0001;
    while y < 2.0 {
        let w = hb_frequencies(m, c, k, k3, a, y);
        if let (Some(l), Some(r)) = (w.first(), w.last()) {
            left.push((y, *l / TAU));
            right.push((y, *r / TAU));
        }
        y *= 1.0005;
    }
    let mut lower_fold = None;
    let mut upper_fold = None;
    for i in 1..right.len() - 1 {
        let (p, q, r) = (right[i - 1].1, right[i].1, right[i + 1].1);
        if q < p && q <= r && lower_fold.is_none() {
            lower_fold = Some(right[i]);
        } else if q > p && q >= r && lower_fold.is_some() && upper_fold.is_none() {
            upper_fold = Some(right[i]);
        }
    }
    let (lower_fold, upper_fold) = (lower_fold.expect("bistable"), upper_fold.expect("bistable"));
    println!(
        "HB folds: lower {:.4} Hz (Y {:.4} m), upper {:.4} Hz (Y {:.4} m)",
        lower_fold.1, lower_fold.0, upper_fold.1, upper_fold.0
    );

    let f = log_grid(0.9, 1.5 * upper_fold.1, 70);
    let opts = TimeDomainOptions::default();
    let up = sweep_1dof(&osc, a, &f, SweepDirection::Up, &opts, &NoControl).unwrap();
    let down = sweep_1dof(&osc, a, &f, SweepDirection::Down, &opts, &NoControl).unwrap();
    let stroke = |p: &CurvePoint| p.relative_stroke_m.unwrap();
    // Up-sweep: last point before the amplitude falls by more than 2×.
    let j_up = (0..f.len() - 1)
        .find(|&i| stroke(&up[i]) > 2.0 * stroke(&up[i + 1]))
        .expect("up-sweep jumps down");
    let (fa, fb) = (f[j_up], f[j_up + 1]);
    println!("up-sweep jumps down between {fa:.4} and {fb:.4} Hz");
    assert!(
        fa <= upper_fold.1 * 1.01 && fb >= upper_fold.1 * 0.99,
        "HB fold {} not in [{fa}, {fb}]",
        upper_fold.1
    );
    // Down-sweep: first point (going down) after the amplitude rises by more than 2×.
    let j_dn = (1..f.len())
        .rev()
        .find(|&i| stroke(&down[i - 1]) > 2.0 * stroke(&down[i]))
        .expect("down-sweep jumps up");
    let (ga, gb) = (f[j_dn - 1], f[j_dn]);
    println!("down-sweep jumps up between {ga:.4} and {gb:.4} Hz");
    assert!(
        ga <= lower_fold.1 * 1.01 && gb >= lower_fold.1 * 0.99,
        "HB fold {} not in [{ga}, {gb}]",
        lower_fold.1
    );
    // Upper branch of the up-sweep between the folds: amplitude = HB's largest Y at that Ω.
    let mut worst = 0.0f64;
    for (i, p) in up.iter().enumerate().take(j_up + 1) {
        // Inside the bistable band only (HB's upper branch ends at its own fold).
        if f[i] < lower_fold.1 * 1.02 || f[i] > upper_fold.1 {
            continue;
        }
        // HB's upper-branch Y at this frequency: the largest Y on the right branch with Ω = f.
        let y_hb = left
            .windows(2)
            .chain(right.windows(2))
            .filter(|w| (w[0].1 - f[i]) * (w[1].1 - f[i]) <= 0.0)
            .map(|w| w[0].0 + (w[1].0 - w[0].0) * (f[i] - w[0].1) / (w[1].1 - w[0].1))
            .fold(0.0, f64::max);
        worst = worst.max((stroke(p) / y_hb - 1.0).abs());
        assert!(p.converged());
    }
    println!("upper branch vs HB: worst relative amplitude deviation {worst:.2e}");
    assert!(worst < 0.015, "{worst}");
    // Backbone: the last upper-branch point sits on Ω² = (k + ¾ k3 Y²)/m within 1.5 %.
    let y_top = stroke(&up[j_up]);
    let f_bb = ((k + 0.75 * k3 * y_top * y_top) / m).sqrt() / TAU;
    println!("backbone at Y = {y_top:.4} m: {f_bb:.4} Hz vs sweep {fa:.4} Hz");
    assert!((fa / f_bb - 1.0).abs() < 0.015);
}

/// Energy balance over a steady period: with y = z − z_b the work of the inertial forcing
/// m A Ω² sin Ωt equals the viscous dissipation ∮ c ẏ² dt, and the restoring force does no
/// net work. Trapezoid sums over the 64 periodic samples are exact for harmonics below 32, so
/// the residual is the steady-state tolerance (1e-4) plus the integration error: 1e-3.
#[test]
fn energy_balance_over_a_period() {
    let nsm = nsm_1hz();
    let osc = oscillator_with_damping_ratio(1000.0, Arc::new(nsm), 0.03, 0.285);
    for (a, f_hz) in [(0.01, 1.05), (0.025, 0.8), (0.025, 2.0)] {
        let r = periodic_response_1dof(&osc, a, f_hz, None, &TimeDomainOptions::default());
        assert_eq!(r.outcome, PointOutcome::Converged);
        let n = r.relative_velocity_m_per_s.len();
        let (w, dt) = (TAU * f_hz, r.period_s / n as f64);
        let (mut input, mut dissipated, mut elastic) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let t = (k + 1) as f64 * dt;
            let (y, v) = (r.relative_displacement_m[k], r.relative_velocity_m_per_s[k]);
            input += osc.mass_kg * a * w * w * (w * t).sin() * v * dt;
            dissipated += osc.damping_n_s_per_m * v * v * dt;
            elastic += nsm.total_force_n(y).unwrap() * v * dt;
        }
        println!("A = {a} m, {f_hz} Hz: input {input:.6e} J, dissipated {dissipated:.6e} J, elastic {elastic:.2e} J");
        assert!((input / dissipated - 1.0).abs() < 1e-3);
        assert!(elastic.abs() < 1e-3 * dissipated);
    }
}

/// Thesis §4.2.3.3 trends on the 1 Hz design: the peak moves up in frequency as the base
/// amplitude grows (both sweeps), and the down-sweep's amplification stays below the linear
/// system's with the same damping (1/(2ζ) ≈ 16.7) once the non-linearity is felt (10, 25 mm).
/// Not the thesis' claim but physics, and checked too: the up-sweep follows the upper branch
/// to the backbone, whose peak — forcing balanced by damping in quadrature, Y = m A Ω / c —
/// is T = √(1 + (Ω/(2ζω₀))²), *above* the linear peak whenever the peak shifts up (2 %:
/// grid resolution and the third harmonic).
#[test]
fn thesis_trends_peak_shifts_up_and_amplification_stays_below_linear() {
    let osc = oscillator_with_damping_ratio(1000.0, Arc::new(nsm_1hz()), 0.03, 0.285);
    let f = log_grid(0.7, 2.0, 50);
    let opts = TimeDomainOptions::default();
    let peak = |pts: &[CurvePoint]| {
        pts.iter()
            .filter(|p| p.converged())
            .fold((0.0, 0.0), |b, p| {
                if p.transmissibility.unwrap() > b.0 {
                    (p.transmissibility.unwrap(), p.frequency_hz)
                } else {
                    b
                }
            })
    };
    let mut last_up = 0.0;
    let mut last_down = 0.0;
    for a in [0.005, 0.010, 0.025] {
        let up = sweep_1dof(&osc, a, &f, SweepDirection::Up, &opts, &NoControl).unwrap();
        let down = sweep_1dof(&osc, a, &f, SweepDirection::Down, &opts, &NoControl).unwrap();
        let (pu, fu) = peak(&up);
        let (pd, fd) = peak(&down);
        println!("A = {a}: up peak {pu:.3} at {fu:.3} Hz, down peak {pd:.3} at {fd:.3} Hz");
        assert!(
            fu > last_up && fd > last_down,
            "peak frequency must grow with the amplitude"
        );
        last_up = fu;
        last_down = fd;
        if a >= 0.01 {
            assert!(
                pd < 1.0 / (2.0 * 0.03),
                "down-sweep amplification {pd} not below linear"
            );
        }
        if up.iter().all(|p| p.outcome != PointOutcome::StrokeExceeded) {
            let backbone = (1.0 + (fu / 1.0 / (2.0 * 0.03)).powi(2)).sqrt();
            assert!(
                (pu / backbone - 1.0).abs() < 0.02,
                "up-sweep peak {pu} vs backbone {backbone}"
            );
        }
    }
}

/// At 3 % damping and 25 mm the resonant branch of this design runs past 0.95 L: such points
/// are `stroke_exceeded` with no transmissibility, and the sweep recovers on the lower branch.
#[test]
fn stroke_exceedance_is_an_outcome_not_a_number() {
    let nsm = SpringPreloadedNsm {
        bar_length_m: 0.12,
        preload_compression_m: 0.04,
        ..nsm_1hz()
    };
    let osc = oscillator_with_damping_ratio(1000.0, Arc::new(nsm), 0.03, 0.95 * 0.12);
    let f = log_grid(0.8, 3.0, 25);
    let pts = sweep_1dof(
        &osc,
        0.025,
        &f,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    let exceeded: Vec<&CurvePoint> = pts
        .iter()
        .filter(|p| p.outcome == PointOutcome::StrokeExceeded)
        .collect();
    assert!(!exceeded.is_empty());
    for p in &exceeded {
        assert_eq!(
            (p.transmissibility, p.response_amplitude_m, p.converged()),
            (None, None, false)
        );
        assert!(p.relative_stroke_m.unwrap() >= 0.95 * 0.12 - 1e-12);
    }
    // The high-frequency end is isolated and converged again.
    let last = pts.last().unwrap();
    assert!(last.converged() && last.transmissibility.unwrap() < 0.5);
    // End stops instead: the contact spring holds the motion, no point is cut off.
    let stopped = Oscillator1 {
        end_stop: Some(EndStop {
            gap_m: 0.95 * 0.12 * 0.9,
            contact_stiffness_n_per_m: 1e3 * nsm.main_stiffness_n_per_m,
        }),
        ..osc
    };
    let pts = sweep_1dof(
        &stopped,
        0.025,
        &f,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    assert!(pts
        .iter()
        .all(|p| p.outcome != PointOutcome::StrokeExceeded));
    assert!(pts.iter().all(|p| p.relative_stroke_m.unwrap() < 0.12));
}

struct Recorder {
    progress: Mutex<Vec<f64>>,
    cancel_after: usize,
    cancelled: AtomicBool,
}

impl Control for Recorder {
    fn progress(&self, f: f64) {
        let mut p = self.progress.lock().unwrap();
        p.push(f);
        if p.len() >= self.cancel_after {
            self.cancelled.store(true, Ordering::SeqCst);
        }
    }
    fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::SeqCst)
    }
}

fn isolator_input() -> Value {
    let n = nsm_1hz();
    json!({
        "isolator": {"mass_kg": 1000.0, "main_stiffness_n_per_m": n.main_stiffness_n_per_m,
                     "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m,
                     "bar_length_m": 0.3, "preload_compression_m": 0.1},
        "frequencies_hz": {"start": 0.5, "stop": 3.0, "points": 12}
    })
}

/// The job: progress per point, monotone, ending at 1; cancellation between points;
/// deterministic output under rayon; report shape.
#[test]
fn job_progress_cancellation_determinism_and_report() {
    let rec = Recorder {
        progress: Mutex::new(vec![]),
        cancel_after: usize::MAX,
        cancelled: AtomicBool::new(false),
    };
    let r1 = run(Kind::NonlinearTransmissibility, &isolator_input(), &rec).unwrap();
    let p = rec.progress.lock().unwrap().clone();
    assert_eq!(
        p.len(),
        3 * 2 * 12,
        "one progress call per point of 3 amplitudes × 2 sweeps"
    );
    assert!(p.windows(2).all(|w| w[0] < w[1]) && *p.last().unwrap() == 1.0);
    let r2 = run(
        Kind::NonlinearTransmissibility,
        &isolator_input(),
        &NoControl,
    )
    .unwrap();
    assert_eq!(
        serde_json::to_string(&r1).unwrap(),
        serde_json::to_string(&r2).unwrap()
    );
    let res = &r1.result.to_value();
    assert_eq!(res["curves"].as_array().unwrap().len(), 6);
    let pt = &res["curves"][0]["points"][0];
    for f in [
        "frequency_hz",
        "response_amplitude_m",
        "transmissibility",
        "relative_stroke_m",
        "stable",
        "converged",
    ] {
        assert!(pt.get(f).is_some(), "point field {f}");
    }
    assert!(res["folds"].is_array());
    for plot in &r1.plots {
        assert_eq!(
            plot.spec["$schema"],
            "https://vega.github.io/schema/vega-lite/v5.json"
        );
    }
    assert!(!serde_json::to_string(&r1).unwrap().contains("NaN"));
    // Cancelled after 5 points: the job stops with Cancelled.
    let rec = Recorder {
        progress: Mutex::new(vec![]),
        cancel_after: 5,
        cancelled: AtomicBool::new(false),
    };
    let e = run(Kind::NonlinearTransmissibility, &isolator_input(), &rec).unwrap_err();
    assert_eq!(e, AnalysisError::Cancelled);
    assert!(rec.progress.lock().unwrap().len() < 3 * 2 * 12);
}

/// Both methods through the job: continuation gives folds and unstable points; the
/// time-domain and continuation peaks agree (stable branch at the peak, 1 %).
#[test]
fn job_continuation_method() {
    let mut input = isolator_input();
    input["method"] = json!("continuation");
    input["base_amplitudes_m"] = json!([0.01]);
    let r = run(Kind::NonlinearTransmissibility, &input, &NoControl).unwrap();
    let result = r.result.to_value();
    let curve = &result["curves"][0];
    assert_eq!(curve["method"], "continuation");
    assert!(curve["sweep"].is_null());
    assert!(
        result["folds"].as_array().unwrap().len() >= 2,
        "{}",
        r.summary
    );
    assert!(curve["points"]
        .as_array()
        .unwrap()
        .iter()
        .any(|p| p["stable"] == json!(false)));
}

#[test]
fn bad_input_names_the_field() {
    let check = |patch: &dyn Fn(&mut Value), pointer: &str| {
        let mut input = isolator_input();
        patch(&mut input);
        let e = analysis::validate(Kind::NonlinearTransmissibility, &input).unwrap_err();
        assert!(
            e.errors.iter().any(|x| x.pointer == pointer),
            "{pointer}: {e}"
        );
        assert!(run(Kind::NonlinearTransmissibility, &input, &NoControl).is_err());
    };
    check(
        &|v| v["isolator"]["mass_kg"] = json!(-1.0),
        "/isolator/mass_kg",
    );
    check(
        &|v| v["isolator"]["colour"] = json!("red"),
        "/isolator/colour",
    );
    check(
        &|v| v["isolator"]["preload_compression_m"] = json!(0.5),
        "/isolator/preload_compression_m",
    );
    check(&|v| v["method"] = json!("magic"), "/method");
    check(&|v| v["sweep"] = json!("sideways"), "/sweep");
    check(
        &|v| v["base_amplitudes_m"] = json!([0.01, 0.0]),
        "/base_amplitudes_m/1",
    );
    check(
        &|v| v["isolator"]["stroke_limit_m"] = json!(0.3),
        "/isolator/stroke_limit_m",
    );
    check(
        &|v| v["frequencies_hz"] = json!({"start": 0.0, "stop": 2.0, "points": 3}),
        "/frequencies_hz/start",
    );
    check(&|v| v["base_direction"] = json!("heave"), "/base_direction");
    check(
        &|v| v["isolator"]["damping_ratio"] = json!(0.0),
        "/isolator/damping_ratio",
    );
    let mut undamped = json!({"cabin": nsm_cabin(), "frequencies_hz": [1.0]});
    for m in undamped["cabin"]["mounts"].as_array_mut().unwrap() {
        m.as_object_mut().unwrap().remove("damping_ratio");
    }
    let e = analysis::validate(Kind::NonlinearTransmissibility, &undamped).unwrap_err();
    assert_eq!(e.errors[0].pointer, "/cabin/mounts");
    assert!(analysis::validate(Kind::NonlinearTransmissibility, &isolator_input()).is_ok());
}

/// A cabin with NSMs at four symmetric mounts (CoG over their centre, mounts in its plane):
/// heave is decoupled, so at small amplitude it is the SDOF k(0) isolator with the mounts'
/// 3 % damping.
fn nsm_cabin() -> Value {
    let k_req = TAU * TAU * 1000.0;
    let n = nsm_1hz();
    let nsm = json!({"main_stiffness_n_per_m": n.main_stiffness_n_per_m, "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m, "bar_length_m": 0.3, "preload_compression_m": 0.1});
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 1.2], "stiffness_n_per_m": [k_req, k_req, 0.0], "damping_ratio": 0.03, "nsm": nsm});
    json!({
        "mass_kg": 4000.0, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("fwd-port", 1.2, 1.0), mount("fwd-stbd", 1.2, -1.0), mount("aft-port", -1.2, 1.0), mount("aft-stbd", -1.2, -1.0)],
        "points": [{"name": "chair", "position_m": [0.5, 0.0, 2.2]}]
    })
}

/// 6 DOF, linear limit: heave at A = 10 µm against the SDOF closed form (0.5 %), the named
/// point moving with the CoG (no pitch/roll is excited), the builder's linearised stiffness
/// equal to the cabin's linear K (NSM k(0) in parallel).
#[test]
fn six_dof_heave_small_amplitude_is_the_linear_isolator() {
    let cabin = analysis::cabin::Cabin::from_json(&nsm_cabin(), "/cabin").unwrap();
    let c6 = Cabin6::from_cabin(&cabin);
    assert_eq!(c6.vertical_elements.len(), 4);
    let dk = (c6.stiffness_at_zero() - cabin.stiffness_matrix())
        .abs()
        .max();
    assert!(dk <= 1e-9 * cabin.stiffness_matrix().abs().max());
    let f = [0.5, 0.95, 1.0, 1.1, 2.0];
    let pts = sweep_6dof(
        &c6,
        2,
        1e-5,
        &f,
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    let mut worst = 0.0f64;
    for p in &pts {
        assert!(p.converged());
        let t = p.transmissibility.unwrap();
        worst = worst.max((t[2] / sdof_t(p.frequency_hz, 0.03) - 1.0).abs());
        let chair = p.point_amplitude_m.as_ref().unwrap()[0];
        assert!((chair[2] / p.response_amplitude.unwrap()[2] - 1.0).abs() < 1e-6);
        assert!(
            t[0] < 1e-6 && t[4] < 1e-6,
            "heave must not excite surge or pitch: {t:?}"
        );
    }
    println!("6 DOF heave, A → 0: worst relative deviation {worst:.2e}");
    assert!(worst < 5e-3);
}

/// 6 DOF: a large heave base motion at resonance exceeds the stroke; the point names a mount.
/// Surge excitation runs through the job with per-direction transmissibility.
#[test]
fn six_dof_stroke_flagged_with_the_mount_and_job_report() {
    let cabin = analysis::cabin::Cabin::from_json(&nsm_cabin(), "/cabin").unwrap();
    // Stroke limit 0.1 L = 30 mm: at 1 Hz and 10 mm the single (resonant) branch needs ~100 mm.
    let short = Cabin6::from_cabin_with(&cabin, 0.1, None);
    let pts = sweep_6dof(
        &short,
        2,
        0.01,
        &[1.0],
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    assert_eq!(pts[0].outcome, PointOutcome::StrokeExceeded);
    assert!(pts[0].critical_mount.is_some() && pts[0].transmissibility.is_none());

    let input = json!({"cabin": nsm_cabin(), "base_direction": "surge", "base_amplitudes_m": [0.01],
                       "sweep": "up", "frequencies_hz": [0.3, 0.6, 1.5, 4.0]});
    let r = run(Kind::NonlinearTransmissibility, &input, &NoControl).unwrap();
    let result = r.result.to_value();
    assert_eq!(result["base_direction"], "surge");
    let p = &result["curves"][0]["points"][3];
    assert!(
        p["transmissibility"][0].as_f64().unwrap() < 0.5,
        "isolated in surge at 4 Hz: {p}"
    );
    assert_eq!(result["points"][0], "chair");
    assert!(r.plots.len() == 2);
}

/// 6 DOF against the linear FRF of the lead's `frf` module (an independent implementation:
/// complex 6×6 solve of `(K − Ω²M + iΩC)⁻¹(K + iΩC)`): an asymmetric cabin (CoG off centre
/// and 1.2 m above the mounts, unequal mounts, modal damping on top of mount damping) at a
/// base amplitude of 10 µm, excited in surge, sway and heave. Every DOF's |q_i|/A and the
/// named point's translation must equal |H_ij| and |T_p H e_j| within 0.5 % wherever the
/// response is not negligible (> 1e-3 of the largest; tiny cross terms are compared to 1e-3
/// of it absolutely).
#[test]
fn six_dof_small_amplitude_matches_linear_frf_of_a_coupled_cabin() {
    let mut spec = nsm_cabin();
    spec["cog_m"] = json!([0.3, 0.15, 1.2]);
    spec["modal_damping_ratio"] = json!(0.01);
    for (i, m) in spec["mounts"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .enumerate()
    {
        m["position_m"][2] = json!(0.0);
        m["stiffness_n_per_m"] = json!([3.0e4 + 5.0e3 * i as f64, 4.0e4, 0.0]);
    }
    let cabin = analysis::cabin::Cabin::from_json(&spec, "/cabin").unwrap();
    let c6 = Cabin6::from_cabin(&cabin);
    let lin = analysis::frf::LinearSystem::new(&cabin).unwrap();
    let f = [0.4, 0.8, 1.1, 2.5];
    let mut worst = 0.0f64;
    for base in 0..3 {
        let pts = sweep_6dof(
            &c6,
            base,
            1e-5,
            &f,
            SweepDirection::Up,
            &TimeDomainOptions::default(),
            &NoControl,
        )
        .unwrap();
        for p in &pts {
            assert!(p.converged(), "{p:?}");
            let h = lin.evaluate(p.frequency_hz).unwrap().transmissibility;
            let t = p.transmissibility.unwrap();
            let hmax = (0..6).map(|i| h[(i, base)].norm()).fold(0.0, f64::max);
            for i in 0..6 {
                let hl = h[(i, base)].norm();
                if hl > 1e-3 * hmax {
                    worst = worst.max((t[i] / hl - 1.0).abs());
                } else {
                    assert!((t[i] - hl).abs() < 1e-3 * hmax, "DOF {i}: {} vs {hl}", t[i]);
                }
            }
            let tp = cabin.points()[0]
                .transform
                .map(|x| nalgebra::Complex::new(x, 0.0))
                * h;
            let pa = p.point_amplitude_m.as_ref().unwrap()[0];
            for ax in 0..3 {
                let hl = tp[(ax, base)].norm();
                if hl > 1e-3 * hmax {
                    worst = worst.max((pa[ax] / 1e-5 / hl - 1.0).abs());
                }
            }
        }
    }
    println!("6 DOF coupled cabin vs linear FRF: worst relative deviation {worst:.2e}");
    assert!(worst < 5e-3, "{worst}");
}

/// A stop request (cancel, budget) is honoured inside a frequency point, not only between
/// points: a one-point sweep whose control says "stop" from its second poll on — after the
/// sweep's own check before the point — comes back `Cancelled`, and polls it many times
/// during the integration (every 256 steps).
#[test]
fn a_stop_request_ends_a_sweep_inside_its_only_point() {
    struct StopAfterFirst(std::sync::atomic::AtomicUsize);
    impl Control for StopAfterFirst {
        fn is_cancelled(&self) -> bool {
            self.0.fetch_add(1, Ordering::SeqCst) >= 1
        }
    }
    let osc = oscillator_with_damping_ratio(1000.0, Arc::new(nsm_1hz()), 0.03, 0.285);
    let ctl = StopAfterFirst(std::sync::atomic::AtomicUsize::new(0));
    let r = sweep_1dof(
        &osc,
        0.005,
        &[0.9],
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &ctl,
    );
    assert!(matches!(r, Err(AnalysisError::Cancelled)), "{r:?}");
    // Polled before the point (1), inside it (2: the point is cut at that checkpoint) and by
    // the sweep after it (3); a sweep that polled only between points would stop at 2.
    assert_eq!(ctl.0.load(Ordering::SeqCst), 3);
    // Without a stop the same point converges: the cut was the stop's doing.
    let ok = sweep_1dof(
        &osc,
        0.005,
        &[0.9],
        SweepDirection::Up,
        &TimeDomainOptions::default(),
        &NoControl,
    )
    .unwrap();
    assert!(ok[0].converged(), "{ok:?}");
}
