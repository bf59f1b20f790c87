//! A catalogue entry: one spectrum with its name and its provenance (where, when and under
//! which operating condition it was taken, and by whom), as the spectrum catalogue stores it.
//!
//! The body is flat: `{"name", "kind", …the kind's fields…, …provenance fields…}`. The entry
//! takes `name` and the provenance off, validates them, and hands the rest to
//! [`Spectrum::from_json`], so a field neither knows is still rejected with its pointer. A
//! vessel response may name a stored sea state (`sea_state_id`, optional
//! `sea_state_revision`) instead of carrying one: the entry only reports the reference
//! ([`sea_state_ref`]); the caller, which has the store, resolves it and passes the sea state
//! body in ([`SpectrumEntry::from_json_resolved`]).

use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::spectrum::Spectrum;
use crate::error::{from_value, Errors, InputError};

/// The provenance fields of a body (everything besides `name` that is not the kind's).
/// `position_m` is also a field of a vessel response (where on board the response is).
pub const PROVENANCE_FIELDS: [&str; 9] = [
    "vessel_id",
    "position_m",
    "condition",
    "date",
    "source",
    "author",
    "notes",
    "typical",
    "csv_lines",
];

/// The operating condition a spectrum belongs to: a dredger's deck vibration depends on the
/// cutter speed, the soil being cut and the draught (docs/design.md, excitation sources).
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Condition {
    /// Cutter speed [rpm], ≥ 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cutter_rpm: Option<f64>,
    /// Soil being cut (e.g. `sand`, `clay`, `rock`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub soil: Option<String>,
    /// Draught [m], ≥ 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub draught_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
}

/// Where a spectrum comes from. Every field is optional; what is given is checked.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// Id of a stored vessel (the server checks that it exists).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vessel_id: Option<String>,
    /// Location on board [m], deck axes (x forward, y port, z up).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition: Option<Condition>,
    /// Date of the measurement or estimate, `YYYY-MM-DD`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub date: Option<String>,
    /// Where the data come from (a report, a meter, a standard).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub author: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
    /// A typical value (an estimate for design), not a measurement.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub typical: Option<bool>,
    /// Set by the server on a CSV upload: the number of data rows read from the file.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "openapi", schema(read_only))]
    pub csv_lines: Option<u64>,
}

/// A vessel response's reference to a stored sea-state spectrum.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeaStateRef {
    pub id: String,
    /// `None`: the latest revision (the caller pins the one it used).
    pub revision: Option<i64>,
}

/// A validated catalogue entry.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectrumEntry {
    pub name: String,
    pub kind: String,
    pub provenance: Provenance,
    /// The stored sea state a vessel response was built on, when it named one.
    pub sea_state_ref: Option<SeaStateRef>,
    pub spectrum: Spectrum,
}

/// The reference of a `vessel_response` body to a stored sea state, if it has one. Other
/// kinds have none (their parser rejects a `sea_state_id` as an unknown field).
pub fn sea_state_ref(body: &Value) -> Result<Option<SeaStateRef>, InputError> {
    if body.get("kind").and_then(Value::as_str) != Some("vessel_response") {
        return Ok(None);
    }
    let Some(id) = body.get("sea_state_id") else {
        if body.get("sea_state_revision").is_some() {
            return Err(InputError::new(
                "/sea_state_revision",
                "sea_state_revision needs sea_state_id",
            ));
        }
        return Ok(None);
    };
    let mut errs = Errors::default();
    let id = match id.as_str() {
        Some(s) if !s.is_empty() => Some(s.to_string()),
        _ => {
            errs.push(
                "/sea_state_id",
                "must be a string (the id of a stored sea-state spectrum)",
            );
            None
        }
    };
    if body.get("sea_state").is_some() {
        errs.push(
            "/sea_state_id",
            "give either `sea_state` or `sea_state_id`, not both",
        );
    }
    let revision = match body.get("sea_state_revision") {
        None | Some(Value::Null) => None,
        Some(v) => match v.as_i64() {
            Some(n) if n >= 1 => Some(n),
            _ => {
                errs.push("/sea_state_revision", "must be an integer ≥ 1");
                None
            }
        },
    };
    errs.into_result()?;
    Ok(id.map(|id| SeaStateRef { id, revision }))
}

