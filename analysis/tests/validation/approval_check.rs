//! The `approval_check` rules, each with a case that passes and one that fails, on a box
//! cabin whose modes separate (mounts in the CoG plane), so every natural frequency is a
//! closed form: surge/sway √(4k_h/m), heave √(4k_z/m), roll 1.22 × heave, pitch 1.33 ×
//! heave, yaw 1.73 × surge (4,000 kg, 3 × 2.5 × 2.5 m, mounts at (±1.5, ±1.25, 0) m).

use analysis::kinds::approval_check::{ApprovalCheckResult, Finding, Severity, Verdict};
use analysis::{run, Kind, KindResult, NoControl};
use serde_json::{json, Value};
use std::f64::consts::PI;

const M: f64 = 4000.0;

/// Per-mount stiffness for a translational frequency `f` of the whole cabin.
fn k_for(f: f64) -> f64 {
    (2.0 * PI * f).powi(2) * M / 4.0
}

fn cabin(f_h: f64, f_z: f64, zeta: f64) -> Value {
    let mounts: Vec<Value> = [(1.5, 1.25), (1.5, -1.25), (-1.5, 1.25), (-1.5, -1.25)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [k_for(f_h), k_for(f_h), k_for(f_z)], "damping_ratio": zeta})
        })
        .collect();
    json!({"name": "box", "mass_kg": M, "cog_m": [0.0, 0.0, 0.0], "box_m": [3.0, 2.5, 2.5],
           "mounts": mounts, "points": [{"name": "seat", "position_m": [0.5, 0.3, 0.4]}]})
}

/// A cutter at 20–40 rpm × 6 blades (BPF 2–4 Hz) with `harmonics`, optionally with a
/// vertical deck level in mm/s rms at blade passing.
fn vessel(harmonics: u32, level_mm_s: Option<f64>) -> Value {
    let mut src = json!({"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0,
                         "blades": 6, "harmonics": harmonics});
    if let Some(v) = level_mm_s {
        src["amplitude"] = json!({"value": v, "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z"});
    }
    json!({"name": "test dredger", "vessel_type": "cutter_suction_dredger", "length_overall_m": 100.0,
           "beam_m": 18.0, "depth_m": 5.0, "draught_m": 3.0, "wave_motion_max_hz": 0.3, "sources": [src]})
}

fn check(input: Value) -> ApprovalCheckResult {
    let r = run(Kind::ApprovalCheck, &input, &NoControl).expect("check runs");
    match r.result {
        KindResult::ApprovalCheck(x) => x,
        other => panic!("{other:?}"),
    }
}

fn errors<'a>(
    r: &'a ApprovalCheckResult,
    rule: &str,
) -> Vec<&'a analysis::kinds::approval_check::Finding> {
    r.findings
        .iter()
        .filter(|f| f.rule == rule && f.severity == Severity::Error)
        .collect()
}

#[test]
fn resonance_margin_fails_a_mode_near_a_harmonic_and_passes_one_clear_of_every_band() {
    // Heave at 8.03 Hz against blade passing ×2 (4–8 Hz): 0.4 % above the band.
    let r = check(
        json!({"cabin": cabin(6.0, 8.03, 0.05), "vessel": vessel(3, None), "use": "crew_accommodation",
                         "rules": {"robustness_samples": 0}}),
    );
    assert_eq!(r.verdict, Verdict::Fail);
    let e = errors(&r, "resonance_margin");
    let heave = e
        .iter()
        .find(|f| f.message.contains("heave") && f.message.contains("×2"))
        .expect("heave next to ×2");
    assert!((heave.margin_percent.unwrap() - 100.0 * (8.03 / 8.0 - 1.0)).abs() < 1e-6);
    assert_eq!(heave.band.as_ref().unwrap().max_hz, 8.0);
    // ×3 (6–12 Hz) contains 8.03 too.
    assert!(e.iter().any(|f| f.message.contains("heave")
        && f.message.contains("×3")
        && f.margin_percent == Some(0.0)));
    // Clear: one harmonic only (BPF 2–4 Hz, shaft 0.33–0.67 Hz); modes ≥ 6 Hz > 4 × 1.2.
    let r = check(
        json!({"cabin": cabin(6.0, 7.0, 0.05), "vessel": vessel(1, None), "use": "crew_accommodation",
                         "rules": {"robustness_samples": 0}}),
    );
    assert!(
        errors(&r, "resonance_margin").is_empty(),
        "{:?}",
        r.findings
    );
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.findings);
    // Each natural frequency equals its closed form.
    let ratio = |x: f64| x.sqrt();
    let want = [
        6.0,
        6.0,
        7.0,
        7.0 * ratio(1.5625 / (12.5 / 12.0)),
        7.0 * ratio(2.25 / (15.25 / 12.0)),
        6.0 * ratio(3.8125 / (15.25 / 12.0)),
    ];
    let mut want = want.to_vec();
    want.sort_by(f64::total_cmp);
    for (g, w) in r.natural_frequencies_hz.iter().zip(&want) {
        assert!((g - w).abs() < 1e-9, "{g} vs {w}");
    }
}

