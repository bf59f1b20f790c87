//! The printable report's newer figures and the stored text it reads: a transmissibility
//! report with awkward numbers reads back from its text unchanged; the heave–rotation cross
//! terms are drawn where an off-centre CoG couples them; the NSM design studies of thesis Figs. 4-10 to 4-12; the
//! folds of a 6-DOF curve marked.

use analysis::kinds::nsm_sizing::{design_families, family_design};
use analysis::{Kind, KindResult, NoControl, Report};
use serde_json::{json, Value};

fn page(input: &Value, r: &Report) -> String {
    let meta = render::JobMeta {
        job_id: "job-1".into(),
        ..Default::default()
    };
    render::report_html(&meta, input, r)
}

/// A box on four mounts in the plane of its CoG, the CoG moved by `[x, y]`.
fn cabin(offset_m: [f64; 2]) -> Value {
    let mount = |n: &str, x: f64, y: f64| json!({"name": n, "position_m": [x, y, 0.0], "stiffness_n_per_m": [1e5, 1e5, 4e5], "damping_ratio": 0.05});
    json!({"name": "box", "mass_kg": 4000.0, "cog_m": [offset_m[0], offset_m[1], 0.0], "box_m": [3.0, 2.5, 2.5],
        "mounts": [mount("fl", 1.5, 1.25), mount("fr", 1.5, -1.25), mount("al", -1.5, 1.25), mount("ar", -1.5, -1.25)],
        "points": [{"name": "seat", "position_m": [0.5, 0.3, 0.4]}]})
}

fn transmissibility(offset_m: [f64; 2]) -> (Value, Report) {
    // The full report (the compliance too), so every table is read back.
    let input = json!({"cabin": cabin(offset_m), "frequencies_hz": {"start": 0.5, "stop": 50.0, "points": 40},
        "outputs": {"compliance": true}});
    let r = analysis::run(Kind::Transmissibility, &input, &NoControl).unwrap();
    (input, r)
}

/// The stored text of a report whose arrays hold singular rows, negative zero and extreme
/// magnitudes reads back into the same typed result, bit for bit.
#[test]
fn awkward_numbers_read_back_from_the_stored_text_bit_for_bit() {
    let (_, mut r) = transmissibility([0.3, 0.0]);
    let KindResult::Transmissibility(t) = &mut r.result else {
        panic!()
    };
    t.transmissibility.magnitude[2] = None;
    t.transmissibility.phase_deg[2] = None;
    let specials = [-0.0, 5e-324, f64::MAX, 1e-7, 0.1 + 0.2, 1e21];
    for (n, x) in specials.iter().enumerate() {
        t.compliance.as_mut().unwrap().magnitude[5]
            .as_mut()
            .unwrap()[n][n] = *x;
        t.points[0].phase_deg[7].as_mut().unwrap()[n % 3][n] = *x;
    }
    let text = serde_json::to_string(&r).unwrap();
    let back = render::report_from_str(&text).unwrap();
    let (KindResult::Transmissibility(a), KindResult::Transmissibility(b)) =
        (&r.result, &back.result)
    else {
        panic!()
    };
    assert_eq!(a, b);
    let bits = |m: &analysis::frf::MatrixSeries| -> Vec<u64> {
        m.magnitude
            .iter()
            .chain(&m.phase_deg)
            .flatten()
            .flat_map(|x| x.iter().flatten().map(|v| v.to_bits()))
            .collect()
    };
    assert_eq!(
        bits(a.compliance.as_ref().unwrap()),
        bits(b.compliance.as_ref().unwrap())
    );
    assert_eq!(bits(&a.transmissibility), bits(&b.transmissibility));
    assert!(b.transmissibility.magnitude[2].is_none());
    assert!(b.compliance.as_ref().unwrap().magnitude[5].unwrap()[0][0].is_sign_negative());
    // And it writes the same text again.
    assert_eq!(
        serde_json::to_string(&back.result).unwrap(),
        serde_json::to_string(&r.result).unwrap()
    );
}

#[test]
fn heave_rotation_cross_terms_are_drawn_where_the_cog_is_off_centre() {
    let (input, r) = transmissibility([0.0, 0.0]);
    let html = page(&input, &r);
    assert!(!html.contains("Heave–rotation cross terms"));
    let (input, r) = transmissibility([0.3, 0.0]);
    let html = page(&input, &r);
    assert!(html.contains("Heave–rotation cross terms |H_ij|"));
    assert!(html.contains("heave per base pitch") && html.contains("pitch per base heave"));
    assert!(!html.contains("heave per base roll"));
}

#[test]
fn nsm_design_studies_of_thesis_figs_4_10_to_4_12() {
    let input = json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "main_stiffness_n_per_m": 450.0,
                       "bar_length_m": 0.1, "secondary_stiffness_n_per_m": 2000.0, "stroke_m": 0.03});
    let r = analysis::run(Kind::NsmSizing, &input, &NoControl).unwrap();
    let html = page(&input, &r);
    let KindResult::NsmSizing(res) = &r.result else {
        panic!()
    };
    let (_, s) = family_design(res).unwrap();
    let families = design_families(s);
    assert_eq!(families.len(), 3);
    assert!(html.contains("Design studies (thesis §4.1.3)"));
    for f in &families {
        // Each family's F(z) and k(z), every variant in the legend.
        assert!(
            html.matches(&render::fmt::esc(f.title).to_string()).count() >= 2,
            "{}",
            f.name
        );
        for v in &f.variants {
            assert!(
                html.contains(&render::fmt::esc(&v.label).to_string()),
                "{}",
                v.label
            );
        }
    }
    for fig in ["Fig. 4-10", "Fig. 4-11", "Fig. 4-12"] {
        assert!(html.contains(fig), "{fig}");
    }
}

/// The 6-DOF NSM cabin in heave at 10 mm by continuation folds twice: the page marks the
/// folds on the excited DOF's chart, as it does for the 1-DOF isolator.
#[test]
fn six_dof_folds_are_marked_on_the_excited_dof_chart() {
    let k_req = std::f64::consts::TAU.powi(2) * 1000.0;
    let nsm = json!({"main_stiffness_n_per_m": 2.0 * k_req, "secondary_stiffness_n_per_m": k_req * 0.3 / 2.0 / 0.1,
                     "bar_length_m": 0.3, "preload_compression_m": 0.1});
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 1.2], "stiffness_n_per_m": [k_req, k_req, 0.0], "damping_ratio": 0.03, "nsm": nsm});
    let input = json!({
        "cabin": {"mass_kg": 4000.0, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
                  "mounts": [mount("fp", 1.2, 1.0), mount("fs", 1.2, -1.0), mount("ap", -1.2, 1.0), mount("as", -1.2, -1.0)]},
        "base_direction": "heave", "method": "continuation", "base_amplitudes_m": [0.01],
        "frequencies_hz": {"start": 0.3, "stop": 5.0, "points": 8}
    });
    let r = analysis::run(Kind::NonlinearTransmissibility, &input, &NoControl).unwrap();
    let KindResult::NonlinearTransmissibility(
        analysis::kinds::nonlinear::NonlinearTransmissibilityResult::Cabin(c),
    ) = &r.result
    else {
        panic!()
    };
    assert!(c.folds.len() >= 2);
    let html = page(&input, &r);
    assert!(html.contains("jump / fold"), "no fold marks");
    assert!(html.contains("jumps and folds of the excited DOF as black dots"));
}