/// The kind's part of a body: without `name` and the provenance (a vessel response keeps
/// `position_m`, which is also its own field). A stored sea state's body, resolved for a
/// vessel response, goes through this before it is inlined.
pub fn kind_fields(body: &Value) -> Value {
    let Some(o) = body.as_object() else {
        return body.clone();
    };
    let keep_position = o.get("kind").and_then(Value::as_str) == Some("vessel_response");
    let fields: Map<String, Value> = o
        .iter()
        .filter(|(k, _)| {
            k.as_str() != "name"
                && (!PROVENANCE_FIELDS.contains(&k.as_str())
                    || (keep_position && k.as_str() == "position_m"))
        })
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    Value::Object(fields)
}

/// `YYYY-MM-DD` naming a day of the Gregorian calendar.
fn is_date(s: &str) -> bool {
    let b = s.as_bytes();
    if b.len() != 10 || b[4] != b'-' || b[7] != b'-' {
        return false;
    }
    let num = |r: std::ops::Range<usize>| -> Option<u32> {
        let part = &s[r];
        part.bytes()
            .all(|c| c.is_ascii_digit())
            .then(|| part.parse().ok())
            .flatten()
    };
    let (Some(y), Some(m), Some(d)) = (num(0..4), num(5..7), num(8..10)) else {
        return false;
    };
    let leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
    let days = match m {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if leap => 29,
        2 => 28,
        _ => return false,
    };
    (1..=days).contains(&d)
}

fn check_provenance(errs: &mut Errors, p: &Provenance) {
    if let Some(id) = &p.vessel_id {
        errs.rule(
            "/vessel_id",
            !id.trim().is_empty(),
            "must be the id of a stored vessel",
        );
    }
    if let Some(pos) = &p.position_m {
        for (i, x) in pos.iter().enumerate() {
            errs.finite(&format!("/position_m/{i}"), *x);
        }
    }
    if let Some(c) = &p.condition {
        if let Some(x) = c.cutter_rpm {
            errs.non_negative("/condition/cutter_rpm", x);
        }
        if let Some(x) = c.draught_m {
            errs.non_negative("/condition/draught_m", x);
        }
    }
    if let Some(d) = &p.date {
        errs.rule(
            "/date",
            is_date(d),
            format!("must be a date YYYY-MM-DD, is `{d}`"),
        );
    }
}

impl SpectrumEntry {
    /// Parses a body that carries its spectrum whole (no `sea_state_id`).
    pub fn from_json(body: &Value) -> Result<SpectrumEntry, InputError> {
        Self::from_json_resolved(body, None)
    }

