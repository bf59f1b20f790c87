//! Plots in every report: every plot of every kind's report — and the vessel's
//! excitation overview — validates against the official Vega-Lite v5 JSON schema, vendored
//! pinned in `tests/data/`; and the plots keep the conventions engineers read them by: legends
//! in DOF order (or the input's order), axis domains the data's own, period-1 branches drawn
//! apart by stability, points that are not period-1 steady states in a layer of their own,
//! folds marked, and the data carrying only what is drawn.

use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::TAU;
use std::sync::OnceLock;

use crate::support::nsm_1hz;
use analysis::dof::DOF_NAMES;
use analysis::plot::VEGA_LITE_SCHEMA;
use analysis::{run, Kind, KindResult, NoControl, Plot, Report};
use serde_json::{json, Value};
use sha2::{Digest, Sha256};

const SCHEMA_FILE: &str = "vega-lite-v5.23.0.schema.json";
/// sha256 of `build/vega-lite-schema.json` in the npm package `vega-lite@5.23.0`.
const SCHEMA_SHA256: &str = "1aeeda8aa44dcce60f6b6fb7d8b650487e3e389a8284a2040e590be9a4c7610e";

fn schema_text() -> &'static str {
    static TEXT: OnceLock<String> = OnceLock::new();
    TEXT.get_or_init(|| {
        let path = format!("{}/tests/data/{SCHEMA_FILE}", env!("CARGO_MANIFEST_DIR"));
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
    })
}

/// Vega-Lite's definition names hold `<`, `>`, `|`, `"`, `[`, `]` (`MarkPropDef<(Gradient|string|null)>`),
/// which a URI fragment must percent-encode: the validator checks each `$ref` against the
/// draft-07 meta-schema (`format: uri-reference`). Encoding them in memory points every
/// reference at the same definition (fragments are percent-decoded before lookup).
fn encode_refs(v: &mut Value) {
    match v {
        Value::Object(o) => {
            for (k, x) in o.iter_mut() {
                match x {
                    Value::String(s) if k == "$ref" => {
                        *s = percent_encode_fragment(s);
                    }
                    _ => encode_refs(x),
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(encode_refs),
        _ => {}
    }
}

/// Percent-encodes what RFC 3986 does not allow in a fragment (`pchar / "/" / "?"`).
fn percent_encode_fragment(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if c.is_ascii_alphanumeric() || "-._~!$&'()*+,;=:@/?#".contains(c) {
            out.push(c);
        } else {
            let mut b = [0; 4];
            for byte in c.encode_utf8(&mut b).bytes() {
                out.push_str(&format!("%{byte:02X}"));
            }
        }
    }
    out
}

fn validator() -> &'static jsonschema::Validator {
    static V: OnceLock<jsonschema::Validator> = OnceLock::new();
    V.get_or_init(|| {
        let mut schema: Value = serde_json::from_str(schema_text()).unwrap();
        encode_refs(&mut schema);
        jsonschema::validator_for(&schema).expect("the Vega-Lite schema compiles")
    })
}

/// The rows of a plot's inline data: JSON objects as they are, or the CSV table the wide
/// curve charts carry (`format.type = csv`, every column a number; an empty cell is absent).
fn rows(data: &Value) -> Vec<Value> {
    match &data["values"] {
        Value::Array(a) => a.clone(),
        Value::String(csv) => {
            assert_eq!(data["format"]["type"], "csv");
            let mut lines = csv.lines();
            let header: Vec<&str> = lines.next().unwrap().split(',').collect();
            for h in &header {
                assert_eq!(data["format"]["parse"][h], "number", "column {h}");
            }
            lines
                .map(|l| {
                    let cells: Vec<&str> = l.split(',').collect();
                    assert_eq!(cells.len(), header.len(), "{l}");
                    let mut o = serde_json::Map::new();
                    for (h, c) in header.iter().zip(cells) {
                        if !c.is_empty() {
                            o.insert(h.to_string(), json!(c.parse::<f64>().unwrap()));
                        }
                    }
                    Value::Object(o)
                })
                .collect()
        }
        other => panic!("no inline rows: {other}"),
    }
}

/// The schema's complaints about `spec` (first few, shortened: an `anyOf` miss prints the
/// whole instance).
fn schema_errors(spec: &Value) -> Vec<String> {
    validator()
        .iter_errors(spec)
        .take(4)
        .map(|e| {
            let mut s = format!("at {}: {e}", e.instance_path());
            s.truncate(400);
            s
        })
        .collect()
}

/// Every `data` of the spec is inline (`values`), never fetched (`url`).
fn data_is_inline(v: &Value) -> bool {
    match v {
        Value::Object(o) => {
            o.get("data")
                .is_none_or(|d| d.get("values").is_some() && d.get("url").is_none())
                && o.values().all(data_is_inline)
        }
        Value::Array(a) => a.iter().all(data_is_inline),
        _ => true,
    }
}

/// Every nominal colour channel bound to a field lists its order explicitly (a
/// `scale.domain` or a `sort` array), so no legend falls back to alphabetical order.
fn colours_are_ordered(v: &Value) -> bool {
    match v {
        Value::Object(o) => {
            let this = o.get("color").is_none_or(|c| {
                c.get("field").is_none()
                    || c["type"] != "nominal"
                    || c["scale"]["domain"].is_array()
                    || c["sort"].is_array()
            });
            this && o.values().all(colours_are_ordered)
        }
        Value::Array(a) => a.iter().all(colours_are_ordered),
        _ => true,
    }
}

pub(crate) fn assert_plot_ok(p: &Plot) {
    assert_eq!(p.spec["$schema"], VEGA_LITE_SCHEMA, "{}", p.name);
    assert!(VEGA_LITE_SCHEMA.ends_with("/vega-lite/v5.json"));
    let errors = schema_errors(&p.spec);
    assert!(
        errors.is_empty(),
        "plot `{}` is not valid Vega-Lite v5: {errors:#?}",
        p.name
    );
    assert!(data_is_inline(&p.spec), "plot `{}` fetches data", p.name);
    assert!(
        colours_are_ordered(&p.spec),
        "plot `{}` has an alphabetical legend",
        p.name
    );
    assert_eq!(p.spec["title"], json!(p.title), "{}", p.name);
}

// ------------------------------------------------------------------------------------------
// Inputs, one or more per kind
// ------------------------------------------------------------------------------------------

/// The benches' 4-mount cabin: CoG 1.2 m above the mounts, so surge–pitch and sway–roll couple.
fn coupled_cabin() -> Value {
    let mounts: Vec<Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05, "loss_factor": 0.05})
        })
        .collect();
    json!({"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
           "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0, "ixy": 50.0, "ixz": -120.0},
           "mounts": mounts,
           "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]},
                      {"name": "a.b [corner]", "position_m": [1.5, 1.25, 2.4]}]})
}

