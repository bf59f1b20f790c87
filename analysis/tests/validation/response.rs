//! The `response` kind against hand calculations: a tonal band through the SDOF
//! transmissibility of a decoupled heave mode, the ISO 6954 value of one tone, a roll RAO at a
//! deck point 5 m below the cabin reaching it as sway plus roll, bands without a deck level,
//! and a measured PSD's rms.

use analysis::criteria::wm_velocity_gain;
use analysis::frf::sdof_transmissibility;
use analysis::response::unit_shape;
use analysis::spectra::Direction;
use analysis::{run, Kind, KindResult, NoControl};
use serde_json::{json, Value};
use std::f64::consts::{PI, SQRT_2};

/// 4,000 kg box on four mounts in the plane of its CoG (z = 0): the six modes separate, and
/// heave is an SDOF of K = 4 kz with damping ratio exactly ζ (c = 2ζ√(k m/4) per mount).
fn cabin(kz: f64, zeta: f64) -> Value {
    let mounts: Vec<Value> = [(1.5, 1.25), (1.5, -1.25), (-1.5, 1.25), (-1.5, -1.25)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [1.0e5, 1.0e5, kz], "damping_ratio": zeta})
        })
        .collect();
    json!({"name": "box", "mass_kg": 4000.0, "cog_m": [0.0, 0.0, 0.0], "box_m": [3.0, 2.5, 2.5],
           "mounts": mounts, "points": [{"name": "cog", "position_m": [0.0, 0.0, 0.0]},
                                        {"name": "port", "position_m": [0.0, 1.0, 0.0]}]})
}

fn vessel_with(source: Value) -> Value {
    json!({"name": "test dredger", "vessel_type": "cutter_suction_dredger", "length_overall_m": 100.0,
           "beam_m": 18.0, "depth_m": 5.0, "draught_m": 3.0, "sources": [source]})
}

fn result(input: &Value) -> analysis::kinds::response::ResponseResult {
    let r = run(Kind::Response, input, &NoControl).expect("response runs");
    match r.result {
        KindResult::Response(x) => x,
        other => panic!("not a response: {other:?}"),
    }
}

/// Heave natural frequency of [`cabin`] [Hz].
fn f_heave(kz: f64) -> f64 {
    (4.0 * kz / 4000.0).sqrt() / (2.0 * PI)
}

