//! Quantities, metrics and units of vibration data, and the conversions between them.
//!
//! A harmonic motion `x(t) = X sin ωt` has velocity amplitude `ωX` and acceleration amplitude
//! `ω²X` (ω = 2πf), and rms `X/√2`. A power spectral density converts with the square of those
//! factors: `S_v(f) = ω² S_x(f)`, `S_a(f) = ω⁴ S_x(f)`. A line (amplitude or rms at one
//! frequency) and a density (per Hz) are different things: converting one into the other
//! needs a bandwidth, so it is refused rather than guessed.

use std::f64::consts::{PI, SQRT_2};

use crate::STANDARD_GRAVITY_M_PER_S2;

/// What is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    Displacement,
    Velocity,
    Acceleration,
}

impl Quantity {
    /// Order of time derivative of displacement: 0, 1, 2.
    pub fn order(self) -> i32 {
        match self {
            Quantity::Displacement => 0,
            Quantity::Velocity => 1,
            Quantity::Acceleration => 2,
        }
    }
}

/// How it is expressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Peak (single) amplitude of a harmonic component.
    Amplitude,
    /// Root mean square of a harmonic component (amplitude/√2).
    Rms,
    /// Power spectral density, per Hz.
    Psd,
}

/// A quantity in a metric: what a number means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Measure {
    pub quantity: Quantity,
    pub metric: Metric,
}

/// A unit as written by a user, understood.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub quantity: Quantity,
    /// Whether the unit is a density (`…²/Hz`).
    pub density: bool,
    /// Multiply a value in this unit by this to get SI (m, m/s, m/s², or their squares per Hz).
    pub to_si: f64,
}

/// Why a conversion cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConvertError {
    #[error("unknown unit `{0}`; expected one of m, mm, um, m/s, mm/s, m/s^2, mm/s^2, g, or a density such as (mm/s)^2/Hz")]
    UnknownUnit(String),
    #[error("unit `{unit}` is a {found}, but the metric `{metric}` needs a {needed}")]
    UnitMetric {
        unit: String,
        metric: &'static str,
        found: &'static str,
        needed: &'static str,
    },
    #[error("a line (amplitude or rms) and a density (per Hz) cannot be converted into each other without a bandwidth")]
    LineVsDensity,
    #[error("integrating to a lower quantity needs a frequency > 0 Hz")]
    ZeroFrequency,
}

impl Metric {
    pub fn as_str(self) -> &'static str {
        match self {
            Metric::Amplitude => "amplitude",
            Metric::Rms => "rms",
            Metric::Psd => "psd",
        }
    }
}

/// Parses a unit: `m`, `mm`, `um`/`µm`, `m/s`, `mm/s`, `m/s^2` (`m/s2`, `m/s²`), `mm/s^2`, `g`;
/// densities as `(u)^2/Hz`, `u^2/Hz`, `u2/Hz` or `u²/Hz` of any of those (`m^2/Hz`,
/// `(mm/s)^2/Hz`, `g^2/Hz`). Spaces are ignored.
pub fn parse_unit(text: &str) -> Result<Unit, ConvertError> {
    let t: String = text.chars().filter(|c| !c.is_whitespace()).collect();
    let unknown = || ConvertError::UnknownUnit(text.to_string());
    let (base, density) = match t.strip_suffix("/Hz") {
        Some(head) => {
            let head = head
                .strip_suffix("^2")
                .or_else(|| head.strip_suffix('²'))
                .or_else(|| head.strip_suffix('2'))
                .ok_or_else(unknown)?;
            let head = head
                .strip_prefix('(')
                .and_then(|h| h.strip_suffix(')'))
                .unwrap_or(head);
            (head.to_string(), true)
        }
        None => (t, false),
    };
    let (quantity, factor) = match base.as_str() {
        "m" => (Quantity::Displacement, 1.0),
        "mm" => (Quantity::Displacement, 1e-3),
        "um" | "µm" | "μm" => (Quantity::Displacement, 1e-6),
        "m/s" => (Quantity::Velocity, 1.0),
        "mm/s" => (Quantity::Velocity, 1e-3),
        "m/s^2" | "m/s2" | "m/s²" => (Quantity::Acceleration, 1.0),
        "mm/s^2" | "mm/s2" | "mm/s²" => (Quantity::Acceleration, 1e-3),
        "g" => (Quantity::Acceleration, STANDARD_GRAVITY_M_PER_S2),
        _ => return Err(unknown()),
    };
    Ok(Unit {
        quantity,
        density,
        to_si: if density { factor * factor } else { factor },
    })
}

