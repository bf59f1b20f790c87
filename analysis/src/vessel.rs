//! The vessel specification: what an engineer records about the ship a cabin stands on.
//!
//! Parse, don't validate: [`VesselSpec`] is the JSON shape as submitted; [`Vessel::from_json`]
//! is the only way to a [`Vessel`], and it names every broken rule by JSON pointer. Units are
//! in the field names; masses in kg, lengths in m.

use serde::{Deserialize, Serialize};

use crate::error::{from_value, Errors, InputError};
use crate::spectra::{parse_unit, Metric, Quantity, RotatingSource, SourceKind};

/// Type of vessel (the excitation sources differ: a CSD has a cutter, a TSHD drag heads).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum VesselType {
    CutterSuctionDredger,
    TrailingSuctionHopperDredger,
    BackhoeDredger,
    OffshoreConstructionVessel,
    Tug,
    Other,
}

/// A vessel as submitted and stored by the service (`POST /api/v1/vessels`).
// The validated vessel is `Vessel`, built only by `Vessel::from_json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[cfg_attr(feature = "openapi", schema(example = json!({
    "name": "Shanti Sagar XVI",
    "vessel_type": "cutter_suction_dredger",
    "length_overall_m": 86.0,
    "length_between_perpendiculars_m": 80.0,
    "beam_m": 17.0,
    "depth_m": 4.8,
    "draught_m": 3.2,
    "displacement_kg": 3.9e6,
    "wave_motion_max_hz": 0.3,
    "sources": [
        {"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6},
        {"kind": "pump", "name": "submerged dredge pump", "rpm": 216.0, "blades": 3,
         "amplitude": {"value": 2.5, "quantity": "velocity", "metric": "rms", "unit": "mm/s",
                       "direction": "z"}},
        {"kind": "engine", "name": "diesel engine", "rpm_min": 600.0, "rpm_max": 1500.0,
         "orders": [1.0]}
    ],
    "spectrum_ids": ["00000000-0000-7000-8000-000000000101"]
})))]
#[serde(deny_unknown_fields)]
pub struct VesselSpec {
    /// Name of the vessel (non-empty).
    pub name: String,
    pub vessel_type: VesselType,
    /// IMO number (7 digits), if it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imo_number: Option<String>,
    /// Length over all [m].
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0.0))]
    pub length_overall_m: f64,
    /// Length between perpendiculars [m] (≤ length over all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_between_perpendiculars_m: Option<f64>,
    /// Moulded beam [m].
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0.0))]
    pub beam_m: f64,
    /// Moulded depth [m].
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0.0))]
    pub depth_m: f64,
    /// Design draught [m] (< depth).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0.0))]
    pub draught_m: f64,
    /// Displacement at design draught [kg].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub displacement_kg: Option<f64>,
    /// The cutter of a cutter suction dredger: the source of the blade-passing excitation.
    /// The older form of a `cutter` source (read as one named `cutter`); give the cutter
    /// either here or in `sources`, not both.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutter: Option<Cutter>,
    /// Rotating sources on board (cutter, pumps, engines, motors, propellers): the bands of
    /// the excitation view (thesis §3.2.3–3.2.4). Names are unique.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sources: Vec<SourceSpec>,
    /// Ids of stored spectra (sea states, vessel responses, measurements) of this vessel; the
    /// service checks that each exists.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spectrum_ids: Vec<String>,
    /// Highest frequency of significant wave-induced motion on board [Hz], > 0: the band
    /// `[0, this]` bounds the lowest isolation window when no stored vessel response says
    /// better (thesis §3.2.2 and Table 5: 0.3 Hz for the typical CSD).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wave_motion_max_hz: Option<f64>,
    /// Free text: yard, hull number, condition…
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
}

/// Cutter head: blade-passing frequency `blades · rpm / 60` [Hz] over the rpm range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Cutter {
    /// Number of blades (≥ 1).
    #[cfg_attr(feature = "openapi", schema(minimum = 1))]
    pub blades: u32,
    /// Lowest working speed [rpm].
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0.0))]
    pub rpm_min: f64,
    /// Highest working speed [rpm] (≥ rpm_min).
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0.0))]
    pub rpm_max: f64,
}