    /// Parses a body; `sea_state` is the resolved sea-state body (kind fields, with `kind`)
    /// of a vessel response that named one by `sea_state_id`. Every broken rule is reported,
    /// the provenance's and the kind's together.
    pub fn from_json_resolved(
        body: &Value,
        sea_state: Option<&Value>,
    ) -> Result<SpectrumEntry, InputError> {
        let Some(o) = body.as_object() else {
            return Err(InputError::new("", "must be an object"));
        };
        let mut errs = Errors::default();
        let name = match o.get("name") {
            None => {
                errs.push("/name", "missing field `name`");
                None
            }
            Some(Value::String(s)) if !s.trim().is_empty() => Some(s.clone()),
            Some(_) => {
                errs.push("/name", "must be a non-empty string");
                None
            }
        };
        let prov_map: Map<String, Value> = o
            .iter()
            .filter(|(k, _)| PROVENANCE_FIELDS.contains(&k.as_str()))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let provenance = match from_value::<Provenance>(&Value::Object(prov_map), "") {
            Ok(p) => {
                check_provenance(&mut errs, &p);
                Some(p)
            }
            Err(e) => {
                errs.0.extend(e.errors);
                None
            }
        };
        let reference = match sea_state_ref(body) {
            Ok(r) => r,
            Err(e) => {
                errs.0.extend(e.errors);
                None
            }
        };
        let mut kind_body = kind_fields(body);
        if let Some(k) = kind_body.as_object_mut() {
            if o.get("kind").and_then(Value::as_str) == Some("vessel_response") {
                let named = k.remove("sea_state_id").is_some();
                k.remove("sea_state_revision");
                if named {
                    match sea_state {
                        Some(s) => {
                            k.insert("sea_state".into(), s.clone());
                        }
                        None if reference.is_some() => {
                            errs.push("/sea_state_id", "the referenced sea state was not resolved")
                        }
                        None => {}
                    }
                }
            }
        }
        let spectrum = match Spectrum::from_json(&kind_body, "") {
            Ok(s) => Some(s),
            Err(e) => {
                // A reference that failed is already reported; the kind parser would only
                // add that `sea_state` is missing.
                let skip_missing_sea = body.get("sea_state_id").is_some();
                errs.0.extend(
                    e.errors
                        .into_iter()
                        .filter(|f| !(skip_missing_sea && f.pointer == "/sea_state")),
                );
                None
            }
        };
        errs.into_result()?;
        match (name, provenance, spectrum) {
            (Some(name), Some(provenance), Some(spectrum)) => Ok(SpectrumEntry {
                name,
                kind: o
                    .get("kind")
                    .and_then(Value::as_str)
                    .unwrap_or_default()
                    .to_string(),
                provenance,
                sea_state_ref: reference,
                spectrum,
            }),
            // Unreachable: each `None` pushed an error above.
            _ => Err(InputError::new("", "invalid spectrum")),
        }
    }

    /// Whether the spectrum is a sea state (what a `sea_state_id` may name).
    pub fn is_sea_state(&self) -> bool {
        matches!(self.spectrum, Spectrum::Sea(_))
    }
}

// ---- the schema of a catalogue body ---------------------------------------------------------

/// Schema only (the OpenAPI document's spectrum body): [`SpectrumEntry::from_json`] reads
/// the body itself, field by field, so this type is never deserialised; it lives beside that
/// parser so the two are changed together.
#[cfg(feature = "openapi")]
mod schema {
    #![allow(dead_code)]
    use serde::Serialize;

    /// Kinds of spectrum.
    #[derive(Debug, Serialize, utoipa::ToSchema)]
    #[serde(rename_all = "snake_case")]
    pub enum SpectrumKind {
        Jonswap,
        PiersonMoskowitz,
        VesselResponse,
        Measured,
    }

    /// The kind of an inline sea state.
    #[derive(Debug, Serialize, utoipa::ToSchema)]
    #[serde(rename_all = "snake_case")]
    pub enum SeaStateKind {
        Jonswap,
        PiersonMoskowitz,
    }

    /// An inline sea state (a vessel response's `sea_state`): the fields of a `jonswap` or
    /// `pierson_moskowitz` spectrum with its `kind`, without name or provenance.
    #[derive(Debug, Serialize, utoipa::ToSchema)]
    #[schema(example = json!({"kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0}))]
    pub struct SeaStateSpec {
        pub kind: SeaStateKind,
        /// Significant wave height [m], > 0.
        pub hs_m: f64,
        /// Peak period [s], > 0.
        pub tp_s: f64,
        /// Peak enhancement ≥ 1 (jonswap; DNV-RP-C205's rule when omitted).
        pub gamma: Option<f64>,
        pub sigma_a: Option<f64>,
        pub sigma_b: Option<f64>,
        pub normalisation: Option<crate::spectra::Normalisation>,
    }