/// A box on four mounts in the plane of its CoG: the six DOFs decouple exactly.
fn decoupled_cabin() -> Value {
    let mounts: Vec<Value> = [(1.5, 1.25), (1.5, -1.25), (-1.5, 1.25), (-1.5, -1.25)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [1.0e5, 1.0e5, 4.0e5], "damping_ratio": 0.05})
        })
        .collect();
    json!({"name": "box", "mass_kg": 4000.0, "cog_m": [0.0, 0.0, 0.0], "box_m": [3.0, 2.5, 2.5],
           "mounts": mounts, "points": [{"name": "seat", "position_m": [0.5, 0.3, 0.4]}]})
}

fn vessel() -> Value {
    json!({"name": "test dredger", "vessel_type": "cutter_suction_dredger", "length_overall_m": 100.0,
    "beam_m": 18.0, "depth_m": 5.0, "draught_m": 3.0, "wave_motion_max_hz": 0.3,
    "sources": [
        {"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6, "harmonics": 2,
         "amplitude": {"value": 2.0, "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z"}},
        {"kind": "pump", "name": "dredge pump", "rpm": 216.0, "blades": 3},
        {"kind": "engine", "name": "diesel engine", "rpm_min": 600.0, "rpm_max": 1500.0, "orders": [1.0]}
    ]})
}

fn isolator() -> Value {
    let n = nsm_1hz();
    json!({"mass_kg": 1000.0, "main_stiffness_n_per_m": n.main_stiffness_n_per_m,
           "secondary_stiffness_n_per_m": n.secondary_stiffness_n_per_m,
           "bar_length_m": 0.3, "preload_compression_m": 0.1})
}

/// The NSM cabin of the 6-DOF tests (four NSM mounts at CoG height, 1 Hz heave).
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

/// Four mounts named so that alphabetical order differs from the input's.
fn sizing_cabin() -> Value {
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [2.0e4, 2.0e4, 1.0e5]});
    json!({
        "mass_kg": 4000.0, "cog_m": [0.3, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("fwd-port", 1.2, 1.0), mount("fwd-stbd", 1.2, -1.0), mount("aft-port", -1.2, 1.0), mount("aft-stbd", -1.2, -1.0)]
    })
}

fn report(kind: Kind, input: Value) -> Report {
    run(kind, &input, &NoControl).unwrap_or_else(|e| panic!("{kind:?}: {e:?}"))
}

fn transmissibility(cabin: Value, points: usize) -> Report {
    report(
        Kind::Transmissibility,
        json!({"cabin": cabin, "frequencies_hz": {"start": 0.2, "stop": 50.0, "points": points}}),
    )
}

fn continuation_1dof() -> Report {
    report(
        Kind::NonlinearTransmissibility,
        json!({"isolator": isolator(), "method": "continuation", "base_amplitudes_m": [0.01],
               "frequencies_hz": {"start": 0.5, "stop": 3.0, "points": 12}}),
    )
}

fn time_domain_1dof() -> Report {
    report(
        Kind::NonlinearTransmissibility,
        json!({"isolator": isolator(), "base_amplitudes_m": [0.002, 0.01], "sweep": "both",
               "frequencies_hz": {"start": 0.5, "stop": 3.0, "points": 12}}),
    )
}

fn six_dof() -> Report {
    report(
        Kind::NonlinearTransmissibility,
        json!({"cabin": nsm_cabin(), "base_direction": "surge", "base_amplitudes_m": [0.01],
               "sweep": "up", "frequencies_hz": [0.3, 0.6, 1.5, 4.0]}),
    )
}

/// The 6-DOF NSM cabin in heave at 10 mm by continuation: the heave curve folds twice
/// (as the 1-DOF isolator of one mount does, thesis fig. 4-21).
fn six_dof_folds() -> Report {
    static R: OnceLock<Report> = OnceLock::new();
    R.get_or_init(|| {
        report(
            Kind::NonlinearTransmissibility,
            json!({"cabin": nsm_cabin(), "base_direction": "heave", "method": "continuation",
                   "base_amplitudes_m": [0.01], "frequencies_hz": {"start": 0.3, "stop": 5.0, "points": 8}}),
        )
    })
    .clone()
}

/// The decoupled box with its CoG moved off the mounts' elastic centre by `[x, y]` (still in
/// the mounts' plane, no products of inertia): an x offset couples heave with pitch only, a
/// y offset heave with roll only.
fn offset_cabin(offset_m: [f64; 2]) -> Value {
    let mut c = decoupled_cabin();
    c["cog_m"] = json!([offset_m[0], offset_m[1], 0.0]);
    c
}

fn nsm_cabin_sizing() -> Report {
    report(
        Kind::NsmSizing,
        json!({"cabin": sizing_cabin(), "target_frequency_hz": 1.0, "allowable_static_deflection_m": 0.02,
               "secondary_stiffness_n_per_m": 2.0e6, "stroke_m": 0.05}),
    )
}