impl Cutter {
    /// Blade-passing frequency band [Hz].
    pub fn blade_passing_hz(&self) -> (f64, f64) {
        let b = f64::from(self.blades);
        (b * self.rpm_min / 60.0, b * self.rpm_max / 60.0)
    }
}

/// A rotating source as submitted. Speed is `rpm` (one speed) or `rpm_min` + `rpm_max` (a
/// working range); the excitation comes from `blades` (blade passing and its harmonics) or
/// from stated shaft `orders` (engines, motors), or both.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct SourceSpec {
    pub kind: SourceKind,
    /// Name (non-empty, unique on the vessel).
    pub name: String,
    /// Speed [rpm] of a machine at one speed (> 0); or give `rpm_min` and `rpm_max`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpm: Option<f64>,
    /// Lowest working speed [rpm] (> 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpm_min: Option<f64>,
    /// Highest working speed [rpm] (≥ rpm_min).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpm_max: Option<f64>,
    /// Number of blades (≥ 1) of a bladed machine: cutter head, pump impeller, propeller.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blades: Option<u32>,
    /// Excitation orders of the shaft rate (each > 0), e.g. `[1]` for a motor's unbalance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orders: Option<Vec<f64>>,
    /// Blade-passing harmonics listed (×1…×n), 1–10, default 3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub harmonics: Option<u32>,
    /// The excitation level on deck, where known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<Amplitude>,
    /// Where the source sits [m] (deck axes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position_m: Option<[f64; 3]>,
    /// A typical value (from the literature or a sister vessel), not a measurement.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub typical: Option<bool>,
    /// Where the figures come from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
}

/// Direction of an amplitude: the same axes as a measured spectrum's (a deck axis or a
/// rotation about one).
pub use crate::spectra::Direction;

/// A deck level of a source: `value` in `unit`, a `quantity` in a `metric` (amplitude, rms
/// or PSD), in one `direction`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Amplitude {
    /// Level in `unit` (≥ 0).
    pub value: f64,
    pub quantity: Quantity,
    pub metric: Metric,
    /// e.g. `mm/s`, `m/s^2`, `(mm/s)^2/Hz`; must fit `quantity` and `metric`.
    pub unit: String,
    pub direction: Direction,
}

/// Harmonics listed when a source does not say.
pub const DEFAULT_HARMONICS: u32 = 3;

/// Whether `s` is a UUID as the service writes ids (lowercase, hyphenated).
fn is_uuid(s: &str) -> bool {
    s.len() == 36
        && s.bytes().enumerate().all(|(i, b)| match i {
            8 | 13 | 18 | 23 => b == b'-',
            _ => b.is_ascii_digit() || (b'a'..=b'f').contains(&b),
        })
}

/// Checks one source at `p` and, when it is whole, gives its validated form.
fn check_source(e: &mut Errors, p: &str, s: &SourceSpec) -> Option<RotatingSource> {
    let before = e.0.len();
    e.rule(
        &format!("{p}/name"),
        !s.name.trim().is_empty(),
        "must not be empty",
    );
    let (rpm_min, rpm_max) = check_speed(e, p, s);
    check_excitation(e, p, s);
    let harmonics = s.harmonics.unwrap_or(DEFAULT_HARMONICS);
    e.rule(
        &format!("{p}/harmonics"),
        (1..=10).contains(&harmonics),
        "must be from 1 to 10",
    );
    if let Some(a) = &s.amplitude {
        check_amplitude(e, p, a);
    }
    if let Some(pos) = &s.position_m {
        for (i, x) in pos.iter().enumerate() {
            e.finite(&format!("{p}/position_m/{i}"), *x);
        }
    }
    (e.0.len() == before).then(|| RotatingSource {
        kind: s.kind,
        name: s.name.clone(),
        rpm_min,
        rpm_max,
        blades: s.blades,
        orders: s.orders.clone().unwrap_or_default(),
        harmonics,
    })
}