    /// A spectrum as submitted: flat, `name`, `kind`, the kind's fields and the provenance.
    ///
    /// - `jonswap`: `hs_m`, `tp_s`, optional `gamma` (DNV-RP-C205 rule when omitted), `sigma_a`,
    ///   `sigma_b`, `normalisation` (`dnv` or `integral`).
    /// - `pierson_moskowitz`: `hs_m`, `tp_s`.
    /// - `vessel_response`: `sea_state` (an inline jonswap or pierson_moskowitz body with its
    ///   `kind`) or `sea_state_id` (+ optional `sea_state_revision`: the server pins the revision
    ///   it used), `rao`, `heading_deg`, and `position_m` (required: where on board).
    /// - `measured`: `quantity`, `metric`, `unit` (as given, e.g. `mm/s`; converted to SI on input),
    ///   `direction`, optional `measurement_point`, `frequency_hz[]` (> 0, ascending) and `value[]`
    ///   (≥ 0). Also accepted as `text/csv` with the metadata in the query string.
    #[derive(Debug, Serialize, utoipa::ToSchema)]
    #[schema(example = json!({"name": "North Sea design sea", "kind": "jonswap", "hs_m": 2.5, "tp_s": 8.0,
        "gamma": 3.3, "source": "DNV-RP-C205 §3.5.5", "typical": true}))]
    pub struct SpectrumSpec {
        /// Non-empty.
        pub name: String,
        pub kind: SpectrumKind,
        /// Significant wave height [m] (jonswap, pierson_moskowitz).
        pub hs_m: Option<f64>,
        /// Peak period [s] (jonswap, pierson_moskowitz).
        pub tp_s: Option<f64>,
        /// Peak enhancement ≥ 1 (jonswap).
        pub gamma: Option<f64>,
        pub sigma_a: Option<f64>,
        pub sigma_b: Option<f64>,
        pub normalisation: Option<crate::spectra::Normalisation>,
        /// Inline sea state of a vessel response (`{"kind": "jonswap", …}`).
        pub sea_state: Option<SeaStateSpec>,
        /// Id of a stored jonswap or pierson_moskowitz spectrum (vessel_response).
        #[schema(format = "uuid")]
        pub sea_state_id: Option<String>,
        /// Its revision (default the latest; the stored body records the one used).
        pub sea_state_revision: Option<i64>,
        pub rao: Option<crate::spectra::RaoSpec>,
        /// Wave heading [deg] (vessel_response).
        pub heading_deg: Option<f64>,
        /// Measured quantity.
        pub quantity: Option<crate::spectra::Quantity>,
        pub metric: Option<crate::spectra::Metric>,
        /// Unit of `value` as given (e.g. `mm/s`, `g`, `(mm/s)^2/Hz`).
        pub unit: Option<String>,
        pub direction: Option<crate::spectra::Direction>,
        pub measurement_point: Option<String>,
        /// Frequencies [Hz] of a measured spectrum, > 0 and strictly ascending.
        pub frequency_hz: Option<Vec<f64>>,
        /// Values in `unit`, ≥ 0, one per frequency.
        pub value: Option<Vec<f64>>,
        #[serde(flatten)]
        pub provenance: crate::spectra::Provenance,
    }
}
#[cfg(feature = "openapi")]
pub use schema::{SeaStateKind, SeaStateSpec, SpectrumKind, SpectrumSpec};

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn pointers(e: &InputError) -> Vec<&str> {
        e.errors.iter().map(|e| e.pointer.as_str()).collect()
    }

    #[test]
    fn splits_name_and_provenance_from_the_kind() {
        let e = SpectrumEntry::from_json(&json!({
            "name": "North Sea, Hs 2 m", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0,
            "vessel_id": "01937c1e-8f2a-7cc1-9a53-2f0d8e0e4b11", "position_m": [10.0, 0.0, 5.0],
            "condition": {"cutter_rpm": 30.0, "soil": "sand", "draught_m": 3.2},
            "date": "2024-02-29", "source": "hindcast", "author": "A. Engineer", "typical": true
        }))
        .unwrap();
        assert_eq!(e.name, "North Sea, Hs 2 m");
        assert_eq!(e.kind, "jonswap");
        assert!(e.is_sea_state());
        assert_eq!(e.provenance.position_m, Some([10.0, 0.0, 5.0]));
        assert_eq!(
            e.provenance.condition.as_ref().unwrap().soil.as_deref(),
            Some("sand")
        );
    }

    #[test]
    fn provenance_rules_name_their_fields() {
        let e = SpectrumEntry::from_json(&json!({
            "name": " ", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0,
            "condition": {"cutter_rpm": -1.0, "draught_m": 2.0},
            "date": "2023-02-29"
        }))
        .unwrap_err();
        assert_eq!(
            pointers(&e),
            vec!["/name", "/condition/cutter_rpm", "/date"]
        );
        let e = SpectrumEntry::from_json(&json!({
            "kind": "pierson_moskowitz", "hs_m": 2.0, "tp_s": 8.0, "position_m": [1.0, 2.0],
            "colour": "blue"
        }))
        .unwrap_err();
        // Missing name, a 2-vector where 3 are needed, and the unknown field from the kind parser.
        assert_eq!(pointers(&e), vec!["/name", "/position_m", "/colour"]);
        let e = SpectrumEntry::from_json(&json!({
            "name": "x", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0,
            "condition": {"rpm": 3.0}, "date": "2024-13-01"
        }))
        .unwrap_err();
        assert_eq!(pointers(&e), vec!["/condition/rpm"]);
        for bad in [
            "2024-1-01",
            "2024-04-31",
            "24-04-01x",
            "2024-00-10",
            "２024-01-01",
        ] {
            assert!(!is_date(bad), "{bad}");
        }
        assert!(is_date("2000-02-29") && !is_date("1900-02-29"));
    }

    #[test]
    fn vessel_response_keeps_its_position_and_resolves_a_reference() {
        let rao = json!({
            "reference_point_m": [0.0, 0.0, 0.0], "frequencies_hz": [0.05, 0.5],
            "headings_deg": [0.0],
            "surge": {"amplitude": [[0.0, 0.0]], "phase_deg": [[0.0, 0.0]]},
            "sway": {"amplitude": [[0.0, 0.0]], "phase_deg": [[0.0, 0.0]]},
            "heave": {"amplitude": [[1.0, 1.0]], "phase_deg": [[0.0, 0.0]]},
            "roll": {"amplitude": [[0.0, 0.0]], "phase_deg": [[0.0, 0.0]]},
            "pitch": {"amplitude": [[0.0, 0.0]], "phase_deg": [[0.0, 0.0]]},
            "yaw": {"amplitude": [[0.0, 0.0]], "phase_deg": [[0.0, 0.0]]}
        });
        let body = json!({"name": "heave at the cabin", "kind": "vessel_response",
            "sea_state_id": "abc", "rao": rao, "heading_deg": 0.0, "position_m": [5.0, 0.0, 3.0]});
        let r = sea_state_ref(&body).unwrap().unwrap();
        assert_eq!(r.id, "abc");
        assert_eq!(r.revision, None);
        let e = SpectrumEntry::from_json(&body).unwrap_err();
        assert_eq!(pointers(&e), vec!["/sea_state_id"]);
        let stored = json!({"name": "sea", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0, "position_m": [0.0, 0.0, 0.0]});
        let sea = kind_fields(&stored);
        assert!(sea.get("name").is_none() && sea.get("position_m").is_none());
        let e = SpectrumEntry::from_json_resolved(&body, Some(&sea)).unwrap();
        assert_eq!(e.sea_state_ref, Some(r));
        let Spectrum::VesselResponse { position_m, .. } = e.spectrum else {
            panic!("not a vessel response")
        };
        assert_eq!(position_m, [5.0, 0.0, 3.0]);
        // A reference next to an inline sea state, or on a kind that has none.
        let mut both = body.clone();
        both["sea_state"] = sea.clone();
        both["sea_state_revision"] = json!(0);
        let e = SpectrumEntry::from_json_resolved(&both, Some(&sea)).unwrap_err();
        assert_eq!(pointers(&e), vec!["/sea_state_id", "/sea_state_revision"]);
        let e = SpectrumEntry::from_json(
            &json!({"name": "x", "kind": "jonswap", "hs_m": 2.0, "tp_s": 8.0, "sea_state_id": "abc"}),
        )
        .unwrap_err();
        assert_eq!(pointers(&e), vec!["/sea_state_id"]);
    }
}
