//! One spectrum of the catalogue, validated: a sea state, a vessel response, or measured data,
//! sampled on any frequency grid and summarised by its moments.
//!
//! The submitted body is flat: `{"kind", …the kind's fields…}` (provenance is the catalogue's
//! business and is taken off before this parser sees the body). Sea states sample as the PSD
//! of wave elevation in m²/Hz (`S(f) = 2π S(ω)`); a vessel response as the PSD of one DOF's
//! motion at the spectrum's position [m²/Hz or rad²/Hz]; measured data as given (in SI).

use serde::Deserialize;

use super::convert::{convert, ConvertError, Measure, Metric, Quantity};
use super::measured::{Measured, Samples};
use super::moments::{moments, Moments};
use super::rao::{DofSampler, RaoTable};
use super::sea::{Normalisation, SeaState};
use crate::dof::DOF_NAMES;
use crate::error::{from_value, Errors, InputError};

/// JONSWAP fields.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct JonswapSpec {
    /// Significant wave height [m], > 0.
    pub hs_m: f64,
    /// Peak period [s], > 0.
    pub tp_s: f64,
    /// Peak enhancement ≥ 1; DNV-RP-C205's rule from Tp/√Hs when omitted.
    pub gamma: Option<f64>,
    /// Spectral width below ωp (default 0.07).
    pub sigma_a: Option<f64>,
    /// Spectral width above ωp (default 0.09).
    pub sigma_b: Option<f64>,
    /// `dnv` (default: A_γ = 1 − 0.287 ln γ) or `integral` (m0 = Hs²/16 exactly).
    #[serde(default)]
    pub normalisation: Normalisation,
}

/// Pierson–Moskowitz fields.
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct PiersonMoskowitzSpec {
    pub hs_m: f64,
    pub tp_s: f64,
}

/// A validated spectrum.
#[derive(Debug, Clone, PartialEq)]
pub enum Spectrum {
    Sea(SeaState),
    VesselResponse {
        sea: SeaState,
        rao: Box<RaoTable>,
        heading_deg: f64,
        position_m: [f64; 3],
    },
    Measured(Measured),
}

/// A PSD sampled at `fs` (ascending) at `f`: log-log between two positive samples (a power
/// law, so interpolating an acceleration PSD and converting it to displacement, `÷ ω⁴`,
/// gives the same as converting first), linear where a sample is 0; `None` outside
/// `[fs₀, fsₙ]`. One rule for every PSD the service reads (samples, response, approval).
pub fn psd_between(fs: &[f64], vs: &[f64], f: f64) -> Option<f64> {
    match fs.binary_search_by(|x| x.total_cmp(&f)) {
        Ok(i) => vs.get(i).copied(),
        Err(i) if i > 0 && i < fs.len() && i < vs.len() => {
            let (f0, f1, v0, v1) = (fs[i - 1], fs[i], vs[i - 1], vs[i]);
            if v0 > 0.0 && v1 > 0.0 && f0 > 0.0 {
                let t = (f / f0).ln() / (f1 / f0).ln();
                Some(v0 * (v1 / v0).powf(t))
            } else {
                Some(v0 + (f - f0) / (f1 - f0) * (v1 - v0))
            }
        }
        Err(_) => None,
    }
}

/// What a sample call returns.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct SampledSpectrum {
    pub frequency_hz: Vec<f64>,
    /// `null` where the spectrum is not defined (outside an RAO table or the measured range).
    pub value: Vec<Option<f64>>,
    pub quantity: Quantity,
    pub metric: Metric,
    /// SI unit of `value`.
    pub unit: String,
}