#[test]
fn isolation_warns_where_heavy_damping_keeps_the_transmissibility_above_half() {
    // Soft cabin: translations 1 Hz, heave 1.2 Hz (highest mode yaw 1.73 Hz); BPF 2–4 Hz lies
    // below √2 × 1.73 = 2.45 Hz in part, so only bands starting above it are judged. With a
    // 3 mm/s-free vessel: shaft 0.33–0.67, BPF 2–4, ×2 4–8, ×3 6–12 Hz. Light damping: pass.
    let rules = json!({"robustness_samples": 0, "static_deflection_limit_m": 1.0});
    let r = check(
        json!({"cabin": cabin(1.0, 1.2, 0.03), "vessel": vessel(3, None), "use": "crew_accommodation", "rules": rules}),
    );
    assert!(
        r.findings.iter().all(|f| f.rule != "isolation"),
        "{:?}",
        r.findings
    );
    // Heave 1.6 Hz at damping ratio 1 (pitch 2.13 Hz is the highest mode): at 4 Hz
    // (r = 2.5) |H_zz| = √(1 + 25)/√(5.25² + 25) = 0.70 — a warning, never an error
    // (viscous damping keeps |H| < 1 above √2 fₙ).
    let r = check(
        json!({"cabin": cabin(1.0, 1.6, 1.0), "vessel": vessel(3, None), "use": "crew_accommodation", "rules": rules}),
    );
    let iso: Vec<_> = r
        .findings
        .iter()
        .filter(|f| f.rule == "isolation")
        .collect();
    assert!(!iso.is_empty(), "{:?}", r.findings);
    assert!(iso.iter().all(|f| f.severity == Severity::Warning
        && f.value.unwrap() < 1.0
        && f.value.unwrap() >= 0.5));
}

#[test]
fn isolation_fails_where_rubber_stiffens_with_frequency() {
    // A rubber mount 9× stiffer above 3 Hz (k'(f) table): the modal frequencies at the 1 Hz
    // reference are 1 / 1.2 Hz, but at 4–8 Hz the cabin sits on 3× higher natural frequencies
    // and ×2 of the blade passing is amplified.
    let mut c = cabin(1.0, 1.2, 0.03);
    for m in c["mounts"].as_array_mut().unwrap() {
        let k = m["stiffness_n_per_m"].clone();
        let k: Vec<f64> = k
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        m.as_object_mut().unwrap().remove("stiffness_n_per_m");
        m["dynamic_stiffness"] = json!({"frequencies_hz": [1.0, 3.0, 100.0],
            "stiffness_n_per_m": [k, k.iter().map(|x| 9.0 * x).collect::<Vec<_>>(), k.iter().map(|x| 9.0 * x).collect::<Vec<_>>()],
            "loss_factor": [[0.05, 0.05, 0.05], [0.05, 0.05, 0.05], [0.05, 0.05, 0.05]]});
        m.as_object_mut().unwrap().remove("damping_ratio");
    }
    c["reference_frequency_hz"] = json!(1.0);
    let r = check(
        json!({"cabin": c, "vessel": vessel(3, None), "use": "crew_accommodation",
                         "rules": {"robustness_samples": 0, "static_deflection_limit_m": 1.0}}),
    );
    let e = errors(&r, "isolation");
    assert!(!e.is_empty(), "{:?}", r.findings);
    assert!(e.iter().all(|f| f.value.unwrap() >= 1.0));
    assert_eq!(r.verdict, Verdict::Fail);
}

