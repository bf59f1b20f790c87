//! The vessel specification: what an engineer records about the ship a cabin stands on.
//!
//! Parse, don't validate: [`VesselSpec`] is the JSON shape as submitted; [`Vessel::from_json`]
//! is the only way to a [`Vessel`], and it names every broken rule by JSON pointer. Units are
//! in the field names; masses in kg, lengths in m.

use serde::{Deserialize, Serialize};

use crate::error::{from_value, Errors, InputError};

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
    "cutter": {"blades": 6, "rpm_min": 20.0, "rpm_max": 40.0}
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
    pub length_overall_m: f64,
    /// Length between perpendiculars [m] (≤ length over all).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length_between_perpendiculars_m: Option<f64>,
    /// Moulded beam [m].
    pub beam_m: f64,
    /// Moulded depth [m].
    pub depth_m: f64,
    /// Design draught [m] (< depth).
    pub draught_m: f64,
    /// Displacement at design draught [kg].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub displacement_kg: Option<f64>,
    /// The cutter of a cutter suction dredger: the source of the blade-passing excitation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cutter: Option<Cutter>,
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
    pub blades: u32,
    /// Lowest working speed [rpm].
    pub rpm_min: f64,
    /// Highest working speed [rpm] (≥ rpm_min).
    pub rpm_max: f64,
}

impl Cutter {
    /// Blade-passing frequency band [Hz].
    pub fn blade_passing_hz(&self) -> (f64, f64) {
        let b = f64::from(self.blades);
        (b * self.rpm_min / 60.0, b * self.rpm_max / 60.0)
    }
}

/// A validated vessel: only [`Vessel::from_json`] builds one.
#[derive(Debug, Clone, PartialEq)]
pub struct Vessel {
    spec: VesselSpec,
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
        if let Some(c) = &v.cutter {
            e.rule(&p("cutter/blades"), c.blades != 0, "must be at least 1");
            e.positive(&p("cutter/rpm_min"), c.rpm_min);
            let p_max = p("cutter/rpm_max");
            if e.finite(&p_max, c.rpm_max) && c.rpm_max < c.rpm_min {
                e.push(p_max, "must be at least rpm_min");
            }
        }
        e.into_result()?;
        Ok(Vessel { spec: v })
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
}
