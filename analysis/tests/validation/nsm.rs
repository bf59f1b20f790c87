//! NSM model and sizing: the thesis prototype, the 248 mm linear-spring
//! deflection, the force laws against their closed forms, the sizing round trip into a cabin,
//! payload sensitivity, warnings and input errors.

use std::f64::consts::TAU;

use analysis::nonlinear::model::Restoring;
use analysis::nsm::sizing::{self, BarLength, MainSpring, SizingRequest, Variant};
use analysis::nsm::{ConstantPreloadNsm, Mechanism, SpringPreloadedNsm};
use analysis::{run, validate, Kind, NoControl, STANDARD_GRAVITY_M_PER_S2 as G};
use serde_json::{json, Value};

fn prototype_input() -> Value {
    // Thesis §5.1.2: 5 kg on a ≈450 N/m spring (1.5 Hz), preloaded to ≈1 Hz. The thesis gives
    // no bar length or k2; L = 0.1 m and k2 = 2000 N/m are this test's choice.
    json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "main_stiffness_n_per_m": 450.0,
           "bar_length_m": 0.1, "secondary_stiffness_n_per_m": 2000.0, "stroke_m": 0.03})
}

fn all_finite(v: &Value) -> bool {
    match v {
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(all_finite),
        Value::Object(o) => o.values().all(all_finite),
        _ => true,
    }
}

/// Thesis prototype: 5 kg on 450 N/m is 1.51 Hz (√(450/5)/2π = 1.5099 Hz); the preload sized
/// for 1.0 Hz gives exactly 1.0 Hz at k(0). Closed forms, so the tolerances are rounding
/// (1e-9 relative); "1.51" is checked to its printed 2 decimals.
#[test]
fn thesis_prototype_1_51_hz_to_1_0_hz() {
    let r = run(Kind::NsmSizing, &prototype_input(), &NoControl).unwrap();
    let s = &r.result.to_value();
    let f1 = s["main_spring_frequency_hz"].as_f64().unwrap();
    assert!((f1 - 1.51).abs() < 0.005, "{f1}");
    assert!((f1 - (90.0f64).sqrt() / TAU).abs() < 1e-12);
    println!(
        "VALIDATION prototype: f1 = {f1:.6} Hz, f_is = {:.12} Hz, k_req = {:.6} N/m, P = {:.6} N, Ls = {:.6} mm, δ = {:.3} mm, linear 1 Hz spring {:.3} mm, linear range ±{:.3} mm, k doubles at ±{:.3} mm, free length at ±{:.3} mm, +10 % payload shift {:.3} mm → {:.4} Hz",
        s["isolation_frequency_hz"].as_f64().unwrap(),
        s["required_stiffness_n_per_m"].as_f64().unwrap(),
        s["preload_n"].as_f64().unwrap(),
        s["preload_compression_m"].as_f64().unwrap() * 1e3,
        s["static_deflection_m"].as_f64().unwrap() * 1e3,
        s["linear_spring_static_deflection_m"].as_f64().unwrap() * 1e3,
        s["linear_range_m"].as_f64().unwrap() * 1e3,
        s["doubled_stiffness_deflection_m"].as_f64().unwrap() * 1e3,
        s["free_length_deflection_m"].as_f64().unwrap() * 1e3,
        s["payload_sensitivity"][1]["equilibrium_shift_m"].as_f64().unwrap() * 1e3,
        s["payload_sensitivity"][1]["isolation_frequency_hz"].as_f64().unwrap(),
    );
    let f_is = s["isolation_frequency_hz"].as_f64().unwrap();
    assert!((f_is - 1.0).abs() < 1e-9, "{f_is}");
    let k_req = TAU * TAU * 5.0;
    assert!((s["required_stiffness_n_per_m"].as_f64().unwrap() - k_req).abs() < 1e-9 * k_req);
    assert!((s["nsm_stiffness_n_per_m"].as_f64().unwrap() - (k_req - 450.0)).abs() < 1e-9 * 450.0);
    let p = (450.0 - k_req) * 0.1 / 2.0; // eq. 75
    assert!((s["preload_n"].as_f64().unwrap() - p).abs() < 1e-9 * p);
    assert!((s["preload_compression_m"].as_f64().unwrap() - p / 2000.0).abs() < 1e-12); // eq. 76
                                                                                        // Static deflection of the main spring m g / k1 = 109.0 mm; a linear 1 Hz spring: 248 mm.
    assert!((s["static_deflection_m"].as_f64().unwrap() - 5.0 * G / 450.0).abs() < 1e-12);
    let lin = s["linear_spring_static_deflection_m"].as_f64().unwrap();
    assert!(
        (lin - G / (TAU * TAU)).abs() < 1e-12 && (lin * 1e3).round() == 248.0,
        "{lin}"
    );
    for f in [
        "required_stiffness_n_per_m",
        "nsm_stiffness_n_per_m",
        "preload_n",
        "preload_compression_m",
        "static_deflection_m",
        "linear_range_m",
    ] {
        assert!(s[f].is_number(), "result field {f}");
    }
    assert!(all_finite(&r.result.to_value()));
    assert_eq!(r.plots.len(), 5, "F(z), k(z) and the three design studies");
    assert_eq!(
        r.plots[0].spec["$schema"],
        "https://vega.github.io/schema/vega-lite/v5.json"
    );
    assert!(r.summary.contains("1.510 Hz alone"), "{}", r.summary);
    assert!(r.warnings.iter().any(|w| w.contains("attached")));
}

