//! Validation of the continuation method. Each test states its tolerance and
//! why; the figures obtained are recorded in VALIDATION.md, section "Nonlinear (continuation)".

use std::f64::consts::{PI, TAU};
use std::sync::Arc;

use analysis::dof::{Mat6, Vec6};
use analysis::nonlinear::continuation::{
    curve_1dof, curve_6dof, BifurcationKind, ContinuationCurve, ContinuationOptions, CurveOutcome,
};
use analysis::nonlinear::model::{DuffingSpring, EndStop, LinearSpring, Oscillator1, PointOutcome};
use nalgebra::{Complex, SMatrix};

use crate::support::{box_cabin, TestNsm};

const MASS_KG: f64 = 1000.0;

fn damping_3pct(k0: f64) -> f64 {
    2.0 * 0.03 * (MASS_KG * k0).sqrt()
}

fn nsm_oscillator(end_stop: Option<EndStop>) -> Oscillator1 {
    let nsm = TestNsm::thesis_like();
    Oscillator1 {
        mass_kg: MASS_KG,
        damping_n_s_per_m: damping_3pct(nsm.k0()),
        element: Arc::new(nsm),
        stroke_limit_m: 0.95 * nsm.l,
        end_stop,
    }
}

/// Closed-form base-excitation transmissibility of the linear SDOF (thesis eq. 26–27):
/// `|z/z_b| = √((k² + (cΩ)²) / ((k − mΩ²)² + (cΩ)²))`.
fn linear_t(m: f64, c: f64, k: f64, f_hz: f64) -> f64 {
    let w = TAU * f_hz;
    ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt()
}

fn converged_values(curve: &ContinuationCurve) -> Vec<(f64, f64)> {
    curve
        .points
        .iter()
        .filter(|p| p.outcome == PointOutcome::Converged)
        .map(|p| (p.frequency_hz, p.transmissibility.unwrap()))
        .collect()
}

/// Linear limit: a linear spring (k2 = 0 limit) and the NSM at vanishing amplitude give the
/// closed-form transmissibility within 0.5 % (linear-limit requirement). Expected agreement is far
/// better: HB is exact for a linear system, the only error is the sampled peak
/// (≤ (π/256)²/2 = 7.5e-5 relative).
#[test]
fn linear_limit_matches_closed_form_transmissibility() {
    let opts = ContinuationOptions::default();
    let k = TAU * TAU * MASS_KG;
    let c = damping_3pct(k);
    let lin = Oscillator1 {
        mass_kg: MASS_KG,
        damping_n_s_per_m: c,
        element: Arc::new(LinearSpring {
            stiffness_n_per_m: k,
        }),
        stroke_limit_m: 1.0,
        end_stop: None,
    };
    let nsm = TestNsm::thesis_like();
    let small = nsm_oscillator(None);
    for (osc, a, k_lin, label) in [
        (&lin, 0.01, k, "linear spring"),
        (&small, 1e-5, nsm.k0(), "NSM, A = 10 µm"),
    ] {
        let curve = curve_1dof(osc, a, 0.2, 10.0, &opts);
        assert_eq!(curve.outcome, CurveOutcome::Completed, "{label}");
        assert!(
            curve.folds.is_empty(),
            "{label}: a linear curve has no folds"
        );
        let mut worst = 0.0_f64;
        for (f, t) in converged_values(&curve) {
            let exact = linear_t(MASS_KG, c, k_lin, f);
            worst = worst.max((t - exact).abs() / exact);
        }
        let stable = curve.points.iter().all(|p| p.stable == Some(true));
        println!(
            "{label}: {} points, worst relative error {worst:.2e}",
            curve.points.len()
        );
        assert!(worst < 5e-3, "{label}: worst {worst}");
        assert!(
            worst < 2e-4,
            "{label}: expected sampling-limited agreement, got {worst}"
        );
        assert!(
            stable,
            "{label}: the linear damped oscillator is stable everywhere"
        );
        let last = curve.points.last().unwrap();
        assert!(
            (last.frequency_hz - 10.0).abs() < 1e-9
                && (curve.points[0].frequency_hz - 0.2).abs() < 1e-9
        );
    }
}

/// First-order harmonic balance of the base-excited Duffing oscillator
/// `m ÿ + c ẏ + k y + k3 y³ = m A Ω² sin Ωt` (Nayfeh & Mook 1979, §4.1; Worden & Tomlinson
/// 2001, §3.2): `[(k + ¾ k3 a²) − mΩ²]² a² + (cΩa)² = (mAΩ²)²`. For a given a it is a
/// quadratic in w = Ω²: `w²(m² − m²A²/a²) + w(c² − 2κm) + κ² = 0`, κ = k + ¾k3a².
/// Returns the roots (w−, w+) or None above the peak.
fn duffing_hb1_roots(m: f64, c: f64, k: f64, k3: f64, a_base: f64, a: f64) -> Option<(f64, f64)> {
    let kap = k + 0.75 * k3 * a * a;
    let qa = m * m - m * m * a_base * a_base / (a * a);
    let qb = c * c - 2.0 * kap * m;
    let qc = kap * kap;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    let (r1, r2) = ((-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa));
    Some((r1.min(r2), r1.max(r2)))
}

struct Duffing {
    m: f64,
    c: f64,
    k: f64,
    k3: f64,
    a_base: f64,
}

