//! The approval check on each rule's edge: a case just inside, exactly on and just outside
//! every limit, with the verdict a reviewer expects (VALIDATION.md, "Approval edges").
//!
//! The cabin: 4,000 kg, a 3 × 2.5 × 2.5 m box, four mounts at (±0.5, ±0.5, 0) m in the CoG
//! plane, so translations and rotations decouple and the rocking modes (0.44–0.63 × the
//! translations) sit below heave: heave is the highest mode and a closed form,
//! `f_z = √(4k_z/m)/2π`, its transmissibility the SDOF one of its damping ratio.

use analysis::criteria::wm_velocity_gain;
use analysis::frf::sdof_transmissibility;
use analysis::kinds::approval_check::{ApprovalCheckResult, Finding, Severity, Verdict};
use analysis::response::Assessment;
use analysis::{run, Kind, KindResult, NoControl};
use serde_json::{json, Value};
use std::f64::consts::PI;

const M: f64 = 4000.0;
const G: f64 = 9.80665;

fn k_for(f: f64) -> f64 {
    (2.0 * PI * f).powi(2) * M / 4.0
}

/// The decoupled box cabin: translations at `f_h`, heave at `f_z` [Hz], damping ratio `zeta`.
fn cabin(f_h: f64, f_z: f64, zeta: f64) -> Value {
    cabin_k(k_for(f_h), k_for(f_z), zeta)
}

fn cabin_k(k_h: f64, k_z: f64, zeta: f64) -> Value {
    let mounts: Vec<Value> = [(0.5, 0.5), (0.5, -0.5), (-0.5, 0.5), (-0.5, -0.5)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [k_h, k_h, k_z], "damping_ratio": zeta})
        })
        .collect();
    json!({"name": "edge box", "mass_kg": M, "cog_m": [0.0, 0.0, 0.0], "box_m": [3.0, 2.5, 2.5],
           "mounts": mounts})
}

/// A vessel with the given sources (waves to 0.3 Hz).
fn vessel(sources: Value) -> Value {
    json!({"name": "edge dredger", "vessel_type": "cutter_suction_dredger", "length_overall_m": 100.0,
           "beam_m": 18.0, "depth_m": 5.0, "draught_m": 3.0, "wave_motion_max_hz": 0.3, "sources": sources})
}

/// An engine at one speed, order 1: a line at `f` Hz; optionally a vertical deck level in
/// mm/s rms.
fn engine_at(f: f64, level_mm_s: Option<f64>) -> Value {
    let mut s = json!({"kind": "engine", "name": "engine", "rpm": 60.0 * f, "orders": [1.0]});
    if let Some(v) = level_mm_s {
        s["amplitude"] = json!({"value": v, "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z"});
    }
    s
}

fn check(input: Value) -> ApprovalCheckResult {
    match run(Kind::ApprovalCheck, &input, &NoControl)
        .expect("check runs")
        .result
    {
        KindResult::ApprovalCheck(x) => x,
        other => panic!("{other:?}"),
    }
}

fn no_robustness(cabin: Value, vessel: Value) -> Value {
    json!({"cabin": cabin, "vessel": vessel, "use": "crew_accommodation", "rules": {"robustness_samples": 0}})
}

fn findings<'a>(r: &'a ApprovalCheckResult, rule: &str, sev: Severity) -> Vec<&'a Finding> {
    r.findings
        .iter()
        .filter(|f| f.rule == rule && f.severity == sev)
        .collect()
}