/// Why a sample request cannot be answered.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleError {
    #[error(transparent)]
    Convert(#[from] ConvertError),
    #[error("a vessel-response spectrum has one PSD per DOF: name one of surge, sway, heave, roll, pitch, yaw")]
    DofRequired,
    #[error("`{0}` is a rotation: it has no displacement, velocity or acceleration in metres")]
    RotationQuantity(&'static str),
}

fn sea_from(
    errs: &mut Errors,
    base: &str,
    hs: f64,
    tp: f64,
    j: Option<&JonswapSpec>,
) -> Option<SeaState> {
    let ok_h = errs.positive(&format!("{base}/hs_m"), hs);
    let ok_t = errs.positive(&format!("{base}/tp_s"), tp);
    let (gamma, sa, sb, norm) = match j {
        Some(j) => (j.gamma, j.sigma_a, j.sigma_b, j.normalisation),
        None => (Some(1.0), None, None, Normalisation::Dnv),
    };
    let ok_g = gamma.is_none_or(|g| {
        errs.finite(&format!("{base}/gamma"), g)
            && errs.rule(&format!("{base}/gamma"), g >= 1.0, "must be ≥ 1")
    });
    let ok_a = sa.is_none_or(|x| errs.positive(&format!("{base}/sigma_a"), x));
    let ok_b = sb.is_none_or(|x| errs.positive(&format!("{base}/sigma_b"), x));
    if !(ok_h && ok_t && ok_g && ok_a && ok_b) {
        return None;
    }
    SeaState::jonswap(
        hs,
        tp,
        gamma,
        sa.unwrap_or(SeaState::SIGMA_A),
        sb.unwrap_or(SeaState::SIGMA_B),
        norm,
    )
    .ok()
}

/// Parses a sea state (`kind: jonswap | pierson_moskowitz`) at `pointer`.
pub fn parse_sea_state(value: &serde_json::Value, pointer: &str) -> Result<SeaState, InputError> {
    let kind = value.get("kind").and_then(|k| k.as_str());
    let mut body = value.clone();
    if let Some(o) = body.as_object_mut() {
        o.remove("kind");
    }
    let mut errs = Errors::default();
    let sea = match kind {
        Some("jonswap") => {
            let j: JonswapSpec = from_value(&body, pointer)?;
            sea_from(&mut errs, pointer, j.hs_m, j.tp_s, Some(&j))
        }
        Some("pierson_moskowitz") => {
            let p: PiersonMoskowitzSpec = from_value(&body, pointer)?;
            sea_from(&mut errs, pointer, p.hs_m, p.tp_s, None)
        }
        _ => {
            errs.push(
                format!("{pointer}/kind"),
                "must be `jonswap` or `pierson_moskowitz`",
            );
            None
        }
    };
    errs.into_result()?;
    Ok(sea.expect("validated above"))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VesselResponseSpec {
    sea_state: serde_json::Value,
    rao: serde_json::Value,
    heading_deg: f64,
    position_m: [f64; 3],
}

/// A deck axis (x forward, y port, z up) or a rotation about one: the direction of a measured
/// spectrum or of a source's deck level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    X,
    Y,
    Z,
    Roll,
    Pitch,
    Yaw,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeasuredSpec {
    quantity: Quantity,
    metric: Metric,
    unit: String,
    // Part of what the numbers mean (a vertical and a lateral spectrum are different
    // excitations), so required; the numerics do not read them.
    #[allow(dead_code)]
    direction: Direction,
    #[allow(dead_code)]
    measurement_point: Option<String>,
    frequency_hz: Vec<f64>,
    value: Vec<f64>,
}

impl Spectrum {
    /// Parses `{"kind": "jonswap" | "pierson_moskowitz" | "vessel_response" | "measured", …}`.
    /// `measured` here is the JSON form (`frequency_hz[]`, `value[]`, `quantity`, `metric`,
    /// `unit`); CSV uploads come through [`super::measured::parse_csv`] first.
    pub fn from_json(value: &serde_json::Value, pointer: &str) -> Result<Spectrum, InputError> {
        let kind = value.get("kind").and_then(|k| k.as_str());
        let mut body = value.clone();
        if let Some(o) = body.as_object_mut() {
            o.remove("kind");
        }
        match kind {
            Some("jonswap" | "pierson_moskowitz") => {
                parse_sea_state(value, pointer).map(Spectrum::Sea)
            }
            Some("vessel_response") => {
                let v: VesselResponseSpec = from_value(&body, pointer)?;
                let mut errs = Errors::default();
                let sea = parse_sea_state(&v.sea_state, &format!("{pointer}/sea_state"));
                let rao = RaoTable::from_json(&v.rao, &format!("{pointer}/rao"));
                errs.finite(&format!("{pointer}/heading_deg"), v.heading_deg);
                for (i, x) in v.position_m.iter().enumerate() {
                    errs.finite(&format!("{pointer}/position_m/{i}"), *x);
                }
                for e in [sea.as_ref().err(), rao.as_ref().err()]
                    .into_iter()
                    .flatten()
                {
                    errs.0.extend(e.errors.iter().cloned());
                }
                errs.into_result()?;
                Ok(Spectrum::VesselResponse {
                    sea: sea.expect("checked"),
                    rao: Box::new(rao.expect("checked")),
                    heading_deg: v.heading_deg,
                    position_m: v.position_m,
                })
            }
            Some("measured") => {
                let m: MeasuredSpec = from_value(&body, pointer)?;
                let mut errs = Errors::default();
                if m.frequency_hz.len() != m.value.len() {
                    errs.push(
                        format!("{pointer}/value"),
                        format!(
                            "must have one value per frequency ({}), has {}",
                            m.frequency_hz.len(),
                            m.value.len()
                        ),
                    );
                }
                if m.frequency_hz.is_empty() {
                    errs.push(
                        format!("{pointer}/frequency_hz"),
                        "must have at least one value",
                    );
                }
                for (i, f) in m.frequency_hz.iter().enumerate() {
                    let p = format!("{pointer}/frequency_hz/{i}");
                    if errs.positive(&p, *f) && i > 0 && *f <= m.frequency_hz[i - 1] {
                        errs.push(
                            p,
                            "must be greater than the value before it (strictly ascending)",
                        );
                    }
                }
                for (i, v) in m.value.iter().enumerate() {
                    errs.non_negative(&format!("{pointer}/value/{i}"), *v);
                }
                errs.into_result()?;
                let samples = Samples {
                    frequency_hz: m.frequency_hz,
                    value: m.value,
                };
                Measured::new(samples, m.quantity, m.metric, &m.unit)
                    .map(Spectrum::Measured)
                    .map_err(|e| InputError::new(format!("{pointer}/unit"), e.to_string()))
            }
            _ => Err(InputError::new(
                format!("{pointer}/kind"),
                "must be one of `jonswap`, `pierson_moskowitz`, `vessel_response`, `measured`",
            )),
        }
    }

    /// The measure the spectrum is stored in: wave elevation / motion PSD for sea states and
    /// vessel responses, as given for measured data.
    pub fn native(&self) -> Measure {
        match self {
            Spectrum::Sea(_) | Spectrum::VesselResponse { .. } => Measure {
                quantity: Quantity::Displacement,
                metric: Metric::Psd,
            },
            Spectrum::Measured(m) => Measure {
                quantity: m.quantity,
                metric: m.metric,
            },
        }
    }

    /// The native value at `f` (SI); `None` where the spectrum is not defined there. A vessel
    /// response is read through `vessel`, its RAOs prepared for the requested DOF.
    fn native_at(&self, f: f64, vessel: Option<&DofSampler<'_>>) -> Option<f64> {
        match self {
            Spectrum::Sea(s) => Some(s.s_hz(f)),
            Spectrum::VesselResponse { sea, .. } => Some(vessel?.at(f)?.norm_sqr() * sea.s_hz(f)),
            // Lines exist only where measured (a tonal amplitude between two lines is not
            // their average); PSDs are interpolated by `psd_between`.
            Spectrum::Measured(m) if m.metric == Metric::Psd => {
                psd_between(&m.frequency_hz, &m.value_si, f)
            }
            Spectrum::Measured(m) => {
                let fs = &m.frequency_hz;
                fs.binary_search_by(|x| x.total_cmp(&f))
                    .ok()
                    .map(|i| m.value_si[i])
            }
        }
    }

    /// Samples on `frequency_hz` in `quantity` (and the metric the spectrum has; a sea state
    /// or vessel response is a PSD). `dof` selects the DOF of a vessel response.
    pub fn samples(
        &self,
        frequency_hz: &[f64],
        quantity: Option<Quantity>,
        dof: Option<usize>,
    ) -> Result<SampledSpectrum, SampleError> {
        let native = self.native();
        let to = Measure {
            quantity: quantity.unwrap_or(native.quantity),
            metric: native.metric,
        };
        if matches!(self, Spectrum::VesselResponse { .. }) {
            let d = dof.ok_or(SampleError::DofRequired)?;
            if d >= 3 && to.quantity != Quantity::Displacement {
                return Err(SampleError::RotationQuantity(DOF_NAMES[d]));
            }
        }
        let mut value = Vec::with_capacity(frequency_hz.len());
        // A vessel response interpolates only the requested DOF, with its heading bracket and
        // lever arm found once (not all six DOFs per frequency).
        let vessel = match (self, dof) {
            (
                Spectrum::VesselResponse {
                    rao,
                    heading_deg,
                    position_m,
                    ..
                },
                Some(d),
            ) => rao.dof_sampler(*heading_deg, *position_m, d),
            _ => None,
        };
        for &f in frequency_hz {
            let v = match self.native_at(f, vessel.as_ref()) {
                Some(x) => Some(convert(x, f, native, to)?),
                None => None,
            };
            value.push(v);
        }
        let rotation =
            matches!(self, Spectrum::VesselResponse { .. }) && dof.is_some_and(|d| d >= 3);
        Ok(SampledSpectrum {
            frequency_hz: frequency_hz.to_vec(),
            value,
            quantity: to.quantity,
            metric: to.metric,
            unit: si_unit(to, rotation).to_string(),
        })
    }

    /// Moments over `[min_hz, max_hz]` of the PSD in `quantity`, from `points` samples spaced
    /// linearly (a sea state's peak is narrow: 20,000 points over 0–2 Hz resolve σ = 0.07 at
    /// Tp = 20 s with 50 samples across it). Measured PSDs use their own samples.
    pub fn statistics(
        &self,
        min_hz: f64,
        max_hz: f64,
        quantity: Option<Quantity>,
        dof: Option<usize>,
        points: usize,
    ) -> Result<Moments, SampleError> {
        if let Spectrum::Measured(m) = self {
            if m.metric != Metric::Psd {
                return Err(SampleError::Convert(ConvertError::LineVsDensity));
            }
            let s = self.samples(&m.frequency_hz, quantity, dof)?;
            let v: Vec<f64> = s.value.iter().map(|x| x.unwrap_or(0.0)).collect();
            return Ok(moments(&m.frequency_hz, &v, min_hz, max_hz));
        }
        let n = points.max(2);
        let f: Vec<f64> = (0..n)
            .map(|i| min_hz + (max_hz - min_hz) * i as f64 / (n - 1) as f64)
            .collect();
        let s = self.samples(&f, quantity, dof)?;
        let v: Vec<f64> = s.value.iter().map(|x| x.unwrap_or(0.0)).collect();
        Ok(moments(&f, &v, min_hz, max_hz))
    }
}

/// SI unit of a measure (translations; `rad` for rotations).
pub fn si_unit(m: Measure, rotation: bool) -> &'static str {
    use Metric::*;
    use Quantity::*;
    match (rotation, m.quantity, m.metric) {
        (true, _, Psd) => "rad^2/Hz",
        (true, _, _) => "rad",
        (_, Displacement, Psd) => "m^2/Hz",
        (_, Velocity, Psd) => "(m/s)^2/Hz",
        (_, Acceleration, Psd) => "(m/s^2)^2/Hz",
        (_, Displacement, _) => "m",
        (_, Velocity, _) => "m/s",
        (_, Acceleration, _) => "m/s^2",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn sea_state_samples_and_conversion() {
        let s = Spectrum::from_json(
            &json!({"kind": "jonswap", "hs_m": 2.0, "tp_s": 10.0, "gamma": 3.3}),
            "",
        )
        .unwrap();
        let f = [0.05, 0.1, 0.2];
        let d = s.samples(&f, None, None).unwrap();
        assert_eq!(d.unit, "m^2/Hz");
        let Spectrum::Sea(sea) = &s else { panic!() };
        assert_eq!(d.value[1], Some(sea.s_hz(0.1)));
        let a = s.samples(&f, Some(Quantity::Acceleration), None).unwrap();
        let w = 2.0 * std::f64::consts::PI * 0.2;
        assert!((a.value[2].unwrap() - w.powi(4) * sea.s_hz(0.2)).abs() < 1e-15);
        let m = s.statistics(0.0, 2.0, None, None, 20_000).unwrap();
        assert!(
            (m.hs_m / 2.0 - (1.0f64 + 0.00242).sqrt()).abs() < 2e-4,
            "{}",
            m.hs_m
        );
    }

    #[test]
    fn bad_bodies_name_the_field() {
        let e = Spectrum::from_json(
            &json!({"kind": "jonswap", "hs_m": -1.0, "tp_s": 10.0, "gamma": 0.5}),
            "",
        )
        .unwrap_err();
        let p: Vec<&str> = e.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(p, vec!["/hs_m", "/gamma"]);
        let e = Spectrum::from_json(
            &json!({"kind": "jonswap", "hs_m": 1.0, "tp_s": 10.0, "hs": 2}),
            "",
        )
        .unwrap_err();
        assert_eq!(e.errors[0].pointer, "/hs");
        let e = Spectrum::from_json(&json!({"kind": "wind"}), "").unwrap_err();
        assert_eq!(e.errors[0].pointer, "/kind");
        let e = Spectrum::from_json(
            &json!({"kind": "measured", "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z", "frequency_hz": [2.0, 1.0], "value": [1.0, -1.0]}),
            "",
        )
        .unwrap_err();
        let p: Vec<&str> = e.errors.iter().map(|e| e.pointer.as_str()).collect();
        assert_eq!(p, vec!["/frequency_hz/1", "/value/1"]);
    }

    /// A measured rms velocity line converts to displacement at its own frequency; between
    /// lines there is nothing.
    #[test]
    fn measured_lines_are_not_interpolated() {
        let s = Spectrum::from_json(
            &json!({"kind": "measured", "quantity": "velocity", "metric": "rms", "unit": "mm/s", "direction": "z", "frequency_hz": [2.0, 4.0], "value": [6.0, 3.0]}),
            "",
        )
        .unwrap();
        let d = s
            .samples(&[2.0, 3.0], Some(Quantity::Displacement), None)
            .unwrap();
        let w = 2.0 * std::f64::consts::PI * 2.0;
        assert!((d.value[0].unwrap() - 6e-3 / w).abs() < 1e-15);
        assert_eq!(d.value[1], None);
        assert!(s.statistics(0.0, 10.0, None, None, 100).is_err());
    }
}