/// ζ = 2 %, 1 Hz linear, k3 = 3e5 N/m³: the peak shifts +25 %, two folds. (Base excitation
/// forces with m A Ω², and the energy bound gives a ≤ m A Ω / c; on the backbone
/// a ≈ Ω √(4m / 3k3) at large a, so the upper branch folds only if m A / c < √(4m / 3k3) —
/// k3 = 1e6 would never fold.) The third harmonic stays below 2 % of the first (checked
/// below), so first-order HB and the 7-harmonic solution differ by O((a3/a1)²) < 1 %.
fn duffing_case() -> Duffing {
    let m = MASS_KG;
    let k = TAU * TAU * m;
    Duffing {
        m,
        c: 2.0 * 0.02 * (k * m).sqrt(),
        k,
        k3: 3.0e5,
        a_base: 0.01,
    }
}

fn duffing_oscillator(d: &Duffing) -> Oscillator1 {
    Oscillator1 {
        mass_kg: d.m,
        damping_n_s_per_m: d.c,
        element: Arc::new(DuffingSpring {
            linear_stiffness_n_per_m: d.k,
            cubic_stiffness_n_per_m3: d.k3,
        }),
        stroke_limit_m: 10.0,
        end_stop: None,
    }
}

/// First-harmonic relative amplitude √(a1² + b1²) of point i.
fn first_harmonic(curve: &ContinuationCurve, i: usize) -> f64 {
    let h = &curve.diagnostics[i].harmonics_m;
    (h[1] * h[1] + h[2] * h[2]).sqrt()
}

