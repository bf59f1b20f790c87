//! The Shanti Sagar XVI reference case (`examples/shanti-sagar-xvi/`): the rubber cabin
//! reproduces the supplier's natural frequencies (thesis Table 2), the NSM redesign has all six
//! modes inside the vessel's lowest isolation window, and the design files parse as the API's
//! cabin and vessel bodies.

use analysis::cabin::Cabin;
use analysis::vessel::Vessel;
use analysis::{Kind, KindResult, NoControl};
use serde_json::{json, Value};

const CABIN_RUBBER: &str = include_str!("../../../examples/shanti-sagar-xvi/cabin-rubber.json");
const CABIN_NSM: &str = include_str!("../../../examples/shanti-sagar-xvi/cabin-nsm.json");
const VESSEL: &str = include_str!("../../../examples/shanti-sagar-xvi/vessel.json");
const DESIGN_RUBBER: &str = include_str!("../../../examples/shanti-sagar-xvi/design-rubber.json");
const DESIGN_NSM: &str = include_str!("../../../examples/shanti-sagar-xvi/design-nsm.json");

/// Natural frequencies `(dominant DOF, Hz)` from the `modal` kind, by ascending frequency.
fn modes(cabin_text: &str) -> Vec<(String, f64)> {
    let cabin: Value = serde_json::from_str(cabin_text).unwrap();
    let report = analysis::run(Kind::Modal, &json!({ "cabin": cabin }), &NoControl).unwrap();
    let KindResult::Modal(r) = report.result else {
        panic!("a modal report carries a modal result")
    };
    r.modes
        .iter()
        .map(|m| (m.dominant_dof.clone(), m.frequency_hz))
        .collect()
}

/// Thesis Table 2 (Royal IHC, MTI), by direction.
const TABLE_2_HZ: [(&str, f64); 6] = [
    ("surge", 4.44),
    ("sway", 6.67),
    ("heave", 8.03),
    ("roll", 14.60),
    ("pitch", 14.48),
    ("yaw", 11.89),
];

/// Table 2 states its frequencies to two decimals (0.01 Hz), so ±0.01 Hz is the resolution of
/// the source: the fit cannot be judged finer than the supplier wrote it, and the rounding of
/// the example's stiffnesses (1 N/m) and inertias (0.1 kg·m²) moves a frequency by < 1e-5 Hz.
const TABLE_2_TOLERANCE_HZ: f64 = 0.01;

#[test]
fn rubber_cabin_reproduces_the_suppliers_natural_frequencies() {
    let got = modes(CABIN_RUBBER);
    assert_eq!(got.len(), 6);
    for (dof, table) in TABLE_2_HZ {
        let found: Vec<f64> = got
            .iter()
            .filter(|(d, _)| d == dof)
            .map(|(_, f)| *f)
            .collect();
        assert_eq!(found.len(), 1, "one {dof} mode expected, got {got:?}");
        assert!(
            (found[0] - table).abs() <= TABLE_2_TOLERANCE_HZ,
            "{dof}: model {:.4} Hz, Table 2 {table} Hz",
            found[0]
        );
    }
}

/// The 0.3–2 Hz gap between the wave motion and the cutter's blade passing (thesis §3.2.5,
/// Table 5), narrowed by the 20 % resonance margin: 0.3 · 1.2 = 0.36 Hz, 2 / 1.2 = 1.667 Hz.
const WINDOW_HZ: (f64, f64) = (0.3 * 1.2, 2.0 / 1.2);

#[test]
fn nsm_cabin_has_all_six_modes_inside_the_lowest_isolation_window() {
    let got = modes(CABIN_NSM);
    assert_eq!(got.len(), 6);
    for (dof, f) in &got {
        assert!(
            (WINDOW_HZ.0..=WINDOW_HZ.1).contains(f),
            "{dof} mode at {f:.3} Hz is outside {:.2}–{:.2} Hz",
            WINDOW_HZ.0,
            WINDOW_HZ.1
        );
    }
    let heave = got.iter().find(|(d, _)| d == "heave").unwrap().1;
    assert!(
        (heave - 1.0).abs() < 1e-3,
        "heave sized for 1.0 Hz, got {heave}"
    );
}

#[test]
fn design_files_carry_the_apis_cabin_and_vessel_bodies() {
    let vessel_alone: Value = serde_json::from_str(VESSEL).unwrap();
    Vessel::from_json(&vessel_alone, "").unwrap();
    for (name, text, cabin_text) in [
        ("design-rubber.json", DESIGN_RUBBER, CABIN_RUBBER),
        ("design-nsm.json", DESIGN_NSM, CABIN_NSM),
    ] {
        let design: Value = serde_json::from_str(text).unwrap();
        let cabin =
            Cabin::from_json(&design["cabin"], "/cabin").unwrap_or_else(|e| panic!("{name}: {e}"));
        Vessel::from_json(&design["vessel"], "/vessel").unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(design["use"], "crew_accommodation", "{name}");
        // The design files inline exactly the example's cabin and vessel.
        assert_eq!(
            design["cabin"],
            serde_json::from_str::<Value>(cabin_text).unwrap(),
            "{name}"
        );
        assert_eq!(design["vessel"], vessel_alone, "{name}");
        assert_eq!(cabin.mounts().len(), 4, "{name}");
    }
}