#[test]
fn a_tonal_band_goes_through_the_sdof_transmissibility_by_hand() {
    // Cutter at one speed, 30 rpm × 6 blades = 3 Hz; deck level 2 mm/s rms vertical.
    let (kz, zeta) = (2.0e5, 0.05);
    let src = json!({"kind": "cutter", "name": "cutter", "rpm": 30.0, "blades": 6, "harmonics": 1,
        "amplitude": {"value": 2.0, "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z"}});
    let r = result(&json!({"cabin": cabin(kz, zeta), "vessel": vessel_with(src)}));
    let fn_ = f_heave(kz);
    let t = sdof_transmissibility(3.0 / fn_, zeta).norm();
    let p = &r.points[0];
    let z = &p.axes[2];
    // Bands: shaft order 1 (0.5 Hz, no level) and blade passing ×1 (3 Hz, the level).
    assert_eq!(z.bands.len(), 2);
    let bp = z
        .bands
        .iter()
        .find(|b| b.input.contains("blade passing ×1"))
        .unwrap();
    // Tolerance 1e-9: the same closed form through a 6×6 complex solve.
    assert!(
        (bp.transmissibility_max - t).abs() < 1e-9 * t,
        "{} vs {t}",
        bp.transmissibility_max
    );
    let resp = bp.response_max.unwrap();
    assert!((resp.velocity_rms_mm_per_s - 2.0 * t).abs() < 1e-9);
    // Amplitude, displacement and acceleration of the same tone: v̂ = √2 v_rms, x̂ = v̂/ω, â = ωv̂.
    let w = 2.0 * PI * 3.0;
    assert!((resp.velocity_mm_per_s - 2.0 * SQRT_2 * t).abs() < 1e-9);
    assert!((resp.displacement_mm - 2.0 * SQRT_2 * t / w).abs() < 1e-9);
    assert!((resp.acceleration_m_per_s2 - 2.0e-3 * SQRT_2 * t * w).abs() < 1e-12);
    assert_eq!(bp.deck.unwrap().velocity_rms_mm_per_s, 2.0);
    // The shaft-order band has no level: transmissibility only.
    let so = z
        .bands
        .iter()
        .find(|b| b.input.contains("shaft order"))
        .unwrap();
    assert!(so.response_max.is_none() && so.deck.is_none());
    // Heave is decoupled: nothing in x or y at the CoG.
    for a in &p.axes[..2] {
        for b in &a.bands {
            assert!(
                b.transmissibility_max < 1e-12,
                "{}: {}",
                a.axis,
                b.transmissibility_max
            );
        }
    }
    // ISO 6954: one tone at 3 Hz weighted by Wm as a velocity weighting.
    let want = wm_velocity_gain(3.0) * 2.0 * t;
    let got = z.iso6954_velocity_mm_per_s.value;
    assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
    // One tone covers 3 Hz of 1–80 Hz: partially assessed, a lower bound.
    assert_eq!(
        z.iso6954_velocity_mm_per_s.assessment,
        analysis::response::Assessment::PartiallyAssessed
    );
    // The 0.5 Hz band without a level is named as missing only where it is in range (ISO
    // 2631's 0.5–80 Hz includes it, ISO 6954's 1–80 Hz does not).
    assert_eq!(z.iso6954_velocity_mm_per_s.bands_without_level, 0);
    assert_eq!(z.iso2631_acceleration_m_per_s2.bands_without_level, 1);
    // ISO 2631-1 Wk on the rms acceleration.
    let a_rms = 2.0e-3 * t * w;
    let wk = analysis::criteria::Weighting::Wk.gain(3.0);
    assert!((z.iso2631_acceleration_m_per_s2.value - wk * a_rms).abs() < 1e-12);
}

