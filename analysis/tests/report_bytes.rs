//! The report's serialisation is byte for byte the plain serde_json one: the big arrays of a
//! transmissibility result are written by hand (`analysis::json_numbers`) for speed, and the
//! API contract and engineers' stored files must not see a single byte change.
//!
//! The reference is the derived serialisation of a mirror of the report written here (plain
//! `#[derive(Serialize)]` structs with the same fields in the same order), so the library
//! path is checked against serde_json itself, not against a second copy of its own writer.

use analysis::frf::{DiagonalPeak, MatrixSeries, PointSeries};
use analysis::{run, Kind, KindResult, NoControl, Plot, Report};
use serde::Serialize;
use serde_json::{json, Value};

#[derive(Serialize)]
struct RefMatrixSeries<'a> {
    magnitude: &'a Vec<Option<[[f64; 6]; 6]>>,
    phase_deg: &'a Vec<Option<[[f64; 6]; 6]>>,
}

#[derive(Serialize)]
struct RefPointSeries<'a> {
    name: &'a String,
    position_m: &'a [f64; 3],
    magnitude: &'a Vec<Option<[[f64; 6]; 3]>>,
    phase_deg: &'a Vec<Option<[[f64; 6]; 3]>>,
}

#[derive(Serialize)]
struct RefTransmissibility<'a> {
    frequencies_hz: &'a Vec<f64>,
    transmissibility: RefMatrixSeries<'a>,
    compliance: RefMatrixSeries<'a>,
    points: Vec<RefPointSeries<'a>>,
    peaks: &'a Vec<DiagonalPeak>,
    singular_frequencies_hz: &'a Vec<f64>,
}

#[derive(Serialize)]
struct RefReport<'a> {
    kind: Kind,
    input_hash: &'a String,
    summary: &'a String,
    result: RefTransmissibility<'a>,
    plots: &'a Vec<Plot>,
    warnings: &'a Vec<String>,
}

fn reference(r: &Report) -> RefReport<'_> {
    let KindResult::Transmissibility(t) = &r.result else {
        panic!("a transmissibility report")
    };
    fn series(m: &MatrixSeries) -> RefMatrixSeries<'_> {
        RefMatrixSeries {
            magnitude: &m.magnitude,
            phase_deg: &m.phase_deg,
        }
    }
    RefReport {
        kind: r.kind,
        input_hash: &r.input_hash,
        summary: &r.summary,
        result: RefTransmissibility {
            frequencies_hz: &t.frequencies_hz,
            transmissibility: series(&t.transmissibility),
            compliance: series(&t.compliance),
            points: t
                .points
                .iter()
                .map(|p: &PointSeries| RefPointSeries {
                    name: &p.name,
                    position_m: &p.position_m,
                    magnitude: &p.magnitude,
                    phase_deg: &p.phase_deg,
                })
                .collect(),
            peaks: &t.peaks,
            singular_frequencies_hz: &t.singular_frequencies_hz,
        },
        plots: &r.plots,
        warnings: &r.warnings,
    }
}