/// Every kind's reports (several shapes per kind where the plots differ) and the excitation
/// overview.
fn every_plot() -> Vec<(String, Plot)> {
    let mut reports = vec![
        (
            "modal".to_string(),
            report(Kind::Modal, json!({"cabin": coupled_cabin()})),
        ),
        (
            // The full report (`outputs.compliance`), so the compliance plot is checked too.
            "transmissibility coupled".into(),
            report(
                Kind::Transmissibility,
                json!({"cabin": coupled_cabin(), "frequencies_hz": {"start": 0.2, "stop": 50.0, "points": 60},
                       "outputs": {"compliance": true}}),
            ),
        ),
        (
            "transmissibility decoupled".into(),
            transmissibility(decoupled_cabin(), 40),
        ),
        (
            "transmissibility explicit grid from 0 Hz".into(),
            report(
                Kind::Transmissibility,
                json!({"cabin": coupled_cabin(), "frequencies_hz": [0.0, 0.5, 1.0, 2.0, 5.0]}),
            ),
        ),
        (
            "nsm_sizing isolator".into(),
            report(
                Kind::NsmSizing,
                json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "main_stiffness_n_per_m": 450.0,
                                           "bar_length_m": 0.1, "secondary_stiffness_n_per_m": 2000.0, "stroke_m": 0.03}),
            ),
        ),
        ("nsm_sizing cabin".into(), nsm_cabin_sizing()),
        (
            "nsm_sizing constant preload".into(),
            report(
                Kind::NsmSizing,
                json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "main_stiffness_n_per_m": 450.0,
                       "bar_length_m": 0.1, "variant": "constant_preload", "stroke_m": 0.03}),
            ),
        ),
        (
            "transmissibility CoG off-centre in x".into(),
            transmissibility(offset_cabin([0.3, 0.0]), 40),
        ),
        (
            "nonlinear 6-DOF continuation, folds".into(),
            six_dof_folds(),
        ),
        ("nonlinear 1-DOF continuation".into(), continuation_1dof()),
        ("nonlinear 1-DOF time domain".into(), time_domain_1dof()),
        ("nonlinear 6-DOF".into(), six_dof()),
        (
            "response".into(),
            report(
                Kind::Response,
                json!({"cabin": decoupled_cabin(), "vessel": vessel()}),
            ),
        ),
        (
            "approval_check".into(),
            report(
                Kind::ApprovalCheck,
                json!({"cabin": decoupled_cabin(), "vessel": vessel(), "use": "crew_accommodation",
                                               "rules": {"robustness_samples": 0}}),
            ),
        ),
    ];
    let mut out: Vec<(String, Plot)> = reports
        .drain(..)
        .flat_map(|(what, r)| r.plots.into_iter().map(move |p| (what.clone(), p)))
        .collect();
    let v = analysis::vessel::Vessel::from_json(&vessel(), "").unwrap();
    let sea = analysis::excitation::SpectrumRef {
        id: "s1".into(),
        name: Some("design sea".into()),
        kind: "jonswap".into(),
        spectrum: analysis::spectra::Spectrum::from_json(
            &json!({"kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0, "gamma": 3.3}),
            "",
        )
        .unwrap(),
    };
    out.push((
        "excitation".into(),
        analysis::excitation::excitation(&v, &[sea], 0.3).plot,
    ));
    out
}

// ------------------------------------------------------------------------------------------
// The schema
// ------------------------------------------------------------------------------------------

#[test]
fn the_vendored_schema_is_the_pinned_vega_lite_v5_file() {
    let hex: String = Sha256::digest(schema_text().as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    assert_eq!(hex, SCHEMA_SHA256, "tests/data/{SCHEMA_FILE} was changed");
    let schema: Value = serde_json::from_str(schema_text()).unwrap();
    assert_eq!(schema["$ref"], "#/definitions/TopLevelSpec");
}

/// The check can fail: a valid spec passes, and each of a misspelt mark, an unknown encoding
/// type, a string where a number belongs and an unknown top-level property is rejected.
#[test]
fn the_schema_rejects_a_broken_spec() {
    let good = json!({"$schema": VEGA_LITE_SCHEMA, "data": {"values": [{"x": 1, "y": 2}]},
                      "mark": "line",
                      "encoding": {"x": {"field": "x", "type": "quantitative"},
                                   "y": {"field": "y", "type": "quantitative", "scale": {"type": "log"}}}});
    assert!(
        schema_errors(&good).is_empty(),
        "{:?}",
        schema_errors(&good)
    );
    let mut broken = Vec::new();
    let mut b = good.clone();
    b["mark"] = json!("lien");
    broken.push(b);
    let mut b = good.clone();
    b["encoding"]["x"]["type"] = json!("quantitive");
    broken.push(b);
    let mut b = good.clone();
    b["width"] = json!("wide");
    broken.push(b);
    let mut b = good.clone();
    b["encoding"]["y"]["scale"]["type"] = json!("logarithmic");
    broken.push(b);
    let mut b = good;
    b["datas"] = json!({"values": []});
    broken.push(b);
    for b in &broken {
        assert!(!validator().is_valid(b), "accepted: {b}");
    }
}

#[test]
fn every_plot_of_every_kind_is_valid_vega_lite_v5() {
    let plots = every_plot();
    let mut names: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (what, p) in &plots {
        assert_plot_ok(p);
        names
            .entry(what.clone())
            .or_default()
            .insert(p.name.clone());
    }
    // For a renderer check outside the tests (e.g. compiling each spec with the vega-lite npm
    // package): `DECKVIB_PLOTS_DUMP=/tmp/plots.json cargo test -p deckvib-analysis --test validation plots::`.
    if let Ok(path) = std::env::var("DECKVIB_PLOTS_DUMP") {
        let all: Vec<&Plot> = plots.iter().map(|(_, p)| p).collect();
        std::fs::write(path, serde_json::to_vec(&all).unwrap()).unwrap();
    }
    let has = |what: &str, name: &str| names.get(what).is_some_and(|n| n.contains(name));
    for (what, name) in [
        ("modal", "modal_table"),
        ("modal", "modal_kinetic_energy"),
        ("modal", "modal_frequencies"),
        ("transmissibility coupled", "transmissibility_diagonal"),
        ("transmissibility coupled", "transmissibility_cross"),
        ("transmissibility coupled", "compliance_translational"),
        ("transmissibility coupled", "points_transmissibility"),
        ("nsm_sizing cabin", "nsm_force"),
        ("nsm_sizing cabin", "nsm_stiffness"),
        ("nsm_sizing cabin", "nsm_bar_length"),
        ("nsm_sizing cabin", "nsm_secondary_stiffness"),
        ("nsm_sizing cabin", "nsm_preload"),
        ("nsm_sizing isolator", "nsm_bar_length"),
        ("nsm_sizing constant preload", "nsm_preload"),
        (
            "transmissibility CoG off-centre in x",
            "transmissibility_heave_rotation",
        ),
        (
            "transmissibility coupled",
            "transmissibility_heave_rotation",
        ),
        (
            "nonlinear 6-DOF continuation, folds",
            "nonlinear_transmissibility_cog",
        ),
        ("nonlinear 1-DOF continuation", "nonlinear_transmissibility"),
        ("nonlinear 1-DOF time domain", "nonlinear_relative_stroke"),
        ("nonlinear 6-DOF", "nonlinear_transmissibility_cog"),
        ("nonlinear 6-DOF", "nonlinear_transmissibility_points"),
        ("response", "response_seat"),
        ("approval_check", "campbell"),
        ("approval_check", "excitation_overview_with_modes"),
        ("excitation", "excitation_overview"),
    ] {
        assert!(has(what, name), "{what}: no plot `{name}` in {names:?}");
    }
    println!(
        "VALIDATION P1: {} plots of {} report shapes valid against Vega-Lite 5.23.0",
        plots.len(),
        names.len()
    );
}

// ------------------------------------------------------------------------------------------
// What the plots show
// ------------------------------------------------------------------------------------------

fn spec<'a>(r: &'a Report, name: &str) -> &'a Value {
    &r.plots
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| {
            panic!(
                "no plot `{name}` in {:?}",
                r.plots.iter().map(|p| &p.name).collect::<Vec<_>>()
            )
        })
        .spec
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn min_max(v: impl IntoIterator<Item = f64>) -> [f64; 2] {
    v.into_iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], x| {
            [lo.min(x), hi.max(x)]
        })
}