#[test]
fn resonance_margin_is_inclusive_at_twenty_percent() {
    // Cutter 20–40 rpm × 6, one harmonic: shaft 0.33–0.67 Hz, blade passing 2–4 Hz. Heave is
    // the highest mode; translations at 6 Hz keep the rocking modes (≥ 2.6 Hz)… so put the
    // translations high and heave on the edge 1.2 × 4 Hz = 4.8 Hz.
    let cutter = json!([{"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6, "harmonics": 1}]);
    let heave_errors = |f_z: f64| {
        let r = check(no_robustness(cabin(9.0, f_z, 0.05), vessel(cutter.clone())));
        findings(&r, "resonance_margin", Severity::Error)
            .into_iter()
            .filter(|f| f.frequency_hz.is_some_and(|x| (x - f_z).abs() < 1e-6 * f_z))
            .map(|f| f.message.clone())
            .collect::<Vec<_>>()
    };
    assert!(heave_errors(4.8).is_empty(), "exactly on the margin passes");
    println!(
        "VALIDATION E1 heave 4.8 Hz = 1.2 × 4 Hz: pass; 4.8(1 − 1e-7): fail; 4.8(1 + 1e-7): pass"
    );
    assert!(
        heave_errors(4.8 * (1.0 + 1e-7)).is_empty(),
        "just outside passes"
    );
    let inside = heave_errors(4.8 * (1.0 - 1e-7));
    assert_eq!(inside.len(), 1, "just inside fails: {inside:?}");
    // The message tells the two numbers apart: never "20.0 % … the margin is ±20 %".
    assert!(
        inside[0].contains("19.99999") && inside[0].contains("±20.0000"),
        "{}",
        inside[0]
    );
}

#[test]
fn a_band_with_a_level_between_the_margin_and_root_two_is_judged_by_its_transmissibility() {
    // Heave 5 Hz (highest), an engine line at 6.5 Hz = 1.3 × f_max: 30 % clear of the mode
    // (resonance passes) and below √2 × f_max, where no rule used to look. |T(1.3)| at ζ = 5 %
    // is 1.436: amplified.
    let t = sdof_transmissibility(1.3, 0.05).norm();
    assert!((t - 1.436).abs() < 1e-3);
    let without = check(no_robustness(
        cabin(2.0, 5.0, 0.05),
        vessel(json!([engine_at(6.5, None)])),
    ));
    assert_eq!(
        without.verdict,
        Verdict::Pass,
        "no level: judged by frequency alone"
    );
    let b = &without.band_checks[1];
    assert_eq!(b.rules, vec!["resonance_margin"]);
    let with = check(no_robustness(
        cabin(2.0, 5.0, 0.05),
        vessel(json!([engine_at(6.5, Some(1.0))])),
    ));
    assert_eq!(with.verdict, Verdict::Fail, "{:?}", with.findings);
    let e = findings(&with, "isolation", Severity::Error);
    assert_eq!(e.len(), 1, "{:?}", with.findings);
    assert!((e[0].value.unwrap() / t - 1.0).abs() < 1e-9, "{:?}", e[0]);
    println!(
        "VALIDATION E2 band at 1.3 f_max: T = {:.6} (closed form {t:.6}); without level pass, with level fail",
        e[0].value.unwrap()
    );
    let b = &with.band_checks[1];
    assert_eq!(b.rules, vec!["resonance_margin", "isolation"]);
    assert_eq!(b.severity, Some(Severity::Error));
    // Every band of the result is judged by some rule.
    assert!(with.band_checks.iter().all(|c| !c.rules.is_empty()));
}

#[test]
fn isolation_fails_at_unit_transmissibility_and_warns_just_above_root_two() {
    // |T(√2)| = 1 for every damping ratio: on the edge "amplification ≥ 1 is an error".
    let f_z = 5.0;
    let at = |ratio: f64| {
        check(no_robustness(
            cabin(2.0, f_z, 0.05),
            vessel(json!([engine_at(ratio * f_z, Some(1.0))])),
        ))
    };
    let s2 = std::f64::consts::SQRT_2;
    let on = at(s2);
    let e = findings(&on, "isolation", Severity::Error);
    assert_eq!(e.len(), 1, "T = 1 is an error: {:?}", on.findings);
    assert!((e[0].value.unwrap() - 1.0).abs() < 1e-9);
    println!(
        "VALIDATION E3 T(√2 f_z) = {:.12}: error",
        e[0].value.unwrap()
    );
    let above = at(s2 * (1.0 + 1e-4));
    assert!(findings(&above, "isolation", Severity::Error).is_empty());
    assert_eq!(
        findings(&above, "isolation", Severity::Warning).len(),
        1,
        "0.5 ≤ T < 1"
    );
    let below = at(s2 * (1.0 - 1e-4));
    assert_eq!(findings(&below, "isolation", Severity::Error).len(), 1);
}

#[test]
fn a_tonal_band_containing_a_resonance_reads_the_peak_to_a_tenth_of_a_percent() {
    // Heave at 3.03 Hz, ζ = 1 %, inside blade passing 2–4 Hz with a level: the band's worst
    // transmissibility is the SDOF peak 1/(2ζ)·√(1+4ζ²)… at r = √(√(1+8ζ²)−1)/(2ζ).
    let zeta: f64 = 0.01;
    let rp = ((1.0 + 8.0 * zeta * zeta).sqrt() - 1.0).sqrt() / (2.0 * zeta);
    let peak = sdof_transmissibility(rp, zeta).norm();
    let src = json!([{"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6, "harmonics": 1,
        "amplitude": {"value": 1.0, "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z"}}]);
    let input = json!({"cabin": cabin(9.0, 3.03, zeta), "vessel": vessel(src)});
    let r = match run(Kind::Response, &input, &NoControl).unwrap().result {
        KindResult::Response(x) => x,
        other => panic!("{other:?}"),
    };
    let z = &r.points[0].axes[2];
    let b = z
        .bands
        .iter()
        .find(|b| b.input.contains("blade passing ×1"))
        .unwrap();
    assert!(
        (b.transmissibility_max / peak - 1.0).abs() < 1e-3,
        "{} vs {peak}",
        b.transmissibility_max
    );
    assert!((b.transmissibility_max_at_hz / (3.03 * rp) - 1.0).abs() < 1e-4);
    println!(
        "VALIDATION E4 peak {:.6} at {:.5} Hz; closed form {peak:.6} at {:.5} Hz",
        b.transmissibility_max,
        b.transmissibility_max_at_hz,
        3.03 * rp
    );
}

/// A measured vertical velocity PSD `v(f)` [(mm/s)²/Hz] at 1 Hz steps, 1–80 Hz.
fn coarse_psd(v: impl Fn(f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let f: Vec<f64> = (1..=80).map(f64::from).collect();
    let s = f.iter().map(|x| v(*x)).collect();
    (f, s)
}

/// The PSD interpolated log-log between positive samples, as the service reads a PSD.
fn loglog(f: &[f64], s: &[f64], x: f64) -> f64 {
    let i = f.partition_point(|y| *y <= x).clamp(1, f.len() - 1);
    let t = (x / f[i - 1]).ln() / (f[i] / f[i - 1]).ln();
    s[i - 1] * (s[i] / s[i - 1]).powf(t)
}

#[test]
fn a_coarse_measured_psd_under_a_lightly_damped_mode_is_integrated_on_a_grid_that_resolves_it() {
    // Heave 5.5 Hz, ζ = 2 %: the half-power width is 0.22 Hz, a quarter of the PSD's 1 Hz
    // step. The independent check: ISO 6954 recomputed here by a plain trapezoid on a
    // 0.001 Hz grid, |T|² × the log-log-interpolated PSD × Wm², over 1–80 Hz.
    let (zeta, f_z) = (0.02, 5.5);
    let (f, s) = coarse_psd(|x| 0.4 / (1.0 + (x / 20.0).powi(2)));
    let m = json!({"name": "deck z, 1 Hz steps", "kind": "measured", "quantity": "velocity", "metric": "psd",
        "unit": "(mm/s)^2/Hz", "direction": "z", "frequency_hz": f, "value": s});
    let input = json!({"cabin": cabin(1.5, f_z, zeta), "spectra": [{"spectrum": m}]});
    let r = match run(Kind::Response, &input, &NoControl).unwrap().result {
        KindResult::Response(x) => x,
        other => panic!("{other:?}"),
    };
    let got = r.points[0].axes[2].iso6954_velocity_mm_per_s.value;
    let n = 79_000;
    let mut sum = 0.0f64;
    let g = |x: f64| {
        let t = sdof_transmissibility(x / f_z, zeta).norm();
        t * t * loglog(&f, &s, x) * wm_velocity_gain(x).powi(2)
    };
    for i in 0..n {
        let (a, b) = (1.0 + i as f64 * 0.001, 1.0 + (i + 1) as f64 * 0.001);
        sum += 0.5 * (b - a) * (g(a) + g(b));
    }
    let want = sum.sqrt();
    assert!((got / want - 1.0).abs() < 0.005, "{got} vs {want}");
    // On the PSD's own samples the trapezoid misses the peak by far.
    let own: f64 = f
        .windows(2)
        .map(|w| 0.5 * (w[1] - w[0]) * (g(w[0]) + g(w[1])))
        .sum::<f64>()
        .sqrt();
    assert!(own < 0.8 * want, "the old reading {own} against {want}");
    println!(
        "VALIDATION E5 ISO 6954 {got:.4} mm/s; trapezoid 0.001 Hz {want:.4}; on the PSD's own samples {own:.4}; grid {} → {} points, change {:.3} %",
        r.broadband_grids[0].initial_points, r.broadband_grids[0].points, r.broadband_grids[0].change_percent
    );
    // The report states the check.
    let grid = &r.broadband_grids[0];
    assert!(grid.converged && grid.change_percent <= 0.5, "{grid:?}");
    assert!(grid.refined_points > 0);
    assert_eq!(
        r.comfort_coverage.iso6954.assessment,
        Assessment::Assessed,
        "1–80 Hz measured: fully covered"
    );
}

#[test]
fn comfort_is_inclusive_at_the_upper_guideline() {
    // One engine line at 15 Hz, vertical, heave 5 Hz: ISO 6954 = Wm(15) |T(3)| v_rms at the
    // CoG. The level that puts it exactly on 6 mm/s (crew accommodation's upper guideline).
    let (f, f_z, zeta) = (15.0, 5.0, 0.05);
    let per_unit = wm_velocity_gain(f) * sdof_transmissibility(f / f_z, zeta).norm();
    let at = |value: f64| {
        check(no_robustness(
            cabin(2.0, f_z, zeta),
            vessel(json!([engine_at(f, Some(value / per_unit))])),
        ))
    };
    let on = at(6.0);
    assert!(
        findings(&on, "comfort", Severity::Error).is_empty(),
        "{:?}",
        on.findings
    );
    assert_eq!(on.verdict, Verdict::Pass);
    let over = at(6.0 * (1.0 + 1e-6));
    let e = findings(&over, "comfort", Severity::Error);
    assert_eq!(e.len(), 1, "{:?}", over.findings);
    assert!(e[0].message.contains("6.00001 mm/s"), "{}", e[0].message);
    println!("VALIDATION E6 ISO 6954 exactly 6 mm/s: pass (warning); 6(1 + 1e-6): error");
    // One line covers 15 Hz of 1–80 Hz: partially assessed, said as a warning.
    assert!(findings(&on, "comfort", Severity::Warning)
        .iter()
        .any(|w| w.message.contains("partially assessed")));
}

#[test]
fn static_deflection_is_inclusive_at_its_limit() {
    // δ = m g / (4 k_z) = 50 mm exactly; an engine at 25 Hz keeps clear of every mode.
    let kz = M * G / (4.0 * 0.05);
    let at = |k: f64| {
        check(no_robustness(
            cabin_k(k_for(1.0), k, 0.05),
            vessel(json!([engine_at(25.0, None)])),
        ))
    };
    assert!(findings(&at(kz), "static", Severity::Error).is_empty());
    assert_eq!(
        findings(&at(kz * (1.0 - 1e-6)), "static", Severity::Error).len(),
        4,
        "each of the four mounts"
    );
    assert!(findings(&at(kz * (1.0 + 1e-6)), "static", Severity::Error).is_empty());
    println!("VALIDATION E7 δ = 50 mm: pass; k(1 − 1e-6): 4 errors; k(1 + 1e-6): pass");
}

#[test]
fn a_mode_at_every_advertised_window_centre_passes_the_resonance_rule() {
    let example: Value =
        serde_json::from_str(include_str!("../../../examples/approval_check.json")).unwrap();
    let v = analysis::vessel::Vessel::from_json(&example["vessel"], "/vessel").unwrap();
    let e = analysis::excitation::excitation(&v, &[], 0.2);
    assert!(!e.windows.is_empty());
    for w in &e.windows {
        let c = w.target_hz;
        let r = check(no_robustness(cabin(c, c, 0.05), example["vessel"].clone()));
        let at_centre: Vec<_> = findings(&r, "resonance_margin", Severity::Error)
            .into_iter()
            .filter(|f| f.frequency_hz.is_some_and(|x| (x - c).abs() < 1e-6 * c))
            .collect();
        assert!(at_centre.is_empty(), "window {w:?}: {at_centre:?}");
        println!(
            "VALIDATION E8 window {:.3}–{:.3} Hz, centre {c:.4} Hz: no resonance finding",
            w.min_hz, w.max_hz
        );
    }
}

#[test]
fn an_rao_table_that_ends_below_the_range_is_not_assessed() {
    // A vessel response whose RAOs end at 0.5 Hz covers nothing of ISO 6954's 1–80 Hz.
    let zero = json!({"amplitude": [[0.0, 0.0, 0.0]], "phase_deg": [[0.0, 0.0, 0.0]]});
    let rao = json!({"reference_point_m": [0.0, 0.0, 0.0], "frequencies_hz": [0.05, 0.2, 0.5], "headings_deg": [0.0],
        "surge": zero, "sway": zero, "roll": zero, "pitch": zero, "yaw": zero,
        "heave": {"amplitude": [[1.0, 1.0, 0.8]], "phase_deg": [[0.0, 0.0, 0.0]]}});
    let vr = json!({"name": "sea through RAOs", "kind": "vessel_response", "heading_deg": 0.0,
        "position_m": [0.0, 0.0, 0.0], "rao": rao,
        "sea_state": {"kind": "jonswap", "hs_m": 1.5, "tp_s": 6.0, "gamma": 3.3}});
    let input = json!({"cabin": cabin(1.5, 5.0, 0.05), "spectra": [{"spectrum": vr}]});
    let r = match run(Kind::Response, &input, &NoControl) {
        Ok(rep) => match rep.result {
            KindResult::Response(x) => x,
            other => panic!("{other:?}"),
        },
        Err(e) => panic!("{e:?}"),
    };
    assert_eq!(
        r.comfort_coverage.iso6954.assessment,
        Assessment::NotAssessed
    );
    assert_eq!(
        r.points[0].axes[2].iso6954_velocity_mm_per_s.assessment,
        Assessment::NotAssessed
    );
    assert_eq!(
        r.comfort_coverage.iso2631.assessment,
        Assessment::PartiallyAssessed
    );
}

/// The Shanti Sagar XVI NSM design with bars of length `l` (preload for the same k(0)).
fn nsm_design(l: f64, rules: Value) -> Value {
    let mut d: Value = serde_json::from_str(include_str!(
        "../../../examples/shanti-sagar-xvi/design-nsm.json"
    ))
    .unwrap();
    // k_NSM = −2P/L = −862,230 N/m with k2 = 1e6 N/m: Ls = 862,230 L / 2e6.
    for m in d["cabin"]["mounts"].as_array_mut().unwrap() {
        m["nsm"]["bar_length_m"] = json!(l);
        m["nsm"]["preload_compression_m"] = json!(862_229.747_186_9 * l / 2.0e6);
    }
    d["rules"] = rules;
    d
}

#[test]
fn payload_variation_moves_a_short_barred_nsm_design_out_of_its_window() {
    // The Shanti Sagar NSM design with 70 mm bars: ±20 % stiffness alone keeps every mode in
    // the 0.80–1.60 Hz window; ±10 % payload alone moves each NSM along its force curve, its
    // tangent stiffens, and the rocking modes leave the window towards the blade passing at
    // 2 Hz (resonance margin).
    let stiffness_only = check(nsm_design(
        0.07,
        json!({"payload_variation": 0.0, "stiffness_variation": 0.2}),
    ));
    let rb = stiffness_only.robustness.as_ref().unwrap();
    assert_eq!(
        stiffness_only.verdict,
        Verdict::Pass,
        "{:?}",
        stiffness_only.findings
    );
    assert_eq!(rb.failed_samples, 0);
    let payload_only = check(nsm_design(
        0.07,
        json!({"payload_variation": 0.1, "stiffness_variation": 0.0}),
    ));
    let rb = payload_only.robustness.as_ref().unwrap();
    assert_eq!(payload_only.verdict, Verdict::Fail);
    assert!(rb.failed_samples > 0);
    assert_eq!(rb.most_failed_rule.as_deref(), Some("resonance_margin"));
    let top = rb
        .frequency_range_hz
        .iter()
        .map(|r| r[1])
        .fold(0.0, f64::max);
    assert!(top > 1.6, "a mode leaves the window: {top}");
    let [lo, hi] = rb.pass_fraction_ci95;
    assert!(lo < rb.pass_fraction && rb.pass_fraction < hi);
    println!(
        "VALIDATION E9 70 mm bars: ±20 % stiffness 0 of 1000 fail; ±10 % payload {} of 1000 fail (resonance_margin), highest mode {top:.3} Hz, pass fraction {:.3} (95 % {lo:.3}–{hi:.3})",
        rb.failed_samples, rb.pass_fraction
    );
    // The example's 200 mm bars hold under both together (README).
    let example = check(nsm_design(0.2, json!({})));
    assert_eq!(example.robustness.as_ref().unwrap().failed_samples, 0);
}

#[test]
fn a_coarse_user_grid_is_halved_until_the_integral_converges() {
    // The same cabin under a two-sample PSD (1 and 80 Hz, log-log between) on a user grid
    // of 12 points: the first grid and its coarsening disagree, so the intervals are halved
    // until they agree to 0.5 %; the result matches the 0.001 Hz trapezoid to 0.5 %.
    let (zeta, f_z) = (0.02, 5.5);
    let (f, s) = (vec![1.0, 80.0], vec![0.4, 0.01]);
    let m = json!({"name": "deck z, two samples", "kind": "measured", "quantity": "velocity", "metric": "psd",
        "unit": "(mm/s)^2/Hz", "direction": "z", "frequency_hz": f, "value": s});
    let grid = json!({"start": 1.0, "stop": 80.0, "points": 12, "spacing": "log"});
    let input = json!({"cabin": cabin(1.5, f_z, zeta), "spectra": [{"spectrum": m}], "frequencies_hz": grid});
    let r = match run(Kind::Response, &input, &NoControl).unwrap().result {
        KindResult::Response(x) => x,
        other => panic!("{other:?}"),
    };
    let g = &r.broadband_grids[0];
    assert!(g.halvings >= 1 && g.converged, "{g:?}");
    assert!(g.points > g.initial_points);
    let got = r.points[0].axes[2].iso6954_velocity_mm_per_s.value;
    let h = |x: f64| {
        let t = sdof_transmissibility(x / f_z, zeta).norm();
        t * t * loglog(&f, &s, x) * wm_velocity_gain(x).powi(2)
    };
    let want = (0..79_000)
        .map(|i| {
            let (a, b) = (1.0 + i as f64 * 0.001, 1.0 + (i + 1) as f64 * 0.001);
            0.5 * (b - a) * (h(a) + h(b))
        })
        .sum::<f64>()
        .sqrt();
    assert!((got / want - 1.0).abs() < 0.005, "{got} vs {want}");
    println!(
        "VALIDATION E5b 12-point grid: {} → {} points after {} halvings, change {:.3} %; ISO 6954 {got:.4} against {want:.4} mm/s",
        g.initial_points, g.points, g.halvings, g.change_percent
    );
}