/// A damped, coupled cabin with two named points on a small grid.
fn report() -> Report {
    let mounts: Vec<Value> = [(1.2, 1.0), (1.2, -1.0), (-1.2, 1.0), (-1.2, -1.0)]
        .iter()
        .enumerate()
        .map(|(i, (x, y))| {
            json!({"name": format!("m{i}"), "position_m": [x, y, 0.0],
                   "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05, "loss_factor": 0.05})
        })
        .collect();
    let input = json!({"cabin": {"mass_kg": 4000.0, "cog_m": [0.1, 0.0, 1.2],
                     "inertia_kg_m2": {"ixx": 4000.0, "iyy": 4900.0, "izz": 5100.0, "ixy": 50.0, "ixz": -120.0},
                     "mounts": mounts,
                     "points": [{"name": "chair \"A\"", "position_m": [0.5, 0.0, 1.0]},
                                {"name": "corner", "position_m": [1.5, 1.25, 2.4]}]},
           "frequencies_hz": {"start": 0.1, "stop": 100.0, "points": 40}});
    run(Kind::Transmissibility, &input, &NoControl).unwrap()
}

/// The awkward numbers: singular rows (`null`), negative zero, the smallest subnormal, the
/// largest finite, values whose shortest form switches to exponent notation, integers, and
/// non-finite values (which serde_json writes as `null`; analysis never produces them, but
/// the writer must agree with serde_json on every `f64`).
fn awkward(r: &mut Report) {
    let KindResult::Transmissibility(t) = &mut r.result else {
        panic!()
    };
    let specials = [
        -0.0,
        0.0,
        5e-324,
        -2.2250738585072014e-308,
        f64::MAX,
        f64::MIN,
        1e-7,
        1e21,
        123456789012345680.0,
        0.1 + 0.2,
        1.0,
        -1.5,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e16,
        9007199254740993.0,
    ];
    let mut n = 0;
    let mut next = || {
        n += 1;
        specials[n % specials.len()]
    };
    for k in [0, 3, 17] {
        t.transmissibility.magnitude[k] = None;
        t.transmissibility.phase_deg[k] = None;
        t.compliance.magnitude[k] = None;
        t.compliance.phase_deg[k] = None;
        for p in &mut t.points {
            p.magnitude[k] = None;
            p.phase_deg[k] = None;
        }
    }
    for k in [1, 5, 39] {
        for i in 0..6 {
            for j in 0..6 {
                for m in [
                    &mut t.transmissibility.magnitude[k],
                    &mut t.transmissibility.phase_deg[k],
                    &mut t.compliance.magnitude[k],
                    &mut t.compliance.phase_deg[k],
                ]
                .into_iter()
                .flatten()
                {
                    m[i][j] = next();
                }
            }
        }
        for p in &mut t.points {
            for m in [&mut p.magnitude[k], &mut p.phase_deg[k]]
                .into_iter()
                .flatten()
            {
                for row in m.iter_mut() {
                    for x in row.iter_mut() {
                        *x = next();
                    }
                }
            }
        }
    }
    t.singular_frequencies_hz = vec![t.frequencies_hz[0], t.frequencies_hz[3]];
}

#[test]
fn the_report_serialises_to_the_bytes_of_the_derived_serialisation() {
    let mut r = report();
    let plain = serde_json::to_vec(&r).unwrap();
    assert_eq!(plain, serde_json::to_vec(&reference(&r)).unwrap());
    awkward(&mut r);
    let fast = serde_json::to_vec(&r).unwrap();
    let slow = serde_json::to_vec(&reference(&r)).unwrap();
    assert_eq!(
        String::from_utf8(fast.clone()).unwrap(),
        String::from_utf8(slow).unwrap()
    );
    let text = String::from_utf8(fast).unwrap();
    for s in [
        "-0.0",
        "5e-324",
        "1.7976931348623157e+308",
        "null,",
        "1e+16",
    ] {
        assert!(text.contains(s), "{s} is in the text");
    }
    // The other writers the service uses: `to_string` (the worker) and `to_writer`.
    assert_eq!(serde_json::to_string(&r).unwrap(), text);
    let mut w = Vec::new();
    serde_json::to_writer(&mut w, &r).unwrap();
    assert_eq!(w, text.as_bytes());
    // The result alone (`KindResult`, untagged) too.
    assert_eq!(
        serde_json::to_string(&r.result).unwrap(),
        serde_json::to_string(&reference(&r).result).unwrap()
    );
}

/// `to_value` (the CLI's `analyze`, `KindResult::to_value`) reads the raw text back into the
/// same `Value` the derived code builds, exactly: same numbers, `-0.0` kept, `null`s where
/// they were, and so the same text and pretty text from it.
#[test]
fn to_value_gives_the_value_of_the_derived_serialisation() {
    let mut r = report();
    awkward(&mut r);
    let fast = serde_json::to_value(&r).unwrap();
    let slow = serde_json::to_value(reference(&r)).unwrap();
    assert_eq!(fast, slow);
    assert_eq!(fast.to_string(), slow.to_string());
    assert_eq!(
        serde_json::to_string_pretty(&fast).unwrap(),
        serde_json::to_string_pretty(&slow).unwrap()
    );
    // The 17th special written (`specials[0]`) is H's magnitude (0, 4) at row 1.
    let z = &fast["result"]["transmissibility"]["magnitude"][1][0][4];
    assert!(z.as_f64().unwrap() == 0.0 && z.as_f64().unwrap().is_sign_negative());
    assert_eq!(r.result.to_value(), slow["result"]);
}