fn dof_names() -> Vec<String> {
    DOF_NAMES.iter().map(|s| s.to_string()).collect()
}

/// The diagonal Bode plot is the result's H_ii, written once per frequency with only the
/// drawn columns, in DOF order, on the data's own domains; magnitude and phase share the grid.
#[test]
fn the_transmissibility_bode_plot_is_the_result_on_its_own_domain_in_dof_order() {
    let r = transmissibility(coupled_cabin(), 60);
    let res = r.result.to_value();
    let f = numbers(&res["frequencies_hz"]);
    let s = spec(&r, "transmissibility_diagonal");
    let rows = rows(&s["data"]);
    assert_eq!(rows.len(), f.len(), "one row per frequency");
    let allowed: BTreeSet<String> = std::iter::once("f".to_string())
        .chain((0..6).flat_map(|i| [format!("m{i}"), format!("p{i}")]))
        .collect();
    let (mut mags, mut phases) = (Vec::new(), Vec::new());
    for (k, row) in rows.iter().enumerate() {
        let o = row.as_object().unwrap();
        assert!(
            o.keys().all(|key| allowed.contains(key)),
            "undrawn column in {row}"
        );
        assert_eq!(row["f"].as_f64().unwrap(), f[k]);
        for i in 0..6 {
            let m = row[format!("m{i}")].as_f64().unwrap();
            let p = row[format!("p{i}")].as_f64().unwrap();
            assert_eq!(
                m,
                res["transmissibility"]["magnitude"][k][i][i]
                    .as_f64()
                    .unwrap()
            );
            assert_eq!(
                p,
                res["transmissibility"]["phase_deg"][k][i][i]
                    .as_f64()
                    .unwrap()
            );
            mags.push(m);
            phases.push(p);
        }
    }
    let panels = s["vconcat"].as_array().unwrap();
    assert_eq!(panels.len(), 2, "magnitude above phase");
    for panel in panels {
        assert_eq!(
            strings(&panel["encoding"]["color"]["scale"]["domain"]),
            dof_names()
        );
        assert_eq!(
            numbers(&panel["encoding"]["x"]["scale"]["domain"]),
            [f[0], f[f.len() - 1]]
        );
        assert_eq!(panel["encoding"]["x"]["scale"]["type"], "log");
    }
    assert_eq!(panels[0]["encoding"]["y"]["scale"]["type"], "log");
    assert_eq!(
        numbers(&panels[0]["encoding"]["y"]["scale"]["domain"]),
        min_max(mags)
    );
    assert_eq!(
        numbers(&panels[1]["encoding"]["y"]["scale"]["domain"]),
        min_max(phases)
    );
    assert_eq!(panels[1]["encoding"]["y"]["scale"]["type"], "linear");
    println!(
        "VALIDATION P2: diagonal Bode plot = result H_ii at {} frequencies, legend in DOF order",
        f.len()
    );
}

/// The cross terms of the rocking couplings are drawn where the cabin couples them and left
/// out where it is decoupled; the named points keep the input's order, and a point name that
/// would be a field path (`a.b [corner]`) stays a label, never a field name.
#[test]
fn cross_terms_where_the_cabin_couples_and_points_in_the_input_order() {
    let coupled = transmissibility(coupled_cabin(), 60);
    let cross = spec(&coupled, "transmissibility_cross");
    assert_eq!(
        strings(&cross["vconcat"][0]["encoding"]["color"]["scale"]["domain"]),
        [
            "surge ← base pitch",
            "pitch ← base surge",
            "sway ← base roll",
            "roll ← base sway"
        ]
    );
    let res = coupled.result.to_value();
    let row = &rows(&cross["data"])[10];
    assert_eq!(row["m0"], res["transmissibility"]["magnitude"][10][0][4]);
    assert_eq!(row["p3"], res["transmissibility"]["phase_deg"][10][3][1]);
    let points = spec(&coupled, "points_transmissibility");
    let labels = strings(&points["vconcat"][0]["encoding"]["color"]["scale"]["domain"]);
    assert_eq!(labels[0], "chair x / base surge");
    assert_eq!(labels[5], "a.b [corner] z / base heave");
    let folded = strings(&points["vconcat"][0]["transform"][0]["fold"]);
    assert_eq!(folded, ["m0", "m1", "m2", "m3", "m4", "m5"]);
    assert_eq!(
        rows(&points["data"])[3]["m5"],
        res["points"][1]["magnitude"][3][2][2]
    );

    let decoupled = transmissibility(decoupled_cabin(), 40);
    assert!(decoupled
        .plots
        .iter()
        .all(|p| p.name != "transmissibility_cross"));
}