/// 248 mm: the static deflection of any linear spring tuned to 1 Hz, δ = g/ω² (thesis eq. 43).
#[test]
fn linear_spring_of_1_hz_deflects_248_mm() {
    let delta = G / (TAU * 1.0).powi(2);
    assert!((delta - 0.2484).abs() < 5e-5, "{delta}");
}

/// The force laws against their closed forms (eq. 61, 69) at hand-picked points, and the
/// curves in the report equal to the laws (1e-12: the same arithmetic).
#[test]
fn force_laws_and_curves() {
    let n = SpringPreloadedNsm {
        main_stiffness_n_per_m: 450.0,
        secondary_stiffness_n_per_m: 2000.0,
        bar_length_m: 0.1,
        preload_compression_m: 0.006,
    };
    // z = 0.06 = 0.6 L: s = 0.8, ΔL = 0.02, P(z) = 2000 (0.006 − 0.02) = −28 N (spring pulls),
    // F_NSM = −2 (−28) (0.6/0.8) = 42 N, F = 27 + 42 = 69 N.
    assert!((n.nsm_force_n(0.06).unwrap() - 42.0).abs() < 1e-9);
    assert!((n.total_force_n(0.06).unwrap() - 69.0).abs() < 1e-9);
    assert!((n.preload_at_n(0.06).unwrap() + 28.0).abs() < 1e-9);
    let c = ConstantPreloadNsm {
        main_stiffness_n_per_m: 450.0,
        preload_n: 12.0,
        bar_length_m: 0.1,
    };
    // Constant P = 12 N at 0.6 L: F_NSM = −24 · 0.75 = −18 N; k = 450 − 24/(0.1 · 0.512).
    assert!((c.nsm_force_n(0.06).unwrap() + 18.0).abs() < 1e-9);
    assert!((c.total_stiffness_n_per_m(0.06).unwrap() - (450.0 - 24.0 / 0.0512)).abs() < 1e-9);
    // Odd force, even stiffness.
    for z in [0.01, 0.05, 0.09] {
        assert_eq!(n.total_force_n(-z).unwrap(), -n.total_force_n(z).unwrap());
        assert_eq!(n.total_stiffness_n_per_m(-z), n.total_stiffness_n_per_m(z));
    }
    let r = run(Kind::NsmSizing, &prototype_input(), &NoControl).unwrap();
    let mech: SpringPreloadedNsm = {
        let p = &r.result.to_value()["nsm"];
        SpringPreloadedNsm {
            main_stiffness_n_per_m: p["main_stiffness_n_per_m"].as_f64().unwrap(),
            secondary_stiffness_n_per_m: p["secondary_stiffness_n_per_m"].as_f64().unwrap(),
            bar_length_m: p["bar_length_m"].as_f64().unwrap(),
            preload_compression_m: p["preload_compression_m"].as_f64().unwrap(),
        }
    };
    let r_result = r.result.to_value();
    let curve = r_result["curve"].as_array().unwrap();
    assert_eq!(curve.len(), sizing::CURVE_SAMPLES);
    for c in curve {
        let z = c["deflection_m"].as_f64().unwrap();
        assert!(z.abs() <= 0.03 + 1e-15);
        assert!((c["force_n"].as_f64().unwrap() - mech.total_force_n(z).unwrap()).abs() < 1e-12);
        assert!(
            (c["stiffness_n_per_m"].as_f64().unwrap() - mech.total_stiffness_n_per_m(z).unwrap())
                .abs()
                < 1e-9
        );
    }
}