/// The speed range `(rpm_min, rpm_max)` of a source at `p`: one `rpm`, or both ends of a
/// range; NaN when the speed is not given one of those ways (the error is pushed).
fn check_speed(e: &mut Errors, p: &str, s: &SourceSpec) -> (f64, f64) {
    match (s.rpm, s.rpm_min, s.rpm_max) {
        (Some(r), None, None) => {
            e.positive(&format!("{p}/rpm"), r);
            (r, r)
        }
        (None, Some(lo), Some(hi)) => {
            let ok = e.positive(&format!("{p}/rpm_min"), lo);
            if e.positive(&format!("{p}/rpm_max"), hi) && ok && hi < lo {
                e.push(format!("{p}/rpm_max"), "must be at least rpm_min");
            }
            (lo, hi)
        }
        (Some(_), _, _) => {
            e.push(
                format!("{p}/rpm"),
                "give either `rpm` or `rpm_min` and `rpm_max`, not both",
            );
            (f64::NAN, f64::NAN)
        }
        (None, lo, _) => {
            let missing = if lo.is_none() { "rpm_min" } else { "rpm_max" };
            e.push(
                format!("{p}/{missing}"),
                "a source needs `rpm`, or both `rpm_min` and `rpm_max`",
            );
            (f64::NAN, f64::NAN)
        }
    }
}

/// What excites at a source at `p`: its `blades` and shaft `orders`, at least one of them.
fn check_excitation(e: &mut Errors, p: &str, s: &SourceSpec) {
    if let Some(b) = s.blades {
        e.rule(&format!("{p}/blades"), b >= 1, "must be at least 1");
    }
    match &s.orders {
        Some(o) if o.is_empty() => {
            e.push(format!("{p}/orders"), "must have at least one order");
        }
        Some(o) => {
            for (i, k) in o.iter().enumerate() {
                e.positive(&format!("{p}/orders/{i}"), *k);
            }
        }
        None if s.blades.is_none() => {
            e.push(
                format!("{p}/blades"),
                "a source needs `blades` (a bladed machine) or `orders` (its shaft orders)",
            );
        }
        None => {}
    }
}

/// The deck level of a source at `p`: a non-negative value in a unit that fits its quantity
/// and metric, along a translation.
fn check_amplitude(e: &mut Errors, p: &str, a: &Amplitude) {
    e.non_negative(&format!("{p}/amplitude/value"), a.value);
    let pu = format!("{p}/amplitude/unit");
    match parse_unit(&a.unit) {
        Err(err) => e.push(pu, err.to_string()),
        Ok(u) => {
            if let Err(err) = u.check_metric(&a.unit, a.metric) {
                e.push(pu, err.to_string());
            } else if u.quantity != a.quantity {
                e.push(
                    pu,
                    format!(
                        "unit `{}` is not a {}",
                        a.unit,
                        match a.quantity {
                            Quantity::Displacement => "displacement",
                            Quantity::Velocity => "velocity",
                            Quantity::Acceleration => "acceleration",
                        }
                    ),
                );
            }
        }
    }
    // Rotations have no metres: a rotational level would need rad units, which the unit
    // parser does not know, so only translations carry an amplitude.
    e.rule(
        &format!("{p}/amplitude/direction"),
        matches!(a.direction, Direction::X | Direction::Y | Direction::Z),
        "must be x, y or z (levels are given in metres-based units)",
    );
}

/// A validated vessel: only [`Vessel::from_json`] builds one.
#[derive(Debug, Clone, PartialEq)]
pub struct Vessel {
    spec: VesselSpec,
    sources: Vec<RotatingSource>,
}