/// Thesis fig. 4-21 by continuation: period-1 points on lines split by stability (one branch
/// value per segment, the curve's own order, the boundary point shared so the branch stays
/// continuous), never a point of another outcome on a line; the folds marked at |z|/A of the
/// result's folds; the axes on the data's domain.
#[test]
fn nonlinear_branches_are_drawn_apart_and_the_folds_marked() {
    let r = continuation_1dof();
    let res = r.result.to_value();
    let s = spec(&r, "nonlinear_transmissibility");
    let layers = s["layer"].as_array().unwrap();
    assert_eq!(layers[0]["mark"]["type"], "line");
    assert_eq!(layers[0]["encoding"]["detail"]["field"], "segment");
    assert_eq!(layers[0]["encoding"]["order"]["field"], "order");
    let rows = layers[0]["data"]["values"].as_array().unwrap();
    let mut by_segment: BTreeMap<u64, Vec<&Value>> = BTreeMap::new();
    for row in rows {
        by_segment
            .entry(row["segment"].as_u64().unwrap())
            .or_default()
            .push(row);
    }
    let mut branches = BTreeSet::new();
    for seg in by_segment.values() {
        let b = &seg[0]["branch"];
        assert!(
            seg.iter()
                .all(|r| &r["branch"] == b && r["series"] == seg[0]["series"]),
            "{seg:?}"
        );
        branches.insert(b.as_str().unwrap().to_string());
        let order: Vec<u64> = seg.iter().map(|r| r["order"].as_u64().unwrap()).collect();
        assert!(order.windows(2).all(|w| w[0] < w[1]), "{order:?}");
    }
    assert!(
        branches.contains("stable") && branches.contains("unstable"),
        "{branches:?}"
    );
    // Every line point is a converged point of the result, at its index, on its own branch —
    // except the first point of a segment after a stability change, which is the last point
    // of the segment before (shared, so the curve stays continuous).
    let pts = res["curves"][0]["points"].as_array().unwrap();
    let mut shared = 0;
    for row in rows.iter().filter(|r| r["series"] != "linear k(0)") {
        let p = &pts[row["order"].as_u64().unwrap() as usize];
        assert_eq!(p["outcome"], "converged");
        assert_eq!(row["transmissibility"], p["transmissibility"]);
        if row["branch"]
            != if p["stable"] == false {
                "unstable"
            } else {
                "stable"
            }
        {
            let seg = &by_segment[&row["segment"].as_u64().unwrap()];
            assert_eq!(seg[0], row, "only a segment's first point is shared");
            shared += 1;
        }
    }
    // The boundary of each stability change is in both segments.
    let curve_rows: Vec<&Value> = rows
        .iter()
        .filter(|r| r["series"] != "linear k(0)")
        .collect();
    let changes = pts
        .windows(2)
        .filter(|w| {
            w[0]["outcome"] == "converged"
                && w[1]["outcome"] == "converged"
                && w[0]["stable"] != w[1]["stable"]
        })
        .count();
    assert!(changes >= 2, "a fold pair changes stability twice");
    assert_eq!(
        curve_rows.len(),
        pts.iter().filter(|p| p["outcome"] == "converged").count() + changes
    );
    assert_eq!(shared, changes);
    // Folds.
    let folds = layers
        .iter()
        .find(|l| l["mark"]["shape"] == "diamond")
        .expect("a fold layer");
    let marked = folds["data"]["values"].as_array().unwrap();
    let reported = res["folds"].as_array().unwrap();
    assert_eq!(marked.len(), reported.len());
    for (m, f) in marked.iter().zip(reported) {
        assert_eq!(m["frequency_hz"], f["frequency_hz"]);
        let t =
            f["response_amplitude_m"].as_f64().unwrap() / f["base_amplitude_m"].as_f64().unwrap();
        assert_eq!(m["transmissibility"].as_f64().unwrap(), t);
    }
    // Domains: the data drawn, in every layer alike.
    let all: Vec<&Value> = layers
        .iter()
        .flat_map(|l| l["data"]["values"].as_array().unwrap())
        .collect();
    let fx = min_max(all.iter().filter_map(|r| r["frequency_hz"].as_f64()));
    let ty = min_max(all.iter().filter_map(|r| r["transmissibility"].as_f64()));
    for l in layers.iter().filter(|l| l["encoding"]["y"].is_object()) {
        assert_eq!(numbers(&l["encoding"]["x"]["scale"]["domain"]), fx);
        assert_eq!(numbers(&l["encoding"]["y"]["scale"]["domain"]), ty);
    }
    println!(
        "VALIDATION P4: {} line segments ({branches:?}), {} folds marked, {} stability changes shared",
        by_segment.len(),
        marked.len(),
        changes
    );
}

/// Time domain, both sweeps at two amplitudes: one colour per (amplitude, sweep) in the
/// result's curve order, then the linear reference; up and down never share a line.
#[test]
fn up_and_down_sweeps_are_separate_series_in_the_result_order() {
    let r = time_domain_1dof();
    let res = r.result.to_value();
    let s = spec(&r, "nonlinear_transmissibility");
    let mut expected: Vec<String> = res["curves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            format!(
                "{} mm {}",
                (c["base_amplitude_m"].as_f64().unwrap() * 1e6).round() / 1e3,
                c["sweep"].as_str().unwrap()
            )
        })
        .collect();
    assert_eq!(expected.len(), 4);
    expected.push("linear k(0)".into());
    assert_eq!(
        strings(&s["layer"][0]["encoding"]["color"]["scale"]["domain"]),
        expected
    );
    let rows = s["layer"][0]["data"]["values"].as_array().unwrap();
    let mut series_of_segment: BTreeMap<u64, &Value> = BTreeMap::new();
    for row in rows {
        let seg = row["segment"].as_u64().unwrap();
        assert_eq!(
            *series_of_segment.entry(seg).or_insert(&row["series"]),
            &row["series"]
        );
    }
}

/// 6 DOF: panels in DOF order, period-1 points on lines, every other point in its own layer.
#[test]
fn six_dof_panels_in_dof_order_with_other_motion_apart() {
    let r = six_dof();
    let s = spec(&r, "nonlinear_transmissibility_cog");
    assert_eq!(strings(&s["facet"]["sort"]), ["surge", "sway", "heave"]);
    let layers = s["spec"]["layer"].as_array().unwrap();
    assert_eq!(
        layers[0]["transform"][0]["filter"],
        "datum.period1 === true"
    );
    assert_eq!(layers[0]["mark"]["type"], "line");
    assert_eq!(
        layers[1]["transform"][0]["filter"],
        "datum.period1 === false"
    );
    assert_eq!(layers[1]["mark"]["type"], "point");
    let rows = s["data"]["values"].as_array().unwrap();
    assert!(!rows.is_empty());
    for row in rows {
        if row["period1"] == true {
            assert!(
                row["segment"].is_u64() && row.get("outcome").is_none(),
                "{row}"
            );
        } else if row["fold"] == true || row["jump"] == true {
            assert!(row.get("period1").is_none(), "{row}");
        } else {
            assert!(
                row["outcome"].is_string() && row.get("segment").is_none(),
                "{row}"
            );
        }
    }
    let p = spec(&r, "nonlinear_transmissibility_points");
    assert_eq!(strings(&p["facet"]["sort"]), ["chair"]);
}