impl Unit {
    /// Checks that the unit fits the metric (a density for `psd`, a line unit otherwise).
    pub fn check_metric(&self, text: &str, metric: Metric) -> Result<(), ConvertError> {
        let needs_density = metric == Metric::Psd;
        if self.density == needs_density {
            return Ok(());
        }
        let kind = |d: bool| if d { "density (per Hz)" } else { "line unit" };
        Err(ConvertError::UnitMetric {
            unit: text.to_string(),
            metric: metric.as_str(),
            found: kind(self.density),
            needed: kind(needs_density),
        })
    }
}

/// Converts an SI `value` at `f_hz` from one measure to another (same direction, harmonic
/// relation `d/dt = iω`, so magnitudes scale with `ω` per order, densities with `ω²`).
pub fn convert(value: f64, f_hz: f64, from: Measure, to: Measure) -> Result<f64, ConvertError> {
    let from_line = from.metric != Metric::Psd;
    let to_line = to.metric != Metric::Psd;
    if from_line != to_line {
        return Err(ConvertError::LineVsDensity);
    }
    let dn = to.quantity.order() - from.quantity.order();
    if dn < 0 && f_hz <= 0.0 {
        return Err(ConvertError::ZeroFrequency);
    }
    let omega = 2.0 * PI * f_hz;
    let per_order = if from_line { omega } else { omega * omega };
    let mut v = value * per_order.powi(dn);
    match (from.metric, to.metric) {
        (Metric::Amplitude, Metric::Rms) => v /= SQRT_2,
        (Metric::Rms, Metric::Amplitude) => v *= SQRT_2,
        _ => {}
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Vec<Measure> {
        use Metric::*;
        use Quantity::*;
        let q = [Displacement, Velocity, Acceleration];
        q.iter()
            .flat_map(|&quantity| [Amplitude, Rms, Psd].map(|metric| Measure { quantity, metric }))
            .collect()
    }

    /// Every allowed conversion and back returns the value to 1e-12 (relative).
    #[test]
    fn conversions_round_trip() {
        for &a in &all() {
            for &b in &all() {
                for f in [0.1, 1.0, 16.2, 80.0] {
                    let x = 3.7e-3;
                    match convert(x, f, a, b) {
                        Ok(y) => {
                            let back = convert(y, f, b, a).unwrap();
                            assert!((back / x - 1.0).abs() < 1e-12, "{a:?}→{b:?} at {f}");
                        }
                        Err(e) => assert_eq!(e, ConvertError::LineVsDensity),
                    }
                }
            }
        }
    }

    /// By hand: 1 mm amplitude at 10 Hz is 62.83 mm/s amplitude, 44.43 mm/s rms, 3.948 m/s²
    /// amplitude; a displacement PSD of 1e-8 m²/Hz is (2π·10)⁴·1e-8 (m/s²)²/Hz.
    #[test]
    fn conversions_by_hand() {
        use Metric::*;
        use Quantity::*;
        let m = |quantity, metric| Measure { quantity, metric };
        let w = 2.0 * PI * 10.0;
        let v = convert(1e-3, 10.0, m(Displacement, Amplitude), m(Velocity, Rms)).unwrap();
        assert!((v - w * 1e-3 / SQRT_2).abs() < 1e-15);
        let a = convert(
            1e-3,
            10.0,
            m(Displacement, Amplitude),
            m(Acceleration, Amplitude),
        );
        assert!((a.unwrap() - w * w * 1e-3).abs() < 1e-12);
        let s = convert(1e-8, 10.0, m(Displacement, Psd), m(Acceleration, Psd)).unwrap();
        assert!((s - w.powi(4) * 1e-8).abs() < 1e-12);
        assert_eq!(
            convert(1.0, 0.0, m(Velocity, Rms), m(Displacement, Rms)),
            Err(ConvertError::ZeroFrequency)
        );
    }

    #[test]
    fn units() {
        let u = parse_unit("mm/s").unwrap();
        assert_eq!(
            (u.quantity, u.density, u.to_si),
            (Quantity::Velocity, false, 1e-3)
        );
        let u = parse_unit("(mm/s)^2/Hz").unwrap();
        assert_eq!((u.quantity, u.density), (Quantity::Velocity, true));
        assert!((u.to_si - 1e-6).abs() < 1e-21);
        let u = parse_unit("g²/Hz").unwrap();
        assert!((u.to_si - 9.80665f64.powi(2)).abs() < 1e-12);
        assert_eq!(parse_unit("m/s²").unwrap().quantity, Quantity::Acceleration);
        assert!(matches!(
            parse_unit("inch"),
            Err(ConvertError::UnknownUnit(_))
        ));
        let u = parse_unit("mm/s").unwrap();
        assert!(u.check_metric("mm/s", Metric::Rms).is_ok());
        assert!(u.check_metric("mm/s", Metric::Psd).is_err());
    }
}