impl Vessel {
    /// Parses and validates a vessel spec; `base` is the pointer of `value` in its document.
    pub fn from_json(value: &serde_json::Value, base: &str) -> Result<Vessel, InputError> {
        let v: VesselSpec = from_value(value, base)?;
        let mut e = Errors::default();
        let p = |field: &str| format!("{base}/{field}");
        e.rule(&p("name"), !v.name.trim().is_empty(), "must not be empty");
        if let Some(imo) = &v.imo_number {
            e.rule(
                &p("imo_number"),
                imo.len() == 7 && imo.bytes().all(|b| b.is_ascii_digit()),
                "must be 7 digits",
            );
        }
        e.positive(&p("length_overall_m"), v.length_overall_m);
        e.positive(&p("beam_m"), v.beam_m);
        e.positive(&p("depth_m"), v.depth_m);
        e.positive(&p("draught_m"), v.draught_m);
        if let Some(lpp) = v.length_between_perpendiculars_m {
            e.positive(&p("length_between_perpendiculars_m"), lpp);
            if lpp.is_finite() && v.length_overall_m.is_finite() && lpp > v.length_overall_m {
                e.push(
                    p("length_between_perpendiculars_m"),
                    "must not exceed length_overall_m",
                );
            }
        }
        if v.draught_m.is_finite() && v.depth_m.is_finite() && v.draught_m >= v.depth_m {
            e.push(p("draught_m"), "must be less than depth_m");
        }
        if let Some(d) = v.displacement_kg {
            e.positive(&p("displacement_kg"), d);
        }
        let mut sources = Vec::new();
        if let Some(c) = &v.cutter {
            e.rule(&p("cutter/blades"), c.blades != 0, "must be at least 1");
            e.positive(&p("cutter/rpm_min"), c.rpm_min);
            let p_max = p("cutter/rpm_max");
            if e.finite(&p_max, c.rpm_max) && c.rpm_max < c.rpm_min {
                e.push(p_max, "must be at least rpm_min");
            }
            // Two places for one machine would leave the reader guessing which one counts.
            if !v.sources.is_empty() {
                e.push(
                    p("cutter"),
                    "give the cutter either as `cutter` or in `sources`, not both",
                );
            }
            sources.push(RotatingSource {
                kind: SourceKind::Cutter,
                name: "cutter".into(),
                rpm_min: c.rpm_min,
                rpm_max: c.rpm_max,
                blades: Some(c.blades),
                orders: Vec::new(),
                harmonics: DEFAULT_HARMONICS,
            });
        }
        for (i, s) in v.sources.iter().enumerate() {
            let ps = p(&format!("sources/{i}"));
            if v.sources[..i]
                .iter()
                .any(|o| o.name.trim() == s.name.trim())
            {
                e.push(
                    format!("{ps}/name"),
                    format!("`{}` is used by an earlier source", s.name),
                );
            }
            sources.extend(check_source(&mut e, &ps, s));
        }
        for (i, id) in v.spectrum_ids.iter().enumerate() {
            let pi = p(&format!("spectrum_ids/{i}"));
            if e.rule(
                &pi,
                is_uuid(id),
                "must be a spectrum id (a lowercase hyphenated UUID)",
            ) && v.spectrum_ids[..i].contains(id)
            {
                e.push(pi, "is listed twice");
            }
        }
        if let Some(f) = v.wave_motion_max_hz {
            e.positive(&p("wave_motion_max_hz"), f);
        }
        e.into_result()?;
        Ok(Vessel { spec: v, sources })
    }

    /// Every rotating source, the legacy `cutter` first (as a cutter source named `cutter`).
    pub fn sources(&self) -> Vec<RotatingSource> {
        self.sources.clone()
    }

    /// The known deck levels, by source name.
    pub fn amplitudes(&self) -> Vec<(&str, &Amplitude)> {
        self.spec
            .sources
            .iter()
            .filter_map(|s| s.amplitude.as_ref().map(|a| (s.name.as_str(), a)))
            .collect()
    }

    pub fn spectrum_ids(&self) -> &[String] {
        &self.spec.spectrum_ids
    }

    pub fn wave_motion_max_hz(&self) -> Option<f64> {
        self.spec.wave_motion_max_hz
    }

    /// The spec it was validated from (what the service stores).
    pub fn spec(&self) -> &VesselSpec {
        &self.spec
    }