#[test]
fn comfort_follows_the_iso_6954_guideline_of_the_use() {
    // Stiff cabin (all modes ≥ 6 Hz) and one harmonic: the seat follows the deck at 2–4 Hz.
    let run_with = |level: f64, use_: &str| {
        check(
            json!({"cabin": cabin(6.0, 7.0, 0.05), "vessel": vessel(1, Some(level)), "use": use_,
                     "rules": {"robustness_samples": 0}}),
        )
    };
    let low = run_with(1.0, "crew_accommodation");
    let c: Vec<_> = low
        .findings
        .iter()
        .filter(|f| f.rule == "comfort")
        .collect();
    // Information per point and axis, and one warning: the cutter's 2–4 Hz is all of
    // 1–80 Hz that a level covers.
    let (cover, values): (Vec<&&Finding>, Vec<&&Finding>) = c
        .iter()
        .partition(|f| f.message.contains("partially assessed"));
    assert_eq!(cover.len(), 1, "{c:?}");
    assert_eq!(cover[0].severity, Severity::Warning);
    assert!(values.iter().all(|f| f.severity == Severity::Info), "{c:?}");
    // The verdict fails on isolation, not comfort: a stiff cabin follows the deck at 2–4 Hz
    // (T ≥ 1), and a band with a level is judged by its transmissibility wherever it lies.
    assert!(errors(&low, "comfort").is_empty());
    assert!(!errors(&low, "isolation").is_empty());
    let high = run_with(20.0, "crew_accommodation");
    let e = errors(&high, "comfort");
    assert!(
        !e.is_empty()
            && e.iter()
                .all(|f| f.value.unwrap() > 6.0 && f.limit == Some(6.0)),
        "{:?}",
        high.findings
    );
    // Between the guidelines of a work space (4/8): a warning.
    let value = e[0].value.unwrap();
    let mid = run_with(20.0 * 6.0 / value, "work_space");
    assert!(
        mid.findings.iter().any(|f| f.rule == "comfort"
            && f.severity == Severity::Warning
            && f.value.is_some_and(|v| v > 4.0)),
        "{:?}",
        mid.findings
    );
    assert!(errors(&mid, "comfort").is_empty());
    // No level at all: said, not assumed.
    let none = check(
        json!({"cabin": cabin(6.0, 7.0, 0.05), "vessel": vessel(1, None), "use": "passenger", "rules": {"robustness_samples": 0}}),
    );
    assert!(none.findings.iter().any(|f| f.rule == "comfort"
        && f.severity == Severity::Info
        && f.message.contains("not assessed")));
}

#[test]
fn static_deflection_and_spread() {
    // 1 Hz linear mounts: δ = g/ω² = 248 mm > 50 mm.
    let r = check(
        json!({"cabin": cabin(1.0, 1.0, 0.03), "vessel": vessel(1, None), "use": "crew_accommodation", "rules": {"robustness_samples": 0}}),
    );
    let e = errors(&r, "static");
    assert_eq!(e.len(), 4, "{:?}", r.findings);
    let want = 9.80665 / (2.0 * PI * 1.0_f64).powi(2);
    assert!((e[0].value.unwrap() - want).abs() < 1e-9);
    // Stiff, symmetric: no static finding; CoG 0.3 m forward: the fore mounts carry more and
    // the spread δ_fore − δ_aft = (W/4k)·(2·0.3/3) exceeds 2 mm at 6 Hz heave.
    let r = check(
        json!({"cabin": cabin(6.0, 7.0, 0.05), "vessel": vessel(1, None), "use": "crew_accommodation", "rules": {"robustness_samples": 0}}),
    );
    assert!(errors(&r, "static").is_empty());
    let mut c = cabin(6.0, 4.0, 0.05);
    c["cog_m"] = json!([0.3, 0.0, 0.0]);
    let r = check(
        json!({"cabin": c, "vessel": vessel(1, None), "use": "crew_accommodation",
                         "rules": {"robustness_samples": 0, "resonance_margin": 0.0}}),
    );
    let e = errors(&r, "static");
    assert!(
        e.iter().any(|f| f.message.contains("differ by")),
        "{:?}",
        r.findings
    );
}

#[test]
fn robustness_fails_a_design_whose_margin_the_stiffness_tolerance_eats() {
    // Surge 5.0 Hz: 25 % above BPF 4 Hz (passes at nominal); −20 % stiffness lowers it by up
    // to 10.6 %, below 4.8 Hz in a fraction of the samples.
    let input = json!({"cabin": cabin(5.0, 7.0, 0.05), "vessel": vessel(1, None), "use": "crew_accommodation"});
    let r = check(input.clone());
    assert!(errors(&r, "resonance_margin").is_empty());
    let rb = r.robustness.as_ref().unwrap();
    assert_eq!(rb.samples, 1000);
    assert!(
        rb.failed_samples > 10 && rb.failed_samples < 500,
        "{}",
        rb.failed_samples
    );
    assert_eq!(rb.first_failure.as_ref().unwrap().0, "resonance_margin");
    assert_eq!(r.verdict, Verdict::Fail);
    // Fixed seed: bit for bit the same.
    assert_eq!(check(input).robustness, r.robustness);
    // At heave 7 Hz (δ = 5.1 mm) the ±20 % stiffnesses tilt the cabin by more than the 2 mm
    // spread in some samples: that is the static rule failing, and it is reported so.
    let r = check(
        json!({"cabin": cabin(6.0, 7.0, 0.05), "vessel": vessel(1, None), "use": "crew_accommodation"}),
    );
    let rb = r.robustness.as_ref().unwrap();
    assert!(rb.failed_samples > 0);
    assert_eq!(rb.first_failure.as_ref().unwrap().0, "static");
    // Surge 6 Hz (50 % margin; −20 % stiffness costs at most 10.6 %), heave 10 Hz (δ = 2.5 mm):
    // every sample holds.
    let r = check(
        json!({"cabin": cabin(6.0, 10.0, 0.05), "vessel": vessel(1, None), "use": "crew_accommodation"}),
    );
    assert_eq!(r.robustness.as_ref().unwrap().failed_samples, 0);
    assert_eq!(r.verdict, Verdict::Pass, "{:?}", r.findings);
    // The varied frequencies bracket the nominal ones.
    for (rg, f) in r
        .robustness
        .as_ref()
        .unwrap()
        .frequency_range_hz
        .iter()
        .zip(&r.natural_frequencies_hz)
    {
        assert!(rg[0] < *f && *f < rg[1]);
    }
}