/// Linear range: k(z) within ±10 % of k(0) inside, outside just beyond; the doubling point
/// has k = 2 k(0); the free-length travel has P(z) = 0. Bisection resolves to ~1e-15 L, so
/// the checks use 1e-9.
#[test]
fn linear_range_doubling_and_free_length() {
    let r = run(Kind::NsmSizing, &prototype_input(), &NoControl).unwrap();
    let s = &r.result.to_value();
    let n = SpringPreloadedNsm {
        main_stiffness_n_per_m: 450.0,
        secondary_stiffness_n_per_m: 2000.0,
        bar_length_m: 0.1,
        preload_compression_m: s["preload_compression_m"].as_f64().unwrap(),
    };
    let k0 = n.stiffness_at_zero_n_per_m();
    let lr = s["linear_range_m"].as_f64().unwrap();
    assert_eq!(s["linear_range_limited_by"], "stiffness");
    assert!(((n.total_stiffness_n_per_m(lr).unwrap() - k0).abs() / k0 - 0.1).abs() < 1e-9);
    assert!((n.total_stiffness_n_per_m(0.99 * lr).unwrap() - k0).abs() < 0.1 * k0);
    // Small-z estimate k − k0 ≈ 3 k3 z² gives lr ≈ √(0.1 k0 / (3 k3)); exact is within 10 %.
    let est = (0.1 * k0 / (3.0 * n.cubic_stiffness_n_per_m3())).sqrt();
    assert!((lr / est - 1.0).abs() < 0.1, "{lr} vs {est}");
    let d = s["doubled_stiffness_deflection_m"].as_f64().unwrap();
    assert!((n.total_stiffness_n_per_m(d).unwrap() / k0 - 2.0).abs() < 1e-9);
    let fl = s["free_length_deflection_m"].as_f64().unwrap();
    assert!(n.preload_at_n(fl).unwrap().abs() < 1e-9);
}

