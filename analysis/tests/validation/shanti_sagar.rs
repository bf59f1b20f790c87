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

/// The lowest isolation window `GET /vessels/{id}/excitation` advertises for the vessel: the
/// gap between the cutter's shaft rate (to 40/60 Hz) and its blade passing (from 2 Hz),
/// narrowed by the 20 % resonance margin (the thesis' 0.3–2 Hz gap, between the primary
/// bands only, would be 0.36–1.67 Hz).
fn lowest_window() -> analysis::spectra::Window {
    let v = Vessel::from_json(&serde_json::from_str(VESSEL).unwrap(), "").unwrap();
    analysis::excitation::excitation(&v, &[], 0.2).windows[0].clone()
}

#[test]
fn nsm_cabin_has_all_six_modes_inside_the_lowest_isolation_window() {
    let w = lowest_window();
    assert!(
        (w.min_hz - 0.8).abs() < 1e-12 && (w.max_hz - 1.6).abs() < 1e-12,
        "{w:?}"
    );
    let got = modes(CABIN_NSM);
    assert_eq!(got.len(), 6);
    for (dof, f) in &got {
        assert!(
            (w.min_hz..=w.max_hz).contains(f),
            "{dof} mode at {f:.3} Hz is outside {:.2}–{:.2} Hz",
            w.min_hz,
            w.max_hz
        );
    }
    let heave = got.iter().find(|(d, _)| d == "heave").unwrap().1;
    assert!(
        (heave - 1.0).abs() < 1e-3,
        "heave sized for 1.0 Hz, got {heave}"
    );
}

/// `86,223 N`.
fn thousands(x: f64) -> String {
    let n = x.round() as i64;
    let s = n.abs().to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    format!("{}{out} N", if n < 0 { "−" } else { "" })
}

/// The approval check of a design file, as `deckvib-worker check` runs it.
fn check(design: &str) -> analysis::kinds::approval_check::ApprovalCheckResult {
    let input: Value = serde_json::from_str(design).unwrap();
    match analysis::run(Kind::ApprovalCheck, &input, &NoControl)
        .unwrap()
        .result
    {
        KindResult::ApprovalCheck(r) => r,
        other => panic!("{other:?}"),
    }
}

/// The README quotes what the program prints: the window, the margins of the rubber design's
/// modes, the verdicts. Each quoted sentence is generated here from the program's numbers.
#[test]
fn the_readme_quotes_what_the_program_prints() {
    // Compared with its line breaks as spaces: a quote may wrap.
    let readme = include_str!("../../../examples/shanti-sagar-xvi/README.md")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let missing = std::cell::RefCell::new(Vec::new());
    let quoted = |s: &str| {
        println!("VALIDATION README quotes: {s}");
        if !readme.contains(s) {
            missing.borrow_mut().push(s.to_string());
        }
    };
    let w = lowest_window();
    quoted(&format!(
        "the lowest isolation window deckvib advertises is {:.2}–{:.2} Hz",
        w.min_hz, w.max_hz
    ));
    let rubber = check(DESIGN_RUBBER);
    let margin_of = |dof: &str, band: &str| -> Vec<f64> {
        rubber
            .findings
            .iter()
            .filter(|f| f.rule == "resonance_margin")
            .filter(|f| f.mode.is_some_and(|m| rubber.mode_dofs[m - 1] == dof))
            .filter(|f| f.message.contains(band))
            .filter_map(|f| f.margin_percent)
            .collect()
    };
    let surge = margin_of("surge", "blade passing ×1");
    let heave = margin_of("heave", "blade passing ×2");
    quoted(&format!(
        "the surge mode (4.44 Hz) {:.1} % above the cutter's blade passing ×1",
        surge[0]
    ));
    quoted(&format!(
        "the heave mode (8.03 Hz) {:.1} % above its 2nd harmonic",
        heave[0]
    ));
    let mut rocking: Vec<f64> = ["pitch", "roll"]
        .iter()
        .flat_map(|d| {
            [
                "diesel engines",
                "e-motors",
                "inboard dredge pump blade passing ×1",
            ]
            .iter()
            .flat_map(move |b| margin_of(d, b))
        })
        .collect();
    rocking.sort_by(f64::total_cmp);
    assert!(!rocking.is_empty());
    quoted(&format!(
        "pitch and roll (14.5 Hz) {:.1}–{:.1} % below",
        rocking[0],
        rocking[rocking.len() - 1]
    ));
    let errors = rubber
        .findings
        .iter()
        .filter(|f| f.rule == "resonance_margin")
        .count();
    quoted(&format!("{errors} resonance errors"));
    let nsm = check(DESIGN_NSM);
    assert_eq!(
        nsm.verdict,
        analysis::kinds::approval_check::Verdict::Pass,
        "{:?}",
        nsm.findings
    );
    let rb = nsm.robustness.as_ref().unwrap();
    quoted(&format!(
        "{} of {} robustness samples pass",
        rb.samples - rb.failed_samples,
        rb.samples
    ));
    let sizing: Value = serde_json::from_str(include_str!(
        "../../../examples/shanti-sagar-xvi/nsm-sizing.json"
    ))
    .unwrap();
    let KindResult::NsmSizing(analysis::kinds::nsm_sizing::NsmSizingResult::Isolator(z)) =
        analysis::run(Kind::NsmSizing, &sizing, &NoControl)
            .unwrap()
            .result
    else {
        panic!("an isolator's nsm_sizing report")
    };
    let cases = &z.payload_sensitivity;
    let f: Vec<f64> = cases
        .iter()
        .filter_map(|c| c.isolation_frequency_hz)
        .collect();
    quoted(&format!(
        "shifts the equilibrium ∓{:.1} mm and the frequency to {:.2}–{:.2} Hz",
        1e3 * cases[0].equilibrium_shift_m.unwrap().abs(),
        f.iter().copied().fold(f64::INFINITY, f64::min),
        f.iter().copied().fold(0.0, f64::max)
    ));
    quoted(&format!(
        "P = {}, Ls = {:.2} mm",
        thousands(z.preload_n),
        1e3 * z.preload_compression_m.unwrap()
    ));
    let missing = missing.into_inner();
    assert!(missing.is_empty(), "README.md must quote: {missing:#?}");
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