#[test]
fn a_band_over_a_speed_range_reports_its_worst_frequency_and_centre() {
    // Heave at 8 Hz; cutter 20–40 rpm × 6 blades: BPF 2–4 Hz, ×2 at 4–8 Hz reaches resonance.
    let kz = (2.0 * PI * 8.0_f64).powi(2) * 4000.0 / 4.0;
    let zeta = 0.05;
    let src =
        json!({"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6});
    let r = result(&json!({"cabin": cabin(kz, zeta), "vessel": vessel_with(src)}));
    let z = &r.points[0].axes[2];
    let h2 = z.bands.iter().find(|b| b.input.contains("×2")).unwrap();
    // The SDOF peak lies just below fₙ, at r = √(√(1 + 8ζ²) − 1)/(2ζ) = 0.9975: inside the
    // band, located there (not read at the 8 Hz edge).
    let rp = ((1.0 + 8.0 * zeta * zeta).sqrt() - 1.0).sqrt() / (2.0 * zeta);
    assert!(
        (h2.transmissibility_max_at_hz / (8.0 * rp) - 1.0).abs() < 1e-4,
        "{} vs {}",
        h2.transmissibility_max_at_hz,
        8.0 * rp
    );
    let tp = sdof_transmissibility(rp, zeta).norm();
    assert!((h2.transmissibility_max - tp).abs() < 1e-9 * tp);
    assert!(tp > sdof_transmissibility(1.0, zeta).norm());
    let tc = sdof_transmissibility(6.0 / 8.0, zeta).norm();
    assert!((h2.transmissibility_centre - tc).abs() < 1e-9 * tc);
    // No level anywhere: comfort is not assessed, and the bands are counted as missing.
    assert_eq!(
        z.iso6954_velocity_mm_per_s.assessment,
        analysis::response::Assessment::NotAssessed
    );
    assert_eq!(z.iso6954_velocity_mm_per_s.value, 0.0);
    assert_eq!(r.inputs.bands_with_level, 0);
    assert_eq!(r.inputs.bands_without_level, 4);
    let rep = run(Kind::Response, &json!({"cabin": cabin(kz, zeta), "vessel": vessel_with(json!({"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6}))}), &NoControl).unwrap();
    assert!(
        rep.summary.contains("No deck level is known"),
        "{}",
        rep.summary
    );
    assert!(rep.warnings.iter().any(|w| w.contains("never assumed")));
}

#[test]
fn the_rigid_body_transform_of_a_deck_rotation() {
    // Roll θ at a deck point 5 m below the CoG: u = θ × (cog − P) = θ e_x × 5 e_z = −5θ e_y.
    let s = unit_shape(Direction::Roll, [0.0, 0.0, -5.0], [0.0, 0.0, 0.0]);
    assert_eq!(s, [0.0, -5.0, 0.0, 1.0, 0.0, 0.0]);
    // 5 m to starboard of the CoG: heave +5θ at the CoG (the port side rises with +roll).
    let s = unit_shape(Direction::Roll, [0.0, -5.0, 0.0], [0.0, 0.0, 0.0]);
    assert_eq!(s, [0.0, 0.0, 5.0, 1.0, 0.0, 0.0]);
}

#[test]
fn a_roll_rao_5_m_below_the_cabin_reaches_it_as_sway_plus_roll() {
    // Roll RAO 2 deg/m flat over 0.05–0.3 Hz, about a point 5 m below the cabin's CoG; a
    // stiff cabin (heave 20 Hz, sway 7.9 Hz) follows the deck at wave frequencies (|H| − 1 <
    // 1e-3 below 0.3 Hz), so the CoG sways 5 m × θ and a point 1 m to port heaves 1 m × θ.
    let kz = (2.0 * PI * 20.0_f64).powi(2) * 4000.0 / 4.0;
    let zero = json!({"amplitude": [[0.0, 0.0]], "phase_deg": [[0.0, 0.0]]});
    let rao = json!({"reference_point_m": [0.0, 0.0, -5.0], "frequencies_hz": [0.05, 0.3], "headings_deg": [90.0],
        "surge": zero, "sway": zero, "heave": zero, "pitch": zero, "yaw": zero,
        "roll": {"amplitude": [[2.0, 2.0]], "phase_deg": [[0.0, 0.0]]}});
    let spectrum = json!({"name": "beam sea response", "kind": "vessel_response", "heading_deg": 90.0,
        "position_m": [0.0, 0.0, -5.0], "rao": rao,
        "sea_state": {"kind": "jonswap", "hs_m": 1.0, "tp_s": 6.0, "gamma": 3.3}});
    let grid = json!({"start": 0.05, "stop": 0.3, "points": 2000, "spacing": "lin"});
    let mut c = cabin(kz, 0.02);
    for m in c["mounts"].as_array_mut().unwrap() {
        m["stiffness_n_per_m"] = json!([2.5e6, 2.5e6, kz]);
    }
    let r =
        result(&json!({"cabin": c, "spectra": [{"spectrum": spectrum}], "frequencies_hz": grid}));
    // θ rms by hand: 2 deg/m → rad, times √m0 of the sea state over the same band.
    let sea = analysis::spectra::SeaState::jonswap(
        1.0,
        6.0,
        Some(3.3),
        0.07,
        0.09,
        analysis::spectra::Normalisation::Dnv,
    )
    .unwrap();
    let f: Vec<f64> = (0..2000).map(|i| 0.05 + 0.25 * i as f64 / 1999.0).collect();
    let s: Vec<f64> = f.iter().map(|x| sea.s_hz(*x)).collect();
    let theta_rms = 2.0_f64.to_radians() * analysis::spectra::band_rms(&f, &s, 0.05, 0.3);
    let cog = &r.points[0];
    let sway = cog.axes[1].broadband[0].displacement_rms_mm * 1e-3;
    // Tolerance 1e-3: the cabin's own dynamics at 0.3 Hz (|H| = 1 + O((f/fn)²)).
    assert!(
        (sway - 5.0 * theta_rms).abs() < 1e-3 * 5.0 * theta_rms,
        "{sway} vs {}",
        5.0 * theta_rms
    );
    assert!(cog.axes[2].broadband[0].displacement_rms_mm < 1e-6 * sway * 1e3);
    assert!(cog.axes[0].broadband[0].displacement_rms_mm < 1e-9);
    let port = &r.points[1];
    let heave = port.axes[2].broadband[0].displacement_rms_mm * 1e-3;
    assert!(
        (heave - theta_rms).abs() < 1e-3 * theta_rms,
        "{heave} vs {theta_rms}"
    );
    // The deck under the point moves the same (the cabin follows it).
    let deck = port.axes[2].broadband[0].deck_velocity_rms_mm_per_s;
    let cab = port.axes[2].broadband[0].velocity_rms_mm_per_s;
    assert!((deck - cab).abs() < 2e-3 * deck);
}

#[test]
fn a_sea_state_alone_is_not_deck_motion() {
    let sea = json!({"name": "design sea", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0});
    let rep = run(
        Kind::Response,
        &json!({"cabin": cabin(2e5, 0.05), "spectra": [{"spectrum": sea}]}),
        &NoControl,
    )
    .unwrap();
    assert!(
        rep.warnings
            .iter()
            .any(|w| w.contains("wave elevation, not deck motion")),
        "{:?}",
        rep.warnings
    );
}

#[test]
fn a_measured_velocity_psd_integrates_to_its_rms() {
    // Flat velocity PSD 1 (mm/s)²/Hz over 1–81 Hz vertical on a stiff cabin (200 Hz heave):
    // deck rms = √80 mm/s; the cabin follows below its resonance to within (f/fn)² ≈ 16 %
    // at 81 Hz, so compare the deck's rms, which is exact.
    let kz = (2.0 * PI * 200.0_f64).powi(2) * 4000.0 / 4.0;
    let f: Vec<f64> = (0..=800).map(|i| 1.0 + 0.1 * i as f64).collect();
    let v = vec![1.0; f.len()];
    let m = json!({"name": "deck z", "kind": "measured", "quantity": "velocity", "metric": "psd",
        "unit": "(mm/s)^2/Hz", "direction": "z", "frequency_hz": f, "value": v});
    let r = result(&json!({"cabin": cabin(kz, 0.05), "spectra": [{"spectrum": m}]}));
    let b = &r.points[0].axes[2].broadband[0];
    assert!(
        (b.deck_velocity_rms_mm_per_s - 80f64.sqrt()).abs() < 1e-9,
        "{}",
        b.deck_velocity_rms_mm_per_s
    );
}

#[test]
fn bad_inputs_are_named() {
    let e = analysis::validate(Kind::Response, &json!({"cabin": cabin(2e5, 0.05)})).unwrap_err();
    assert!(e.errors.iter().any(|f| f.pointer == "/vessel"), "{e:?}");
    let bad = json!({"name": "x", "kind": "measured", "quantity": "velocity", "metric": "rms", "unit": "mm/s",
        "direction": "roll", "frequency_hz": [4.0], "value": [1.0]});
    let e = analysis::validate(
        Kind::Response,
        &json!({"cabin": cabin(2e5, 0.05), "spectra": [{"spectrum": bad}]}),
    )
    .unwrap_err();
    assert!(
        e.errors
            .iter()
            .any(|f| f.pointer == "/spectra/0/spectrum/direction"),
        "{e:?}"
    );
}