/// Payload ±10 %: the new equilibrium solves F(z) = −ΔW (1e-9 N), a heavier payload sinks,
/// the shift is tens of mm for a 1 Hz NSM (docs/design.md) and no more than the linear estimate
/// ΔW/k(0) (hardening), and the frequency there is √(k(z)/m)/2π.
#[test]
fn payload_sensitivity() {
    let r = run(Kind::NsmSizing, &prototype_input(), &NoControl).unwrap();
    let s = &r.result.to_value();
    let n = SpringPreloadedNsm {
        main_stiffness_n_per_m: 450.0,
        secondary_stiffness_n_per_m: 2000.0,
        bar_length_m: 0.1,
        preload_compression_m: s["preload_compression_m"].as_f64().unwrap(),
    };
    let k0 = n.stiffness_at_zero_n_per_m();
    let cases = s["payload_sensitivity"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for c in cases {
        let factor = c["payload_factor"].as_f64().unwrap();
        let dw = (factor - 1.0) * 5.0 * G;
        let z = c["equilibrium_shift_m"].as_f64().unwrap();
        assert!(
            (n.total_force_n(z).unwrap() + dw).abs() < 1e-9,
            "F(z) = −ΔW"
        );
        assert_eq!(z < 0.0, factor > 1.0, "heavier sinks");
        assert!(z.abs() > 0.01 && z.abs() <= dw.abs() / k0, "{z}");
        let f = c["isolation_frequency_hz"].as_f64().unwrap();
        let k = n.total_stiffness_n_per_m(z).unwrap();
        assert!((f - (k / (factor * 5.0)).sqrt() / TAU).abs() < 1e-12);
        assert!(f > 1.0, "the stiffer region raises the frequency");
    }
}

/// Round trip into a cabin: the per-mount sizing of an asymmetric cabin (CoG off centre, so
/// the mounts carry different loads), pasted back as each mount's `nsm`, gives every mount
/// k(0) = k_req of its own load; the modal heave frequency is the target (rounding, 1e-9),
/// and the statics use the main spring alone — the main spring's deflection, not 248 mm.
#[test]
fn cabin_sizing_round_trips_into_the_modal_analysis() {
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [2.0e4, 2.0e4, 1.0e5]});
    let cabin = json!({
        "mass_kg": 4000.0, "cog_m": [0.3, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("fwd-port", 1.2, 1.0), mount("fwd-stbd", 1.2, -1.0), mount("aft-port", -1.2, 1.0), mount("aft-stbd", -1.2, -1.0)]
    });
    let input = json!({"cabin": cabin, "target_frequency_hz": 1.0, "allowable_static_deflection_m": 0.02,
                       "secondary_stiffness_n_per_m": 2.0e6, "stroke_m": 0.05});
    let r = run(Kind::NsmSizing, &input, &NoControl).unwrap();
    let r_result = r.result.to_value();
    let mounts = r_result["mounts"].as_array().unwrap();
    assert_eq!(mounts.len(), 4);
    let loads: Vec<f64> = mounts
        .iter()
        .map(|m| m["static_load_n"].as_f64().unwrap())
        .collect();
    assert!((loads.iter().sum::<f64>() - 4000.0 * G).abs() < 1e-6 * 4000.0 * G);
    assert!(
        loads[0] > loads[2] * 1.2,
        "fwd mounts carry more: {loads:?}"
    );
    let mut with_nsm = cabin.clone();
    for (i, m) in mounts.iter().enumerate() {
        let s = &m["sizing"];
        let k_req = (TAU * 1.0).powi(2) * m["mass_kg"].as_f64().unwrap();
        assert!((s["required_stiffness_n_per_m"].as_f64().unwrap() - k_req).abs() < 1e-9 * k_req);
        // Same static deflection at every mount: k1 = load / δ.
        assert!((s["static_deflection_m"].as_f64().unwrap() - 0.02).abs() < 1e-12);
        let p: analysis::cabin::NsmParams = serde_json::from_value(s["nsm"].clone()).unwrap();
        assert!(
            (p.stiffness_at_zero_n_per_m() - k_req).abs() < 1e-9 * k_req,
            "round trip k(0) = k_req"
        );
        with_nsm["mounts"][i]["stiffness_n_per_m"] = json!([2.0e4, 2.0e4, 0.0]);
        with_nsm["mounts"][i]["nsm"] = s["nsm"].clone();
    }
    assert!(!r.warnings.iter().any(|w| w.contains("tilted")));
    // k2 = 2e6 N/m gives Ls ≈ 74 mm < L = 100 mm (L = stroke / 0.5): a hardening design.
    assert!(
        !r.warnings
            .iter()
            .any(|w| w.contains("cannot give") || w.contains("softens")),
        "{:?}",
        r.warnings
    );
    // One k1 for all mounts instead: unequal sag, warned.
    let mut same_k1 = input.clone();
    same_k1
        .as_object_mut()
        .unwrap()
        .remove("allowable_static_deflection_m");
    same_k1["main_stiffness_n_per_m"] = json!(1.0e6); // sags 12.3 and 7.4 mm
    let r1 = run(Kind::NsmSizing, &same_k1, &NoControl).unwrap();
    assert!(
        r1.warnings.iter().any(|w| w.contains("tilted")),
        "{:?}",
        r1.warnings
    );
    let modal = run(Kind::Modal, &json!({"cabin": with_nsm}), &NoControl).unwrap();
    let modal_result = modal.result.to_value();
    let heave = modal_result["modes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["dominant_dof"] == "heave")
        .unwrap();
    // Each mount's k(0) is proportional to its load, so the stiffness centre is under the CoG
    // and heave decouples from pitch: exactly the target.
    println!(
        "VALIDATION cabin round trip: loads {loads:?} N, heave {:.12} Hz",
        heave["frequency_hz"].as_f64().unwrap()
    );
    assert!(
        (heave["frequency_hz"].as_f64().unwrap() - 1.0).abs() < 1e-9,
        "{heave}"
    );
    for m in modal_result["mounts"].as_array().unwrap() {
        let d = m["static_deflection_m"][2].as_f64().unwrap();
        assert!(
            (d - 0.02).abs() < 1e-9,
            "statics on the main spring: {d} m, not 0.248 m"
        );
    }
}