/// Duffing backbone, jump frequencies and amplitudes against first-order HB. Tolerance 1 %
/// (requirement): at this nonlinearity the higher harmonics the 7-harmonic solution keeps shift
/// the folds by O((a3/a1)²) ≪ 1 %.
#[test]
fn duffing_backbone_and_jumps_match_first_order_harmonic_balance() {
    let d = duffing_case();
    let curve = curve_1dof(
        &duffing_oscillator(&d),
        d.a_base,
        0.2,
        10.0,
        &ContinuationOptions::default(),
    );
    assert_eq!(curve.outcome, CurveOutcome::Completed);
    assert_eq!(
        curve.folds.len(),
        2,
        "a hardening Duffing curve has two folds: {:?}",
        curve.folds
    );
    // Analytic: the peak a_max is where the two roots merge; along w+(a) for a < a_max the
    // jump-down fold is the local maximum of Ω, the jump-up fold the local minimum.
    let (mut lo, mut hi) = (1e-4, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if duffing_hb1_roots(d.m, d.c, d.k, d.k3, d.a_base, mid).is_some() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let a_max = lo;
    let n = 400_000;
    let (mut f_down, mut f_up, mut a_down, mut a_up) = (0.0_f64, f64::INFINITY, 0.0, 0.0);
    let mut prev = f64::NAN;
    let mut rising = true;
    for i in 1..n {
        let a = a_max * (1.0 - i as f64 / n as f64);
        let Some((_, wp)) = duffing_hb1_roots(d.m, d.c, d.k, d.k3, d.a_base, a) else {
            continue;
        };
        let f = wp.sqrt() / TAU;
        if prev.is_finite() {
            if rising && f < prev {
                (f_down, a_down) = (prev, a);
                rising = false;
            } else if !rising && f > prev && f_up.is_infinite() {
                (f_up, a_up) = (prev, a);
            }
        }
        prev = f;
    }
    let backbone_f = ((d.k + 0.75 * d.k3 * a_max * a_max) / d.m).sqrt() / TAU;
    // Continuation: folds in arclength order are jump-down (upper) then jump-up (lower).
    let (fd, fu) = (&curve.folds[0], &curve.folds[1]);
    assert!(fd.frequency_hz > fu.frequency_hz);
    let (imax, _) = curve
        .diagnostics
        .iter()
        .enumerate()
        .map(|(i, _)| (i, first_harmonic(&curve, i)))
        .fold((0, 0.0), |b, x| if x.1 > b.1 { x } else { b });
    let a_max_hb = first_harmonic(&curve, imax);
    let f_peak_hb = curve.points[imax].frequency_hz;
    let err_down = (fd.frequency_hz - f_down).abs() / f_down;
    let err_up = (fu.frequency_hz - f_up).abs() / f_up;
    let err_amax = (a_max_hb - a_max).abs() / a_max;
    let err_backbone = (f_peak_hb - backbone_f).abs() / backbone_f;
    println!(
        "jump-down {:.5} Hz vs HB1 {f_down:.5} ({err_down:.2e}); jump-up {:.5} Hz vs {f_up:.5} ({err_up:.2e}); \
         a_max {a_max_hb:.5} vs {a_max:.5} ({err_amax:.2e}); peak f {f_peak_hb:.5} vs backbone {backbone_f:.5} ({err_backbone:.2e}); \
         a at folds HB1 {a_down:.4}/{a_up:.4}",
        fd.frequency_hz, fu.frequency_hz
    );
    assert!(err_down < 0.01 && err_up < 0.01 && err_amax < 0.01 && err_backbone < 0.01);
    // The regime claim: third harmonic below 2 % of the first everywhere on the curve.
    let mut worst_h3 = 0.0_f64;
    for (i, dg) in curve.diagnostics.iter().enumerate() {
        let h3 = (dg.harmonics_m[5].powi(2) + dg.harmonics_m[6].powi(2)).sqrt();
        worst_h3 = worst_h3.max(h3 / first_harmonic(&curve, i));
    }
    println!("largest a3/a1 on the curve: {worst_h3:.2e}");
    assert!(worst_h3 < 0.02);
    // Stable-branch amplitudes against HB1 at the same frequency: the HB1 root on the same
    // branch is the closest one.
    let mut worst = 0.0_f64;
    for (i, p) in curve.points.iter().enumerate() {
        // Stable branches away from the folds (2 % in frequency): at a fold the amplitude
        // goes like √(f_fold − f), so the 0.3 % fold shift of the higher harmonics is
        // amplified without bound there — the folds themselves are compared above.
        let near_fold = curve
            .folds
            .iter()
            .any(|fo| (p.frequency_hz / fo.frequency_hz - 1.0).abs() < 0.02);
        if p.stable != Some(true) || near_fold {
            continue;
        }
        let w = (TAU * p.frequency_hz).powi(2);
        // Solve the HB1 relation for a at this Ω by bisection near the HB solution.
        let a_hb = first_harmonic(&curve, i);
        let resid = |a: f64| {
            let kap = d.k + 0.75 * d.k3 * a * a;
            ((kap - d.m * w).powi(2) + d.c * d.c * w) * a * a - (d.m * d.a_base * w).powi(2)
        };
        let (mut lo, mut hi) = (a_hb * 0.97, a_hb * 1.03);
        if resid(lo) * resid(hi) > 0.0 {
            continue; // near a fold both roots are inside the bracket; covered by the fold check
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if resid(lo) * resid(mid) <= 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        worst = worst.max((lo - a_hb).abs() / a_hb);
    }
    println!("worst stable-branch first-harmonic amplitude difference vs HB1: {worst:.2e}");
    assert!(worst < 0.01);
}

/// Stability: points strictly between the folds (traversed backwards in frequency) are
/// unstable, points on the forward-traversed branches stable. Exact criterion, no tolerance
/// (points adjacent to a fold, where the multiplier is within the RK4 error of 1, are
/// skipped by the strictness of the neighbour test).
#[test]
fn points_between_folds_are_unstable_and_the_rest_stable() {
    let d = duffing_case();
    for (osc, a) in [
        (duffing_oscillator(&d), d.a_base),
        (nsm_oscillator(None), 0.010),
    ] {
        let curve = curve_1dof(&osc, a, 0.2, 10.0, &ContinuationOptions::default());
        assert_eq!(curve.folds.len(), 2, "{:?}", curve.outcome);
        let f: Vec<f64> = curve.points.iter().map(|p| p.frequency_hz).collect();
        let (mut n_back, mut n_fwd) = (0, 0);
        for i in 1..f.len() - 1 {
            let st = curve.points[i].stable.expect("stability computed");
            if f[i - 1] > f[i] && f[i] > f[i + 1] {
                n_back += 1;
                assert!(
                    !st,
                    "point {i} at {} Hz between the folds is reported stable",
                    f[i]
                );
                assert!(f[i] > curve.folds[1].frequency_hz && f[i] < curve.folds[0].frequency_hz);
            } else if f[i - 1] < f[i] && f[i] < f[i + 1] {
                n_fwd += 1;
                assert!(
                    st,
                    "point {i} at {} Hz on a forward branch is reported unstable",
                    f[i]
                );
            }
        }
        println!("{n_back} unstable middle-branch points, {n_fwd} stable");
        assert!(n_back >= 3);
    }
}

/// Energy balance over a period: the work of the base force equals the energy dissipated by
/// the damper, `∮ c ẏ² dt = ∮ m A Ω² sin(Ωt) ẏ dt`, evaluated on a 4096-point grid from the
/// reported harmonics — independent of the AFT grid. Tolerance 1e-8 relative (requirement): for
/// the Duffing law F(y)ẏ is a trigonometric polynomial of degree 4H < N, so the conservative
/// work vanishes exactly and only the Newton tolerance (1e-10) remains; the NSM's is
/// spectrally small at these amplitudes.
#[test]
fn energy_balance_over_a_period() {
    let d = duffing_case();
    let cases = [
        (duffing_oscillator(&d), d.a_base, "Duffing"),
        (nsm_oscillator(None), 0.005, "NSM 5 mm"),
    ];
    for (osc, a, label) in cases {
        let curve = curve_1dof(&osc, a, 0.2, 10.0, &ContinuationOptions::default());
        let mut worst = 0.0_f64;
        for (p, dg) in curve.points.iter().zip(&curve.diagnostics) {
            let w = TAU * p.frequency_hz;
            let h = &dg.harmonics_m;
            let nh = (h.len() - 1) / 2;
            let n = 4096;
            let (mut diss, mut input) = (0.0, 0.0);
            for j in 0..n {
                let th = TAU * j as f64 / n as f64;
                let mut yd = 0.0;
                for k in 1..=nh {
                    let kw = k as f64 * w;
                    yd += -kw * h[2 * k - 1] * (k as f64 * th).sin()
                        + kw * h[2 * k] * (k as f64 * th).cos();
                }
                diss += osc.damping_n_s_per_m * yd * yd;
                input += osc.mass_kg * a * w * w * th.sin() * yd;
            }
            worst = worst.max((diss - input).abs() / input.abs());
        }
        println!(
            "{label}: worst relative energy imbalance {worst:.2e} over {} points",
            curve.points.len()
        );
        assert!(worst < 1e-8, "{label}: {worst}");
    }
}

/// Thesis §4.2.3.3 / §4.2.4 trends for the NSM at 5, 10, 25 mm. Reproduced: the peak moves
/// up in frequency as the amplitude grows, and at 25 mm the resonant branch runs out of
/// stroke (docs/design.md) with the amplification below the linear peak (0.73 of it here; the
/// thesis says "about half"). NOT reproduced at 5 and 10 mm, and asserted the other way
/// because the physics of this model says so: with a fixed viscous c the period energy
/// balance bounds the relative first harmonic by a₁ ≤ m A Ω / c, and a hardening peak that
/// does not run out of stroke sits on that bound at its *higher* frequency, so it exceeds
/// the linear peak by about f_peak / f₀ (+3.4 % at 5 mm, +25.5 % at 10 mm). Tolerances: the
/// bound is exact (1e-9 slack for round-off); "on the bound" within 2 % (higher harmonics,
/// sampled peak).
#[test]
fn thesis_trends_peak_frequency_rises_and_amplitude_follows_the_damping_bound() {
    let nsm = TestNsm::thesis_like();
    let osc = nsm_oscillator(None);
    let f0 = (nsm.k0() / MASS_KG).sqrt() / TAU;
    let linear_peak = (0..20_000)
        .map(|i| {
            linear_t(
                MASS_KG,
                osc.damping_n_s_per_m,
                nsm.k0(),
                0.5 + i as f64 * 1e-4,
            )
        })
        .fold(0.0, f64::max);
    let mut last_f = 0.0;
    for a in [0.005, 0.010, 0.025] {
        let curve = curve_1dof(&osc, a, 0.2, 10.0, &ContinuationOptions::default());
        let (mut i_peak, mut t_peak) = (0, 0.0);
        for (i, p) in curve.points.iter().enumerate() {
            if let Some(t) = p.transmissibility {
                if t > t_peak {
                    (i_peak, t_peak) = (i, t);
                }
            }
        }
        let f_peak = curve.points[i_peak].frequency_hz;
        let mut worst_bound = 0.0_f64;
        for (i, p) in curve.points.iter().enumerate() {
            if p.outcome != PointOutcome::Converged {
                continue;
            }
            let bound = MASS_KG * a * TAU * p.frequency_hz / osc.damping_n_s_per_m;
            worst_bound = worst_bound.max(first_harmonic(&curve, i) / bound);
        }
        let at_peak =
            first_harmonic(&curve, i_peak) / (MASS_KG * a * TAU * f_peak / osc.damping_n_s_per_m);
        println!(
            "A = {a} m: {:?}, {} points, peak T {t_peak:.3} at {f_peak:.4} Hz (linear {linear_peak:.3} at {f0:.4} Hz, ratio {:.4}, f ratio {:.4}), a1/bound max {worst_bound:.6}, at peak {at_peak:.4}, folds {:?}",
            curve.outcome,
            curve.points.len(),
            t_peak / linear_peak,
            f_peak / f0,
            curve.folds
        );
        assert!(
            f_peak > last_f * 1.01,
            "peak frequency must grow with amplitude"
        );
        assert!(
            worst_bound <= 1.0 + 1e-9,
            "energy bound violated: {worst_bound}"
        );
        if a < 0.02 {
            assert!(
                at_peak > 0.98,
                "the hardening peak sits on the damping bound: {at_peak}"
            );
            assert!(t_peak > linear_peak, "so it exceeds the linear peak");
        } else {
            assert!(
                matches!(curve.outcome, CurveOutcome::StrokeExceeded { .. }),
                "25 mm runs out of stroke"
            );
            assert!(
                t_peak < linear_peak,
                "stroke-limited: below the linear peak"
            );
        }
        last_f = f_peak;
    }
}

/// Stroke: without end stops the branch ends exactly at 0.95 L with a `stroke_exceeded`
/// point and no transmissibility, and no reported point ever reaches |y| ≥ L. With end stops
/// the curve runs on through the contact. Tolerance on the located stroke 1e-6 relative (event located to
/// 1e-9 in the ratio; the fine-grid peak is what the event measures).
#[test]
fn stroke_limit_ends_the_branch_and_end_stops_carry_it() {
    let opts = ContinuationOptions::default();
    let nsm = TestNsm::thesis_like();
    let curve = curve_1dof(&nsm_oscillator(None), 0.05, 0.2, 10.0, &opts);
    let CurveOutcome::StrokeExceeded { frequency_hz, .. } = curve.outcome else {
        panic!("expected stroke exceeded, got {:?}", curve.outcome)
    };
    let last = curve.points.last().unwrap();
    assert_eq!(last.outcome, PointOutcome::StrokeExceeded);
    assert!(last.transmissibility.is_none() && last.response_amplitude_m.is_none());
    assert_eq!(last.frequency_hz, frequency_hz);
    let s = last.relative_stroke_m.unwrap();
    assert!((s - 0.95 * nsm.l).abs() < 1e-6 * nsm.l, "stroke {s}");
    for p in &curve.points[..curve.points.len() - 1] {
        assert_eq!(p.outcome, PointOutcome::Converged);
        assert!(p.relative_stroke_m.unwrap() < 0.95 * nsm.l);
    }
    println!(
        "stroke exceeded at {frequency_hz:.4} Hz after {} points",
        curve.points.len()
    );
    // The rest of the curve comes from f_stop downwards: the stable isolation branch, its
    // fold (the jump-up frequency), then the unstable branch until it reaches the stroke too.
    let rb = curve
        .return_branch
        .as_ref()
        .expect("return branch after a stroke stop");
    assert_eq!(rb.points[0].frequency_hz, 10.0);
    assert!(
        matches!(rb.outcome, CurveOutcome::StrokeExceeded { .. }),
        "{:?}",
        rb.outcome
    );
    assert_eq!(rb.folds.len(), 1);
    let f_jump_up = rb.folds[0].frequency_hz;
    assert!(
        f_jump_up < frequency_hz,
        "jump-up {f_jump_up} below the stroke stop {frequency_hz}"
    );
    let last = rb.points.last().unwrap();
    assert_eq!(last.outcome, PointOutcome::StrokeExceeded);
    assert!((last.relative_stroke_m.unwrap() - 0.95 * nsm.l).abs() < 1e-6 * nsm.l);
    let f: Vec<f64> = rb.points.iter().map(|p| p.frequency_hz).collect();
    for i in 1..f.len() - 2 {
        let st = rb.points[i].stable.unwrap();
        if f[i - 1] > f[i] && f[i] > f[i + 1] {
            assert!(
                st,
                "return branch above the fold is the stable isolation branch, {} Hz",
                f[i]
            );
        } else if f[i - 1] < f[i] && f[i] < f[i + 1] {
            assert!(
                !st,
                "after the fold it is the unstable middle branch, {} Hz",
                f[i]
            );
        }
    }
    println!(
        "50 mm return branch: {} points from 10 Hz, jump-up fold {f_jump_up:.4} Hz, ends {:?}",
        rb.points.len(),
        rb.outcome
    );
    // End stops at 0.9 L, contact 100 k(0), at 25 mm: without them the branch ends at the
    // stroke limit; with them it runs on through the contact (more folds), until the upper
    // branch needs |y| → L — reported as DomainLimit, never as a point beyond L.
    let free = curve_1dof(&nsm_oscillator(None), 0.025, 0.2, 10.0, &opts);
    let CurveOutcome::StrokeExceeded {
        frequency_hz: f_free,
        ..
    } = free.outcome
    else {
        panic!("{:?}", free.outcome)
    };
    let stop = EndStop {
        gap_m: 0.9 * nsm.l,
        contact_stiffness_n_per_m: 100.0 * nsm.k0(),
    };
    let curve = curve_1dof(&nsm_oscillator(Some(stop)), 0.025, 0.2, 10.0, &opts);
    let max_stroke = curve
        .points
        .iter()
        .map(|p| p.relative_stroke_m.unwrap())
        .fold(0.0, f64::max);
    let f_last = curve.points.last().unwrap().frequency_hz;
    println!(
        "25 mm: free branch stroke-limited at {f_free:.4} Hz; with end stops {:?}, {} points, last {f_last:.4} Hz, max stroke {max_stroke:.5} m, {} folds",
        curve.outcome,
        curve.points.len(),
        curve.folds.len()
    );
    assert!(
        matches!(
            curve.outcome,
            CurveOutcome::Completed | CurveOutcome::DomainLimit { .. }
        ),
        "{:?}",
        curve.outcome
    );
    assert!(curve
        .points
        .iter()
        .all(|p| p.outcome == PointOutcome::Converged));
    assert!(
        f_last > f_free,
        "the stops carry the branch past the free stroke limit"
    );
    assert!(
        max_stroke > stop.gap_m && max_stroke < nsm.l,
        "max stroke {max_stroke}"
    );
    // Ten times stiffer stops are under-resolved by 64 AFT samples: the discrete curve
    // closes on itself between two folds. That must end explicitly, not circle to max_points.
    let stiff = EndStop {
        gap_m: 0.9 * nsm.l,
        contact_stiffness_n_per_m: 1000.0 * nsm.k0(),
    };
    let c = curve_1dof(&nsm_oscillator(Some(stiff)), 0.025, 0.2, 10.0, &opts);
    println!(
        "stiff stops: {:?}, {} points, {} folds",
        c.outcome,
        c.points.len(),
        c.folds.len()
    );
    assert!(c.points.len() < opts.max_points / 2, "{:?}", c.outcome);
    assert!(!matches!(c.outcome, CurveOutcome::MaxPoints { .. }));
}

/// H = 7 (default) against H = 15 (128 samples) on the NSM: at 10 mm (peak stroke 0.7 L)
/// the fold frequencies and amplitudes agree to 1e-3 (they are refined to |τ_f| < 1e-10, so
/// the difference is truncation only); at 25 mm, up to the stroke limit, see below.
#[test]
fn harmonic_truncation_is_converged_for_the_nsm() {
    let osc = nsm_oscillator(None);
    let base = ContinuationOptions::default();
    let fine = ContinuationOptions {
        harmonics: 15,
        time_samples: 128,
        ..base.clone()
    };
    let c7 = curve_1dof(&osc, 0.01, 0.2, 10.0, &base);
    let c15 = curve_1dof(&osc, 0.01, 0.2, 10.0, &fine);
    assert_eq!(c7.folds.len(), c15.folds.len());
    let mut worst = 0.0_f64;
    for (a, b) in c7.folds.iter().zip(&c15.folds) {
        worst = worst.max((a.frequency_hz - b.frequency_hz).abs() / b.frequency_hz);
        worst = worst
            .max((a.response_amplitude_m - b.response_amplitude_m).abs() / b.response_amplitude_m);
    }
    println!(
        "H=7 vs H=15: worst fold difference {worst:.2e}; folds {:?}",
        c7.folds
    );
    assert!(worst < 1e-3);
    // Up to the stroke limit (25 mm: the branch reaches 0.95 L, where the NSM stiffness is
    // 32× its far-field value): the located stroke frequency and the last transmissibility.
    let s7 = curve_1dof(&osc, 0.025, 0.2, 10.0, &base);
    let s15 = curve_1dof(&osc, 0.025, 0.2, 10.0, &fine);
    let (
        CurveOutcome::StrokeExceeded {
            frequency_hz: f7, ..
        },
        CurveOutcome::StrokeExceeded {
            frequency_hz: f15, ..
        },
    ) = (&s7.outcome, &s15.outcome)
    else {
        panic!("{:?} {:?}", s7.outcome, s15.outcome)
    };
    let last_t = |c: &ContinuationCurve| {
        c.points
            .iter()
            .rev()
            .find_map(|p| p.transmissibility)
            .unwrap()
    };
    let d_f = (f7 - f15).abs() / f15;
    let d_t = (last_t(&s7) - last_t(&s15)).abs() / last_t(&s15);
    println!("25 mm: stroke frequency H=7 {f7:.6} vs H=15 {f15:.6} ({d_f:.2e}); last T {:.5} vs {:.5} ({d_t:.2e})", last_t(&s7), last_t(&s15));
    // Near 0.95 L the force is spiky and the amplitude steep in frequency: H = 7 truncation
    // is a few 1e-3 there (measured 3.3e-3 in the located frequency, 1.1e-3 in T), still
    // well inside the 1 % the two methods must agree to. Guard: 5e-3 and 2e-3.
    assert!(d_f < 5e-3 && d_t < 2e-3);
}

#[test]
fn invalid_input_is_an_explicit_outcome() {
    let osc = nsm_oscillator(None);
    let opts = ContinuationOptions::default();
    for (a, f0, f1) in [
        (0.0, 0.2, 10.0),
        (0.01, 10.0, 0.2),
        (f64::NAN, 0.2, 10.0),
        (0.01, 0.0, 1.0),
    ] {
        let c = curve_1dof(&osc, a, f0, f1, &opts);
        assert!(
            matches!(c.outcome, CurveOutcome::InvalidInput { .. }),
            "{a} {f0} {f1}"
        );
        assert!(c.points.is_empty());
    }
    let bad = ContinuationOptions {
        harmonics: 0,
        ..opts.clone()
    };
    assert!(matches!(
        curve_1dof(&osc, 0.01, 0.2, 10.0, &bad).outcome,
        CurveOutcome::InvalidInput { .. }
    ));
}

#[test]
fn curves_are_deterministic() {
    let osc = nsm_oscillator(None);
    let opts = ContinuationOptions::default();
    assert_eq!(
        curve_1dof(&osc, 0.01, 0.2, 10.0, &opts),
        curve_1dof(&osc, 0.01, 0.2, 10.0, &opts)
    );
}

// ---------------------------------------------------------------- 6 DOF

/// `H(Ω) = (K − Ω²M + iΩC)⁻¹ (K + iΩC)` (docs/design.md, Linear transfer functions).
fn linear_h(m: &Mat6, c: &Mat6, k: &Mat6, f_hz: f64) -> SMatrix<Complex<f64>, 6, 6> {
    let w = TAU * f_hz;
    let cx = |a: &Mat6, s: Complex<f64>| a.map(|v| Complex::new(v, 0.0) * s);
    let one = Complex::new(1.0, 0.0);
    let dyn_ = cx(k, one) - cx(m, Complex::new(w * w, 0.0)) + cx(c, Complex::new(0.0, w));
    let rhs = cx(k, one) + cx(c, Complex::new(0.0, w));
    dyn_.try_inverse().expect("regular dynamic stiffness") * rhs
}

/// Heave curve at small amplitude (10 µm) against the linear 6×6 transmissibility with
/// k(0): within 0.5 % (requirement) on every DOF that responds (|H| > 1e-6), and the other DOFs
/// stay at zero (symmetric cabin).
#[test]
fn six_dof_heave_small_amplitude_matches_linear_transmissibility() {
    let bc = box_cabin();
    let a = 1e-5;
    let curve = curve_6dof(&bc.cabin, 2, a, 0.2, 10.0, &ContinuationOptions::default());
    assert_eq!(curve.outcome, CurveOutcome::Completed);
    let mut worst = 0.0_f64;
    for p in &curve.points {
        let h = linear_h(
            &bc.cabin.mass,
            &bc.cabin.damping,
            &bc.k_total,
            p.frequency_hz,
        );
        let t = p.transmissibility.unwrap();
        for dof in 0..6 {
            let exact = h[(dof, 2)].norm();
            if exact > 1e-6 {
                worst = worst.max((t[dof] - exact).abs() / exact);
            } else {
                assert!(t[dof] < 1e-6, "dof {dof}: {}", t[dof]);
            }
        }
        assert_eq!(p.stable, Some(true));
        let pts = p.point_amplitude_m.as_ref().unwrap();
        assert_eq!(pts.len(), 4);
        // Pure heave: every corner moves vertically with the CoG.
        for pk in pts {
            assert!((pk[2] - t[2] * a).abs() < 1e-9 * (1.0 + t[2] * a) + 1e-12);
        }
    }
    println!(
        "6 DOF heave, A = 10 µm: {} points, worst relative error {worst:.2e}",
        curve.points.len()
    );
    assert!(worst < 5e-3);
}

/// Larger heave amplitude (10 mm, two folds): the 6-DOF heave response of the symmetric
/// cabin equals the 1-DOF curve of one mount (m/4 per NSM) — the same physics by a
/// different assembly (6×6 matrices, four elements through t_z) — to 1e-6 in the fold
/// frequencies and amplitudes (both are refined to |τ_f| < 1e-10, so only round-off and the
/// continuation path differ). Stability differs where it should: the 12×12 monodromy also
/// sees the rocking modes. Stroke limits are flagged with the mount.
#[test]
fn six_dof_heave_reduces_to_the_one_dof_isolator() {
    let bc = box_cabin();
    let opts = ContinuationOptions::default();
    let c6 = curve_6dof(&bc.cabin, 2, 0.010, 0.2, 10.0, &opts);
    let c1 = curve_1dof(&nsm_oscillator(None), 0.010, 0.2, 10.0, &opts);
    assert_eq!(c6.outcome, CurveOutcome::Completed);
    assert_eq!(c6.folds.len(), 2);
    assert_eq!(c6.folds.len(), c1.folds.len());
    // Same frequency sequence (same path), and every heave instability of the 1-DOF model
    // is one of the cabin too.
    assert_eq!(c6.points.len(), c1.points.len());
    for (a, b) in c6.points.iter().zip(&c1.points) {
        assert!((a.frequency_hz - b.frequency_hz).abs() < 1e-9 * b.frequency_hz);
        if b.stable == Some(false) {
            assert_eq!(a.stable, Some(false), "at {} Hz", b.frequency_hz);
        }
    }
    // The cabin has one more instability: before its fold the upper heave branch loses
    // stability to rocking (roll/pitch, driven parametrically by the NSM stiffness that the
    // heave motion modulates). The critical multipliers are a complex pair near −1 (measured
    // −1.0014 ± 0.076i at the first unstable point), so the kind is Neimark–Sacker; the
    // multiplier is independent of the RK4 step count (1e-6 at 40 vs 200 steps per natural
    // period, measured) and the growth is confirmed by direct integration below.
    println!("6 DOF heave 10 mm: bifurcations {:?}", c6.bifurcations);
    assert!(c1.bifurcations.is_empty());
    assert_eq!(c6.bifurcations.len(), 1);
    let bp = &c6.bifurcations[0];
    assert_eq!(bp.kind, BifurcationKind::NeimarkSacker);
    assert!(!bp.becomes_stable);
    assert!(
        bp.frequency_hz > c6.folds[1].frequency_hz && bp.frequency_hz < c6.folds[0].frequency_hz
    );
    // Lock the rocking DOFs (roll/pitch stiffness ×~100, modes near 8 Hz, far from the
    // parametric resonance) and the cabin's stability is the 1-DOF one point by point.
    let mut stiff = bc.cabin.clone();
    stiff.linear_stiffness[(3, 3)] += 1e7;
    stiff.linear_stiffness[(4, 4)] += 1e7;
    let c6s = curve_6dof(&stiff, 2, 0.010, 0.2, 10.0, &opts);
    assert!(c6s.bifurcations.is_empty(), "{:?}", c6s.bifurcations);
    for (a, b) in c6s.points.iter().zip(&c1.points) {
        assert_eq!(a.stable, b.stable, "locked rocking, {} Hz", b.frequency_hz);
    }
    for (a, b) in c6.folds.iter().zip(&c1.folds) {
        assert!(
            (a.frequency_hz - b.frequency_hz).abs() < 1e-6 * b.frequency_hz,
            "{a:?} vs {b:?}"
        );
        assert!(
            (a.response_amplitude_m - b.response_amplitude_m).abs() < 1e-6 * b.response_amplitude_m
        );
    }
    // Stroke exceedance names a mount.
    let big = curve_6dof(&bc.cabin, 2, 0.05, 0.2, 10.0, &opts);
    match &big.outcome {
        CurveOutcome::StrokeExceeded {
            mount: Some(m),
            frequency_hz,
        } => {
            let last = big.points.last().unwrap();
            assert_eq!(last.outcome, PointOutcome::StrokeExceeded);
            assert!(last.transmissibility.is_none());
            assert_eq!(last.critical_mount.as_deref(), Some(m.as_str()));
            println!("6 DOF heave 50 mm: stroke exceeded at {frequency_hz:.4} Hz on {m}");
            let rb = big.return_branch.as_ref().expect("return branch");
            assert_eq!(rb.points[0].frequency_hz, 10.0);
            assert!(
                rb.points[0].transmissibility.unwrap()[2] < 0.05,
                "isolated at 10 Hz"
            );
            assert!(
                matches!(
                    &rb.outcome,
                    CurveOutcome::StrokeExceeded { mount: Some(_), .. }
                ),
                "{:?}",
                rb.outcome
            );
        }
        other => panic!("expected stroke exceedance with a mount, got {other:?}"),
    }
    let _ = PI;
}

/// Surge excitation couples surge and pitch (mounts below the CoG): the curve completes at
/// 5 mm and reports the coupled DOFs; small amplitude matches the linear H column 0.
#[test]
fn six_dof_surge_matches_linear_at_small_amplitude() {
    let bc = box_cabin();
    let a = 1e-5;
    let curve = curve_6dof(&bc.cabin, 0, a, 0.2, 10.0, &ContinuationOptions::default());
    assert_eq!(curve.outcome, CurveOutcome::Completed);
    let mut worst = 0.0_f64;
    for p in &curve.points {
        let h = linear_h(
            &bc.cabin.mass,
            &bc.cabin.damping,
            &bc.k_total,
            p.frequency_hz,
        );
        let t = p.transmissibility.unwrap();
        for dof in [0, 4] {
            let exact = h[(dof, 0)].norm();
            worst = worst.max((t[dof] - exact).abs() / exact);
        }
    }
    println!(
        "6 DOF surge, A = 10 µm: {} points, worst relative error {worst:.2e}",
        curve.points.len()
    );
    assert!(worst < 5e-3);
}

/// Direct check of the 6-DOF Floquet result with the full nonlinear equations: start on the
/// HB orbit plus a 1e-7 rad roll/pitch perturbation, integrate 250 periods (RK4, 400 steps
/// per period — independent of the monodromy code; growth stays < 1e-3 rad, linear regime),
/// and compare the rocking envelope's growth per period with the largest multiplier.
/// Tolerance 1 % on the per-period rate: the envelope is read from window maxima, which
/// converge to |μ| only as the dominant pair takes over.
#[test]
fn six_dof_rocking_instability_is_confirmed_by_direct_integration() {
    let bc = box_cabin();
    let a = 0.010;
    let curve = curve_6dof(&bc.cabin, 2, a, 0.2, 10.0, &ContinuationOptions::default());
    let minv = bc.cabin.mass.try_inverse().unwrap();
    let mut checked = 0;
    for (p, dg) in curve.points.iter().zip(&curve.diagnostics) {
        let mu = dg.floquet_multiplier_max.unwrap();
        // One clearly unstable and one clearly stable point on the upper branch.
        let f = p.frequency_hz;
        let want =
            (mu > 1.02 && checked == 0) || (mu < 0.99 && mu > 0.95 && f > 1.13 && checked == 1);
        if !want {
            continue;
        }
        let w = TAU * f;
        let h = &dg.harmonics_m;
        let nc = h.len() / 6;
        let nh = (nc - 1) / 2;
        let mut y = Vec6::zeros();
        let mut v = Vec6::zeros();
        for i in 0..6 {
            let c = &h[i * nc..(i + 1) * nc];
            y[i] = c[0] + (1..=nh).map(|k| c[2 * k - 1]).sum::<f64>();
            v[i] = (1..=nh).map(|k| k as f64 * w * c[2 * k]).sum::<f64>();
        }
        y[3] += 1e-7;
        y[4] += 1e-7;
        let force = |t: f64, y: &Vec6, v: &Vec6| -> Vec6 {
            let mut fnl = Vec6::zeros();
            for e in &bc.cabin.vertical_elements {
                fnl += e.t_z * e.element.force_n(e.t_z.dot(y)).unwrap();
            }
            let mut f_base = Vec6::zeros();
            f_base[2] = 4000.0 * a * w * w * (w * t).sin();
            minv * (f_base - bc.cabin.damping * v - bc.cabin.linear_stiffness * y - fnl)
        };
        let steps = 400;
        let dt = 1.0 / f / steps as f64;
        let mut rock = Vec::new();
        let mut t = 0.0;
        for _period in 0..250 {
            let mut peak = 0.0_f64;
            for _ in 0..steps {
                let (k1y, k1v) = (v, force(t, &y, &v));
                let (k2y, k2v) = (
                    v + k1v * (dt / 2.0),
                    force(
                        t + dt / 2.0,
                        &(y + k1y * (dt / 2.0)),
                        &(v + k1v * (dt / 2.0)),
                    ),
                );
                let (k3y, k3v) = (
                    v + k2v * (dt / 2.0),
                    force(
                        t + dt / 2.0,
                        &(y + k2y * (dt / 2.0)),
                        &(v + k2v * (dt / 2.0)),
                    ),
                );
                let (k4y, k4v) = (
                    v + k3v * dt,
                    force(t + dt, &(y + k3y * dt), &(v + k3v * dt)),
                );
                y += (k1y + (k2y + k3y) * 2.0 + k4y) * (dt / 6.0);
                v += (k1v + (k2v + k3v) * 2.0 + k4v) * (dt / 6.0);
                t += dt;
                peak = peak.max(y[3].abs() + y[4].abs());
            }
            rock.push(peak);
        }
        // The critical pair is complex (arg ≈ π ± 0.076): the per-period peak beats with a
        // period of ~83 periods, so compare envelope maxima over two successive 83-period
        // windows once the other modes have decayed.
        let env = |r: std::ops::Range<usize>| rock[r].iter().copied().fold(0.0, f64::max);
        let rate = (env(167..250) / env(84..167)).powf(1.0 / 83.0);
        println!("{f:.4} Hz: |μ|max {mu:.5}, rocking growth per period {rate:.5} (first {:.2e}, last {:.2e})", rock[0], rock[249]);
        assert!((rate - mu).abs() < 0.01 * mu, "{rate} vs {mu}");
        checked += 1;
        if checked == 2 {
            break;
        }
    }
    assert_eq!(checked, 2);
}

/// Degenerate designs end with explicit outcomes and finite numbers: an undamped linear
/// isolator (the response is unbounded at resonance) and an NSM with negative total stiffness
/// at rest (k1 < 2P/L: the equilibrium y = 0 is unstable, every low-frequency solution about
/// it is reported unstable).
#[test]
fn degenerate_designs_end_explicitly_without_nan() {
    let opts = ContinuationOptions::default();
    let k = TAU * TAU * MASS_KG;
    let undamped = Oscillator1 {
        mass_kg: MASS_KG,
        damping_n_s_per_m: 0.0,
        element: Arc::new(LinearSpring {
            stiffness_n_per_m: k,
        }),
        stroke_limit_m: 0.3,
        end_stop: None,
    };
    // Exactly at f0/k the undamped k-th harmonic is resonant and the HB Jacobian singular:
    // that is an explicit `no_convergence` at the start, not a number.
    let at_superharmonic = curve_1dof(&undamped, 0.01, 0.2, 10.0, &opts);
    assert!(
        matches!(at_superharmonic.outcome, CurveOutcome::NoConvergence { .. }),
        "{:?}",
        at_superharmonic.outcome
    );
    let c = curve_1dof(&undamped, 0.01, 0.21, 10.0, &opts);
    println!("undamped: {:?}, {} points", c.outcome, c.points.len());
    assert!(
        matches!(c.outcome, CurveOutcome::StrokeExceeded { .. }),
        "{:?}",
        c.outcome
    );
    let rb = c.return_branch.as_ref().unwrap();
    assert!(
        matches!(rb.outcome, CurveOutcome::StrokeExceeded { .. }),
        "{:?}",
        rb.outcome
    );
    let mut soft = TestNsm::thesis_like();
    soft.k1 *= 0.4; // k(0) = k1 − 2 k2 Ls / L = −0.2 k_req < 0
    assert!(soft.k0() < 0.0);
    let unstable = Oscillator1 {
        mass_kg: MASS_KG,
        damping_n_s_per_m: 500.0,
        element: Arc::new(soft),
        stroke_limit_m: 0.95 * soft.l,
        end_stop: None,
    };
    let c2 = curve_1dof(&unstable, 0.001, 0.2, 10.0, &opts);
    println!(
        "negative k(0): {:?}, {} points, first stable {:?}",
        c2.outcome,
        c2.points.len(),
        c2.points[0].stable
    );
    assert_eq!(c2.points[0].stable, Some(false));
    for curve in [&c, &c2] {
        for p in &curve.points {
            for v in [
                p.response_amplitude_m,
                p.transmissibility,
                p.relative_stroke_m,
            ]
            .into_iter()
            .flatten()
            {
                assert!(v.is_finite());
            }
        }
    }
}