/// NSM F(z), k(z): one colour per mount in the cabin's order (not alphabetical), total and
/// mechanism part, axes on the data's domain (the force curve is not squashed against zero).
#[test]
fn nsm_curves_per_mount_in_the_input_order_on_the_data_domain() {
    let r = nsm_cabin_sizing();
    let res = r.result.to_value();
    for name in ["nsm_force", "nsm_stiffness"] {
        let s = spec(&r, name);
        let line = &s["layer"][1];
        assert_eq!(
            strings(&line["encoding"]["color"]["scale"]["domain"]),
            ["fwd-port", "fwd-stbd", "aft-port", "aft-stbd"]
        );
        assert_eq!(
            strings(&line["encoding"]["strokeDash"]["scale"]["domain"]),
            ["total", "NSM"]
        );
        let rows = line["data"]["values"].as_array().unwrap();
        let y = min_max(rows.iter().map(|r| r["value"].as_f64().unwrap()));
        assert_eq!(numbers(&line["encoding"]["y"]["scale"]["domain"]), y);
        let x = min_max(rows.iter().map(|r| r["deflection_mm"].as_f64().unwrap()));
        assert_eq!(numbers(&line["encoding"]["x"]["scale"]["domain"]), x);
        assert_eq!(line["encoding"]["y"]["scale"]["zero"], false);
    }
    // The drawn total force is the result's F(z) of the first mount.
    let first = &res["mounts"][0]["sizing"]["curve"][0];
    let rows = spec(&r, "nsm_force")["layer"][1]["data"]["values"]
        .as_array()
        .unwrap();
    assert_eq!(rows[0]["value"], first["force_n"]);
    assert_eq!(rows[1]["value"], first["nsm_force_n"]);
}

/// The mode table lists every mode's numbers; the kinetic-energy charts are one per mode, in
/// mode order, bars in DOF order.
#[test]
fn the_mode_table_and_a_kinetic_energy_chart_per_mode() {
    let r = report(Kind::Modal, json!({"cabin": coupled_cabin()}));
    let KindResult::Modal(m) = &r.result else {
        panic!()
    };
    let t = spec(&r, "modal_table");
    let cells = t["data"]["values"].as_array().unwrap();
    assert_eq!(cells.len(), 36);
    for md in &m.modes {
        let cell = |col: &str| {
            cells
                .iter()
                .find(|c| c["row"] == md.index && c["column"] == col)
                .unwrap()["text"]
                .as_str()
                .unwrap()
                .to_string()
        };
        assert_eq!(cell("frequency [Hz]"), format!("{:.3}", md.frequency_hz));
        assert_eq!(cell("dominant DOF"), md.dominant_dof);
    }
    let ke = spec(&r, "modal_kinetic_energy");
    let order = strings(&ke["facet"]["sort"]);
    assert_eq!(order.len(), 6);
    assert!(
        order[0].starts_with("1 ·") && order[5].starts_with("6 ·"),
        "{order:?}"
    );
    assert_eq!(strings(&ke["spec"]["encoding"]["x"]["sort"]), dof_names());
    let rows = ke["data"]["values"].as_array().unwrap();
    assert_eq!(
        rows[2]["kinetic_energy_percent"].as_f64().unwrap(),
        m.modes[0].kinetic_energy_percent[2]
    );
}

/// Response against deck: deck and cabin of each axis side by side in the legend, axes on the
/// data's domain.
#[test]
fn response_against_deck_legend_in_axis_order_and_domain_from_data() {
    let r = report(
        Kind::Response,
        json!({"cabin": decoupled_cabin(), "vessel": vessel()}),
    );
    let s = spec(&r, "response_seat");
    let top = &s["vconcat"][0];
    let labels = strings(&top["encoding"]["color"]["scale"]["domain"]);
    // Pairs (deck a, cabin a) for the axes with a deck level, in axis order x, y, z.
    assert!(
        !labels.is_empty() && labels.len().is_multiple_of(2),
        "{labels:?}"
    );
    let axes: Vec<&str> = labels
        .chunks(2)
        .map(|c| {
            let a = c[0].strip_prefix("deck ").unwrap();
            assert_eq!(c[1], format!("cabin {a}"));
            a
        })
        .collect();
    assert!(axes.windows(2).all(|w| w[0] < w[1]), "{axes:?}");
    let rows = top["data"]["values"].as_array().unwrap();
    assert!(!rows.is_empty());
    assert_eq!(
        numbers(&top["encoding"]["y"]["scale"]["domain"]),
        min_max(rows.iter().map(|r| r["v"].as_f64().unwrap()))
    );
}

/// Heave ↔ rotation cross terms: none for a cabin whose CoG sits on the mounts' elastic
/// centre; an x offset gives heave ↔ pitch and not heave ↔ roll, a y offset the reverse; the
/// curves are the result's H_ij, drawn only above the stated coupling ratio.
#[test]
fn heave_rotation_cross_terms_only_where_an_off_centre_cog_couples_them() {
    use analysis::kinds::transmissibility::{
        coupling_ratio, heave_rotation_terms, HEAVE_ROTATION_COUPLING_MIN,
    };
    let ratios = |r: &Report| {
        let KindResult::Transmissibility(t) = &r.result else {
            panic!()
        };
        (
            coupling_ratio(&t.transmissibility, (2, 4)),
            coupling_ratio(&t.transmissibility, (2, 3)),
            heave_rotation_terms(t),
        )
    };
    let symmetric = transmissibility(decoupled_cabin(), 40);
    let (pitch, roll, terms) = ratios(&symmetric);
    assert!(pitch < 1e-12 && roll < 1e-12, "{pitch:e} {roll:e}");
    assert!(terms.is_empty());
    assert!(symmetric
        .plots
        .iter()
        .all(|p| p.name != "transmissibility_heave_rotation"));

    let x = transmissibility(offset_cabin([0.3, 0.0]), 40);
    let (pitch, roll, terms) = ratios(&x);
    let (x_pitch, x_roll) = (pitch, roll);
    // 0.3 m over a 1.5 m half-spread: the static ratio e/a is 0.2; exact zero for roll.
    assert!(pitch > 0.05, "{pitch}");
    assert!(roll < 1e-12, "{roll:e}");
    assert_eq!(terms, [(2, 4), (4, 2)]);
    let s = spec(&x, "transmissibility_heave_rotation");
    for panel in s["vconcat"].as_array().unwrap() {
        assert_eq!(
            strings(&panel["encoding"]["color"]["scale"]["domain"]),
            ["heave ← base pitch", "pitch ← base heave"]
        );
    }
    let res = x.result.to_value();
    let f = numbers(&res["frequencies_hz"]);
    let rows = rows(&s["data"]);
    assert_eq!(rows.len(), f.len());
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row["m0"], res["transmissibility"]["magnitude"][k][2][4]);
        assert_eq!(row["m1"], res["transmissibility"]["magnitude"][k][4][2]);
        assert_eq!(row["p1"], res["transmissibility"]["phase_deg"][k][4][2]);
    }

    let y = transmissibility(offset_cabin([0.0, 0.25]), 40);
    let (pitch, roll, terms) = ratios(&y);
    assert!(roll > 0.05 && pitch < 1e-12, "{pitch:e} {roll:e}");
    assert_eq!(terms, [(2, 3), (3, 2)]);
    println!(
        "VALIDATION P9: heave-rotation coupling ratio: symmetric < 1e-12; x offset 0.3 m: heave-pitch {x_pitch:.3}, heave-roll {x_roll:e}; y offset 0.25 m: heave-roll {roll:.3}, heave-pitch {pitch:e}; drawn above {HEAVE_ROTATION_COUPLING_MIN:e}"
    );
}