    pub fn name(&self) -> &str {
        &self.spec.name
    }

    pub fn vessel_type(&self) -> VesselType {
        self.spec.vessel_type
    }

    pub fn imo_number(&self) -> Option<&str> {
        self.spec.imo_number.as_deref()
    }

    pub fn length_overall_m(&self) -> f64 {
        self.spec.length_overall_m
    }

    pub fn length_between_perpendiculars_m(&self) -> Option<f64> {
        self.spec.length_between_perpendiculars_m
    }

    pub fn beam_m(&self) -> f64 {
        self.spec.beam_m
    }

    pub fn depth_m(&self) -> f64 {
        self.spec.depth_m
    }

    pub fn draught_m(&self) -> f64 {
        self.spec.draught_m
    }

    pub fn displacement_kg(&self) -> Option<f64> {
        self.spec.displacement_kg
    }

    pub fn cutter(&self) -> Option<&Cutter> {
        self.spec.cutter.as_ref()
    }

    pub fn notes(&self) -> Option<&str> {
        self.spec.notes.as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn csd() -> serde_json::Value {
        json!({"name": "Shanti Sagar XVI", "vessel_type": "cutter_suction_dredger",
               "length_overall_m": 86.0, "beam_m": 17.0, "depth_m": 4.8, "draught_m": 3.2,
               "cutter": {"blades": 6, "rpm_min": 20.0, "rpm_max": 40.0}})
    }

    #[test]
    fn valid_vessel_parses_and_gives_blade_passing_band() {
        let v = Vessel::from_json(&csd(), "").unwrap();
        assert_eq!(v.cutter().unwrap().blade_passing_hz(), (2.0, 4.0));
    }

    #[test]
    fn rules_name_the_field() {
        let mut bad = csd();
        bad["draught_m"] = json!(5.0);
        bad["beam_m"] = json!(-1.0);
        let e = Vessel::from_json(&bad, "").unwrap_err();
        let ptrs: Vec<_> = e.errors.iter().map(|f| f.pointer.as_str()).collect();
        assert_eq!(ptrs, ["/beam_m", "/draught_m"]);
        let mut unknown = csd();
        unknown["colour"] = json!("red");
        assert_eq!(
            Vessel::from_json(&unknown, "/v").unwrap_err().errors[0].pointer,
            "/v/colour"
        );
    }

    fn with_sources(sources: serde_json::Value) -> serde_json::Value {
        let mut v = csd();
        v.as_object_mut().unwrap().remove("cutter");
        v["sources"] = sources;
        v
    }

    fn pointers(v: &serde_json::Value) -> Vec<String> {
        Vessel::from_json(v, "")
            .unwrap_err()
            .errors
            .into_iter()
            .map(|f| f.pointer)
            .collect()
    }

    #[test]
    fn legacy_cutter_is_one_cutter_source() {
        let legacy = Vessel::from_json(&csd(), "").unwrap();
        let new = Vessel::from_json(
            &with_sources(json!([{"kind": "cutter", "name": "cutter", "blades": 6,
                                   "rpm_min": 20.0, "rpm_max": 40.0}])),
            "",
        )
        .unwrap();
        assert_eq!(legacy.sources(), new.sources());
        assert_eq!(legacy.sources()[0].harmonics, DEFAULT_HARMONICS);
        let mut both = csd();
        both["sources"] = json!([{"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3}]);
        assert_eq!(pointers(&both), ["/cutter"]);
    }

    #[test]
    fn source_rules_name_the_field() {
        let cases = [
            (
                json!({"kind": "pump", "name": " ", "rpm": 216.0, "blades": 3}),
                "/sources/0/name",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 0.0, "blades": 3}),
                "/sources/0/rpm",
            ),
            (
                json!({"kind": "pump", "name": "p", "blades": 3}),
                "/sources/0/rpm_min",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm_min": 5.0, "blades": 3}),
                "/sources/0/rpm_max",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm_min": 50.0, "rpm_max": 40.0, "blades": 3}),
                "/sources/0/rpm_max",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 5.0, "rpm_min": 5.0, "rpm_max": 6.0,
                    "blades": 3}),
                "/sources/0/rpm",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 0}),
                "/sources/0/blades",
            ),
            (
                json!({"kind": "motor", "name": "m", "rpm": 1000.0}),
                "/sources/0/blades",
            ),
            (
                json!({"kind": "motor", "name": "m", "rpm": 1000.0, "orders": []}),
                "/sources/0/orders",
            ),
            (
                json!({"kind": "engine", "name": "d", "rpm": 1000.0, "orders": [1.0, -0.5]}),
                "/sources/0/orders/1",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3, "harmonics": 11}),
                "/sources/0/harmonics",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3, "harmonics": 0}),
                "/sources/0/harmonics",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3,
                    "amplitude": {"value": 2.0, "quantity": "velocity", "metric": "rms",
                                  "unit": "furlong", "direction": "z"}}),
                "/sources/0/amplitude/unit",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3,
                    "amplitude": {"value": 2.0, "quantity": "velocity", "metric": "psd",
                                  "unit": "mm/s", "direction": "z"}}),
                "/sources/0/amplitude/unit",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3,
                    "amplitude": {"value": 2.0, "quantity": "acceleration", "metric": "rms",
                                  "unit": "mm/s", "direction": "z"}}),
                "/sources/0/amplitude/unit",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3,
                    "amplitude": {"value": -1.0, "quantity": "velocity", "metric": "rms",
                                  "unit": "mm/s", "direction": "z"}}),
                "/sources/0/amplitude/value",
            ),
            (
                json!({"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3,
                    "amplitude": {"value": 1.0, "quantity": "velocity", "metric": "rms",
                                  "unit": "mm/s", "direction": "pitch"}}),
                "/sources/0/amplitude/direction",
            ),
            (
                json!({"kind": "fan", "name": "p", "rpm": 216.0, "blades": 3}),
                "/sources/0/kind",
            ),
        ];
        for (src, want) in cases {
            let got = pointers(&with_sources(json!([src.clone()])));
            assert_eq!(got, [want], "{src}");
        }
        let dup = with_sources(json!([
            {"kind": "pump", "name": "p", "rpm": 216.0, "blades": 3},
            {"kind": "pump", "name": "p", "rpm": 324.0, "blades": 3}
        ]));
        assert_eq!(pointers(&dup), ["/sources/1/name"]);
        let mut ids = with_sources(json!([]));
        ids["spectrum_ids"] = json!([
            "0193c1e8-8f2a-7cc1-9a53-2f0d8e0e4b11",
            "not-a-uuid",
            "0193c1e8-8f2a-7cc1-9a53-2f0d8e0e4b11"
        ]);
        ids["wave_motion_max_hz"] = json!(0.0);
        assert_eq!(
            pointers(&ids),
            ["/spectrum_ids/1", "/spectrum_ids/2", "/wave_motion_max_hz"]
        );
    }

    #[test]
    fn sources_read_back_with_defaults_and_amplitudes() {
        let v = Vessel::from_json(
            &with_sources(json!([
                {"kind": "pump", "name": "pump", "rpm": 216.0, "blades": 3,
                 "amplitude": {"value": 2.5, "quantity": "velocity", "metric": "rms",
                               "unit": "mm/s", "direction": "z"}, "position_m": [10.0, 0.0, 1.0]},
                {"kind": "engine", "name": "diesel", "rpm_min": 600.0, "rpm_max": 1500.0,
                 "orders": [1.0, 2.0], "harmonics": 2}
            ])),
            "",
        )
        .unwrap();
        let s = v.sources();
        assert_eq!(
            (s[0].rpm_min, s[0].rpm_max, s[0].harmonics),
            (216.0, 216.0, 3)
        );
        assert_eq!((s[1].orders.clone(), s[1].blades), (vec![1.0, 2.0], None));
        assert_eq!(v.amplitudes().len(), 1);
        assert_eq!(v.amplitudes()[0].0, "pump");
    }
}