/// Evaluating an existing mechanism: too much preload makes k(0) ≤ 0 — warned, no isolation
/// frequency, no equilibrium for the payload cases; a stroke reaching L is warned and the
/// curve stays inside the domain; JSON stays finite.
#[test]
fn evaluation_warnings_snap_through_and_singular_stroke() {
    let input = json!({"mass_kg": 5.0, "main_stiffness_n_per_m": 450.0, "bar_length_m": 0.1,
                       "secondary_stiffness_n_per_m": 2000.0, "preload_compression_m": 0.02, "stroke_m": 0.12});
    let r = run(Kind::NsmSizing, &input, &NoControl).unwrap();
    let s = &r.result.to_value();
    assert!(s["stiffness_at_zero_n_per_m"].as_f64().unwrap() < 0.0);
    assert!(s["isolation_frequency_hz"].is_null() && s["target_frequency_hz"].is_null());
    assert!(s["positive_stiffness_deflection_m"].as_f64().unwrap() > 0.0);
    assert!(s["payload_sensitivity"][0]["equilibrium_shift_m"].is_null());
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("≤ 0") && w.contains("snaps through")),
        "{:?}",
        r.warnings
    );
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("reaches the bar length")),
        "{:?}",
        r.warnings
    );
    let zmax = s["curve"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["deflection_m"].as_f64().unwrap().abs())
        .fold(0.0, f64::max);
    assert!(zmax < 0.1);
    assert!(all_finite(&r.result.to_value()));
}

/// A soft secondary spring that would need Ls ≥ L is "a preload the secondary spring cannot
/// give"; a stroke of 0.96 L is "|z| → L within the stroke".
#[test]
fn preload_the_secondary_spring_cannot_give() {
    let mut input = prototype_input();
    input["secondary_stiffness_n_per_m"] = json!(100.0); // Ls = 12.6 N / 100 N/m = 126 mm > L
    input["stroke_m"] = json!(0.096);
    let r = run(Kind::NsmSizing, &input, &NoControl).unwrap();
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("cannot give the preload")),
        "{:?}",
        r.warnings
    );
    assert!(
        r.warnings.iter().any(|w| w.contains("|z| → L")),
        "{:?}",
        r.warnings
    );
    assert!(r.warnings.iter().any(|w| w.contains("softens")));
    assert!(r.result.to_value()["free_length_deflection_m"].is_null());
    assert!(
        r.result.to_value()["cubic_stiffness_n_per_m3"]
            .as_f64()
            .unwrap()
            < 0.0
    );
}