/// 6 DOF by continuation: the folds of the heave curve are marked (◆) in the heave panel at
/// |q|/A of the result's folds, on the panels' data domain, as the 1-DOF plot marks them.
#[test]
fn six_dof_folds_are_marked_in_the_panel_of_the_excited_dof() {
    let r = six_dof_folds();
    let KindResult::NonlinearTransmissibility(
        analysis::kinds::nonlinear::NonlinearTransmissibilityResult::Cabin(c),
    ) = &r.result
    else {
        panic!()
    };
    assert!(c.folds.len() >= 2, "{:?}", c.folds);
    let s = spec(&r, "nonlinear_transmissibility_cog");
    let layers = s["spec"]["layer"].as_array().unwrap();
    let fold_layer = layers
        .iter()
        .find(|l| l["mark"]["shape"] == "diamond")
        .expect("a fold layer");
    assert_eq!(fold_layer["transform"][0]["filter"], "datum.fold === true");
    let rows = s["data"]["values"].as_array().unwrap();
    let marked: Vec<&Value> = rows.iter().filter(|r| r["fold"] == true).collect();
    assert_eq!(marked.len(), c.folds.len());
    for (m, f) in marked.iter().zip(&c.folds) {
        assert_eq!(m["panel"], "heave");
        assert_eq!(m["kind"], "fold");
        assert_eq!(m["frequency_hz"].as_f64().unwrap(), f.frequency_hz);
        assert_eq!(
            m["transmissibility"].as_f64().unwrap(),
            f.response_amplitude_m / f.base_amplitude_m
        );
    }
    // One domain for every layer, the marks included.
    let y = numbers(&layers[0]["encoding"]["y"]["scale"]["domain"]);
    assert_eq!(
        y,
        min_max(rows.iter().filter_map(|r| r["transmissibility"].as_f64()))
    );
    println!(
        "VALIDATION P10: 6-DOF heave 10 mm: {} folds marked in the heave panel",
        marked.len()
    );
}