#[test]
fn nsm_payload_sensitivity_is_a_warning_by_default_and_an_error_on_request() {
    // Four 1 Hz NSM mounts (1,000 kg each, k1 = 2 k_req, L = 0.3 m, Ls = 0.1 m), horizontal
    // springs for 0.9 Hz.
    let k_req = (2.0 * PI).powi(2) * 1000.0;
    let mut c = cabin(0.9, 1.0, 0.03);
    for m in c["mounts"].as_array_mut().unwrap() {
        m["stiffness_n_per_m"][2] = json!(0.0);
        m["nsm"] = json!({"main_stiffness_n_per_m": 2.0 * k_req, "secondary_stiffness_n_per_m": k_req * 0.3 / 2.0 / 0.1,
                          "bar_length_m": 0.3, "preload_compression_m": 0.1});
    }
    let base = json!({"cabin": c, "vessel": vessel(3, None), "use": "crew_accommodation", "rules": {"robustness_samples": 200}});
    let r = check(base.clone());
    let nsm: Vec<_> = r
        .findings
        .iter()
        .filter(|f| f.rule == "static" && f.message.contains("NSM"))
        .collect();
    assert_eq!(
        nsm.len(),
        8,
        "two payload cases per mount: {:?}",
        r.findings
    );
    assert!(nsm.iter().all(|f| f.severity != Severity::Error), "{nsm:?}");
    let mut strict = base;
    strict["rules"]["nsm_payload_severity"] = json!("error");
    let r2 = check(strict);
    let sev: Vec<_> = r2
        .findings
        .iter()
        .filter(|f| f.rule == "static" && f.message.contains("NSM"))
        .map(|f| f.severity)
        .collect();
    // Whatever was a warning by default is an error now; information stays information.
    let was: Vec<_> = nsm.iter().map(|f| f.severity).collect();
    for (a, b) in was.iter().zip(&sev) {
        assert_eq!(
            *b,
            if *a == Severity::Warning {
                Severity::Error
            } else {
                *a
            }
        );
    }
}

#[test]
fn bad_rules_and_uses_are_named() {
    let e = analysis::validate(
        Kind::ApprovalCheck,
        &json!({"cabin": cabin(6.0, 7.0, 0.05), "vessel": vessel(1, None), "use": "galley"}),
    )
    .unwrap_err();
    assert!(e.errors.iter().any(|f| f.pointer == "/use"), "{e:?}");
    let e = analysis::validate(
        Kind::ApprovalCheck,
        &json!({"cabin": cabin(6.0, 7.0, 0.05), "vessel": vessel(1, None), "use": "passenger",
        "rules": {"resonance_margin": 1.5, "stiffness_variation": -0.1}}),
    )
    .unwrap_err();
    let p: Vec<_> = e.errors.iter().map(|f| f.pointer.as_str()).collect();
    assert!(
        p.contains(&"/rules/resonance_margin") && p.contains(&"/rules/stiffness_variation"),
        "{p:?}"
    );
}

#[test]
fn the_report_draws_the_modes_on_the_spectrum_overview() {
    let input = json!({"cabin": cabin(6.0, 8.03, 0.05), "vessel": vessel(3, None), "use": "crew_accommodation",
                       "rules": {"robustness_samples": 0}});
    let rep = run(Kind::ApprovalCheck, &input, &NoControl).unwrap();
    let names: Vec<&str> = rep.plots.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["campbell", "excitation_overview_with_modes"]);
    let layers = rep.plots[1].spec["layer"].as_array().unwrap();
    let red = &layers[layers.len() - 2]["data"]["values"];
    let black = &layers[layers.len() - 1]["data"]["values"];
    // Heave (8.03 Hz) and everything else inside ×2/×3 are red; the six modes are all drawn.
    assert_eq!(
        red.as_array().unwrap().len() + black.as_array().unwrap().len(),
        6
    );
    assert!(red
        .as_array()
        .unwrap()
        .iter()
        .any(|v| v["mode"].as_str().unwrap().contains("heave")));
}