/// The shortest bar for a |z|/L limit is stroke / limit; the constant-preload variant sizes
/// to the same k(0) and softens.
#[test]
fn derived_bar_length_and_constant_preload_variant() {
    let req = SizingRequest {
        mass_kg: 5.0,
        target_frequency_hz: 1.0,
        main_spring: MainSpring::AllowableStaticDeflection(0.05),
        bar_length: BarLength::MaxDeflectionRatio(0.4),
        variant: Variant::ConstantPreload,
        secondary_stiffness_n_per_m: None,
        stroke_m: 0.04,
    };
    let m = sizing::design(&req).unwrap();
    assert!((m.bar_length_m() - 0.1).abs() < 1e-15); // 0.04 / 0.4, to rounding
    assert!((m.main_stiffness_n_per_m() - 5.0 * G / 0.05).abs() < 1e-9);
    assert!((m.stiffness_at_zero_n_per_m() - TAU * TAU * 5.0).abs() < 1e-9);
    assert!(matches!(m, Mechanism::ConstantPreload(_)));
    assert!(m.stiffness_n_per_m(0.03).unwrap() < m.stiffness_at_zero_n_per_m());
    let r = run(
        Kind::NsmSizing,
        &json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "allowable_static_deflection_m": 0.05,
                "max_deflection_ratio": 0.4, "variant": "constant_preload", "stroke_m": 0.04}),
        &NoControl,
    )
    .unwrap();
    assert!((r.result.to_value()["bar_length_m"].as_f64().unwrap() - 0.1).abs() < 1e-15);
    assert_eq!(r.result.to_value()["variant"], "constant_preload");
    assert!(r.result.to_value()["preload_compression_m"].is_null());
}

#[test]
fn bad_input_names_the_field() {
    let check = |patch: &dyn Fn(&mut Value), pointer: &str| {
        let mut input = prototype_input();
        patch(&mut input);
        let e = validate(Kind::NsmSizing, &input).unwrap_err();
        assert!(
            e.errors.iter().any(|x| x.pointer == pointer),
            "{pointer}: {e}"
        );
    };
    check(
        &|v| v["target_frequency_hz"] = json!(2.0),
        "/target_frequency_hz",
    );
    check(
        &|v| v["allowable_static_deflection_m"] = json!(0.1),
        "/allowable_static_deflection_m",
    );
    check(&|v| v["mass_kg"] = json!(-5.0), "/mass_kg");
    check(&|v| v["stroke"] = json!(0.1), "/stroke");
    check(
        &|v| v["max_deflection_ratio"] = json!(0.5),
        "/max_deflection_ratio",
    );
    check(
        &|v| v["preload_compression_m"] = json!(0.01),
        "/preload_compression_m",
    );
    check(&|v| v["variant"] = json!("magnetic"), "/variant");
    check(
        &|v| {
            v.as_object_mut()
                .unwrap()
                .remove("secondary_stiffness_n_per_m");
        },
        "/secondary_stiffness_n_per_m",
    );
    check(
        &|v| {
            v.as_object_mut().unwrap().remove("target_frequency_hz");
        },
        "/target_frequency_hz",
    );
    check(&|v| v["cabin"] = json!({"mass_kg": 1.0}), "/mass_kg");
    assert!(validate(Kind::NsmSizing, &prototype_input()).is_ok());
}

/// Same input, same report, bit for bit.
#[test]
fn deterministic() {
    let a = run(Kind::NsmSizing, &prototype_input(), &NoControl).unwrap();
    let b = run(Kind::NsmSizing, &prototype_input(), &NoControl).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}