/// Thesis Figs. 4-10 to 4-12 around the sized design: the design's curve in every family is
/// the main F(z), k(z); other bar lengths keep k(0) (the preload follows L) and their linear
/// range grows with L (in proportion: k depends on z/L only); a stiffer k2 at the same
/// preload is more nonlinear; a larger preload lowers k(0) (k(0) = k1 − 2P/L, §4.1.2).
#[test]
fn nsm_design_families_of_thesis_figs_4_10_to_4_12() {
    use analysis::kinds::nsm_sizing::{design_families, NsmSizingResult};
    let r = report(
        Kind::NsmSizing,
        json!({"mass_kg": 5.0, "target_frequency_hz": 1.0, "main_stiffness_n_per_m": 450.0,
               "bar_length_m": 0.1, "secondary_stiffness_n_per_m": 2000.0, "stroke_m": 0.03}),
    );
    let KindResult::NsmSizing(NsmSizingResult::Isolator(s)) = &r.result else {
        panic!()
    };
    let fams = design_families(s);
    let names: Vec<&str> = fams.iter().map(|f| f.name).collect();
    assert_eq!(
        names,
        ["nsm_bar_length", "nsm_secondary_stiffness", "nsm_preload"]
    );
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    for f in &fams {
        assert!(f.variants.len() >= 3, "{}: {:?}", f.name, f.variants.len());
        let design: Vec<_> = f.variants.iter().filter(|v| v.is_design).collect();
        assert_eq!(design.len(), 1, "{}", f.name);
        assert_eq!(design[0].evaluation.curve, s.curve, "{}", f.name);
        // The plot: legend in the family's order, the design's rows the main curve, the axes on
        // the data's domain.
        let p = spec(&r, f.name);
        let labels: Vec<String> = f.variants.iter().map(|v| v.label.clone()).collect();
        let rows = p["data"]["values"].as_array().unwrap();
        for (panel, field) in p["vconcat"]
            .as_array()
            .unwrap()
            .iter()
            .zip(["force_n", "stiffness_n_per_m"])
        {
            assert_eq!(
                strings(&panel["encoding"]["color"]["scale"]["domain"]),
                labels
            );
            assert_eq!(panel["encoding"]["y"]["field"], field);
            assert_eq!(
                numbers(&panel["encoding"]["y"]["scale"]["domain"]),
                min_max(rows.iter().map(|r| r[field].as_f64().unwrap()))
            );
            assert_eq!(
                numbers(&panel["encoding"]["x"]["scale"]["domain"]),
                min_max(rows.iter().map(|r| r["deflection_mm"].as_f64().unwrap()))
            );
        }
        let drawn: Vec<f64> = rows
            .iter()
            .filter(|row| row["series"] == json!(design[0].label))
            .map(|row| row["stiffness_n_per_m"].as_f64().unwrap())
            .collect();
        let main: Vec<f64> = s.curve.iter().map(|c| c.stiffness_n_per_m).collect();
        assert_eq!(drawn, main, "{}", f.name);
    }
    let k0 = s.stiffness_at_zero_n_per_m;
    // Fig. 4-10.
    let bar = &fams[0].variants;
    for w in bar.windows(2) {
        let (a, b) = (&w[0].evaluation, &w[1].evaluation);
        assert!(a.bar_length_m < b.bar_length_m);
        assert!(a.linear_range_m < b.linear_range_m);
        assert!(
            (a.linear_range_m / a.bar_length_m - b.linear_range_m / b.bar_length_m).abs() < 1e-9
        );
        assert!(a.preload_n < b.preload_n, "longer bars, more preload");
    }
    for v in bar {
        assert!(
            close(v.evaluation.stiffness_at_zero_n_per_m, k0),
            "{}",
            v.label
        );
    }
    // Fig. 4-11.
    let k2 = &fams[1].variants;
    let nonlinearity = |e: &analysis::nsm::sizing::NsmSizing| {
        e.curve.last().unwrap().stiffness_n_per_m - e.stiffness_at_zero_n_per_m
    };
    for w in k2.windows(2) {
        let (a, b) = (&w[0].evaluation, &w[1].evaluation);
        assert!(a.secondary_stiffness_n_per_m < b.secondary_stiffness_n_per_m);
        assert!(
            nonlinearity(a) < nonlinearity(b),
            "{} {}",
            w[0].label,
            w[1].label
        );
        assert!(close(a.preload_n, s.preload_n) && close(b.preload_n, s.preload_n));
        assert_eq!(
            a.curve.last().unwrap().deflection_m,
            s.curve.last().unwrap().deflection_m
        );
    }
    for v in k2 {
        assert!(close(v.evaluation.stiffness_at_zero_n_per_m, k0));
    }
    // Fig. 4-12.
    let pre = &fams[2].variants;
    for w in pre.windows(2) {
        let (a, b) = (&w[0].evaluation, &w[1].evaluation);
        assert!(a.preload_n < b.preload_n);
        assert!(a.stiffness_at_zero_n_per_m > b.stiffness_at_zero_n_per_m);
        assert_eq!(a.bar_length_m, s.bar_length_m);
        assert!(
            close(
                a.stiffness_at_zero_n_per_m,
                s.main_stiffness_n_per_m - 2.0 * a.preload_n / s.bar_length_m
            ),
            "eq. 72"
        );
    }
    println!(
        "VALIDATION P11: NSM families: L {:?} mm → linear range {:?} mm at k(0) = {k0:.4} N/m; k2 {:?} → k(z_max) − k(0) {:?}; P {:?} N → k(0) {:?}",
        bar.iter().map(|v| v.evaluation.bar_length_m * 1e3).collect::<Vec<_>>(),
        bar.iter().map(|v| (v.evaluation.linear_range_m * 1e4).round() / 10.0).collect::<Vec<_>>(),
        k2.iter().map(|v| v.evaluation.secondary_stiffness_n_per_m.unwrap()).collect::<Vec<_>>(),
        k2.iter().map(|v| (nonlinearity(&v.evaluation) * 10.0).round() / 10.0).collect::<Vec<_>>(),
        pre.iter().map(|v| (v.evaluation.preload_n * 100.0).round() / 100.0).collect::<Vec<_>>(),
        pre.iter().map(|v| (v.evaluation.stiffness_at_zero_n_per_m * 10.0).round() / 10.0).collect::<Vec<_>>(),
    );
}

/// The queue stores `run_json`'s text, which writes the report in two halves (the `result` on
/// a second thread): it must be the derived serialisation of `run`'s report byte for byte, for
/// every kind, with a rayon pool of one thread (the halves one after the other) and of two.
#[test]
fn the_report_writer_writes_exactly_the_derived_json_for_every_kind() {
    let cases: Vec<(Kind, Value)> = vec![
        (Kind::Modal, json!({"cabin": coupled_cabin()})),
        (
            Kind::Transmissibility,
            json!({"cabin": coupled_cabin(), "frequencies_hz": {"start": 0.2, "stop": 50.0, "points": 60}}),
        ),
        // From 0 Hz, and an undamped cabin: rows the solver leaves null, and warnings.
        (
            Kind::Transmissibility,
            json!({"cabin": sizing_cabin(), "frequencies_hz": [0.0, 0.5, 1.0, 2.0, 5.0]}),
        ),
        (
            Kind::NsmSizing,
            json!({"cabin": sizing_cabin(), "target_frequency_hz": 1.0, "allowable_static_deflection_m": 0.02,
                   "secondary_stiffness_n_per_m": 2.0e6, "stroke_m": 0.05}),
        ),
        (
            Kind::NonlinearTransmissibility,
            json!({"isolator": isolator(), "method": "continuation", "base_amplitudes_m": [0.01],
                   "frequencies_hz": {"start": 0.5, "stop": 3.0, "points": 12}}),
        ),
        (
            Kind::NonlinearTransmissibility,
            json!({"cabin": nsm_cabin(), "base_direction": "surge", "base_amplitudes_m": [0.01],
                   "sweep": "up", "frequencies_hz": [0.3, 0.6, 1.5, 4.0]}),
        ),
        (
            Kind::Response,
            json!({"cabin": decoupled_cabin(), "vessel": vessel()}),
        ),
        (
            Kind::ApprovalCheck,
            json!({"cabin": decoupled_cabin(), "vessel": vessel(), "use": "crew_accommodation",
                   "rules": {"robustness_samples": 0}}),
        ),
    ];
    let kinds: BTreeSet<&str> = cases.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        kinds.len(),
        Kind::ALL.len(),
        "every kind has a case: {kinds:?}"
    );
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for (kind, input) in &cases {
            let derived = serde_json::to_string(&report(*kind, input.clone())).unwrap();
            let written = pool
                .install(|| analysis::run_json(*kind, input, &NoControl))
                .unwrap_or_else(|e| panic!("{kind:?}: {e:?}"));
            assert!(
                written.json == derived,
                "{kind:?} on {threads} thread(s): {} bytes written, {} derived; first difference at byte {:?}",
                written.json.len(),
                derived.len(),
                written
                    .json
                    .bytes()
                    .zip(derived.bytes())
                    .position(|(a, b)| a != b)
            );
            let hash = serde_json::from_str::<Value>(&derived).unwrap()["input_hash"].clone();
            assert_eq!(Value::String(written.input_hash), hash);
        }
    }
}
