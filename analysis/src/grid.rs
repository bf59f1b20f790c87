//! Frequency grids: an explicit list, or `{start, stop, points, spacing: lin | log}`.

use serde::{Deserialize, Serialize};

use crate::error::{from_value, Errors, InputError};

/// Largest grid accepted: a transmissibility report stores 144 numbers per frequency, so
/// 20,000 points is already a ~60 MB report.
pub const MAX_POINTS: usize = 20_000;

/// Highest frequency accepted [Hz]. Deck vibration of a working vessel that matters for
/// comfort and for the mounts ends well below 1 kHz (ISO 6954 and ISO 2631 weight 0.5–80 Hz;
/// the thesis' sources end at blade-passing harmonics of tens of Hz): 10 kHz leaves two
/// decades of headroom for structure-borne noise studies and refuses absurd values (a
/// `1e308` would otherwise be accepted and printed in the summary with 309 digits).
pub const MAX_FREQUENCY_HZ: f64 = 10_000.0;

/// Grid spacing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    #[default]
    Log,
    Lin,
}

/// A grid as submitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(untagged)]
pub enum GridSpec {
    /// Explicit frequencies [Hz], each finite, ≥ 0 and ≤ 10 kHz, in the order given.
    List(Vec<f64>),
    /// `points` frequencies from `start` to `stop` (both included).
    Range(RangeSpec),
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct RangeSpec {
    /// First frequency [Hz].
    #[cfg_attr(feature = "openapi", schema(minimum = 0.0, maximum = 10000.0))]
    pub start: f64,
    /// Last frequency [Hz].
    #[cfg_attr(feature = "openapi", schema(minimum = 0.0, maximum = 10000.0))]
    pub stop: f64,
    /// Number of points (≥ 2, or 1 when start = stop).
    #[cfg_attr(feature = "openapi", schema(minimum = 1, maximum = 20000))]
    pub points: usize,
    /// `log` (default; needs start > 0) or `lin`.
    #[serde(default)]
    pub spacing: Spacing,
}

/// A validated frequency grid [Hz]: 1 to [`MAX_POINTS`] finite frequencies ≥ 0, in the order
/// given (a range ascends). Only [`FrequencyGrid::parse`] builds one.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyGrid(Vec<f64>);

impl FrequencyGrid {
    /// Parses and expands a grid; `pointer` names the field (e.g. `/frequencies_hz`).
    pub fn parse(value: &serde_json::Value, pointer: &str) -> Result<FrequencyGrid, InputError> {
        // Untagged enums lose serde's message; dispatch on the JSON shape so errors name the field.
        let spec = match value {
            serde_json::Value::Array(_) => GridSpec::List(from_value(value, pointer)?),
            serde_json::Value::Object(_) => GridSpec::Range(from_value(value, pointer)?),
            _ => {
                return Err(InputError::new(
                    pointer,
                    "must be a list of frequencies in Hz or {start, stop, points, spacing}",
                ))
            }
        };
        expand(&spec, pointer).map(FrequencyGrid)
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.0
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Always false: a grid has at least one frequency.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub fn into_vec(self) -> Vec<f64> {
        self.0
    }
}

/// [`FrequencyGrid::parse`] as a plain vector, for callers that keep a `Vec<f64>`.
pub fn parse(value: &serde_json::Value, pointer: &str) -> Result<Vec<f64>, InputError> {
    FrequencyGrid::parse(value, pointer).map(FrequencyGrid::into_vec)
}

const MAX_FREQUENCY_RULE: &str = "frequency must be ≤ 10000 Hz (MAX_FREQUENCY_HZ)";

/// Validates and expands a grid spec into frequencies [Hz].
pub fn expand(spec: &GridSpec, pointer: &str) -> Result<Vec<f64>, InputError> {
    let mut errs = Errors::default();
    match spec {
        GridSpec::List(f) => {
            if f.is_empty() {
                errs.push(pointer, "at least one frequency is required");
            }
            if f.len() > MAX_POINTS {
                errs.push(
                    pointer,
                    format!("at most {MAX_POINTS} frequencies ({} given)", f.len()),
                );
            }
            for (i, x) in f.iter().enumerate() {
                let q = format!("{pointer}/{i}");
                if errs.finite(&q, *x) {
                    errs.rule(&q, *x >= 0.0, "frequency must be ≥ 0 Hz");
                    errs.rule(&q, *x <= MAX_FREQUENCY_HZ, MAX_FREQUENCY_RULE);
                }
            }
            errs.into_result()?;
            Ok(f.clone())
        }
        GridSpec::Range(r) => {
            let (ps, pe, pn) = (
                format!("{pointer}/start"),
                format!("{pointer}/stop"),
                format!("{pointer}/points"),
            );
            let ok_s = errs.finite(&ps, r.start);
            let ok_e = errs.finite(&pe, r.stop);
            if ok_s {
                errs.rule(&ps, r.start >= 0.0, "frequency must be ≥ 0 Hz");
            }
            if ok_e {
                errs.rule(&pe, r.stop <= MAX_FREQUENCY_HZ, MAX_FREQUENCY_RULE);
            }
            if ok_s && ok_e && r.stop < r.start {
                errs.push(&pe, "stop must be ≥ start");
            }
            if r.spacing == Spacing::Log && ok_s && r.start <= 0.0 {
                errs.push(&ps, "log spacing needs start > 0 Hz");
            }
            if r.points == 0 || r.points > MAX_POINTS {
                errs.push(&pn, format!("points must be in 1..={MAX_POINTS}"));
            } else if r.points == 1 && r.start != r.stop {
                errs.push(
                    &pn,
                    "one point needs start = stop; use points ≥ 2 for a range",
                );
            }
            errs.into_result()?;
            let n = r.points;
            if n == 1 {
                return Ok(vec![r.start]);
            }
            let last = (n - 1) as f64;
            Ok((0..n)
                .map(|i| {
                    let t = i as f64 / last;
                    if i == n - 1 {
                        r.stop // exact end point, no rounding drift
                    } else {
                        match r.spacing {
                            Spacing::Lin => r.start + t * (r.stop - r.start),
                            Spacing::Log => r.start * (r.stop / r.start).powf(t),
                        }
                    }
                })
                .collect())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn log_grid_has_exact_ends_and_constant_ratio() {
        let f = parse(&json!({"start": 0.1, "stop": 100.0, "points": 4}), "/f").unwrap();
        assert_eq!(f.len(), 4);
        assert_eq!(f[0], 0.1);
        assert_eq!(f[3], 100.0);
        assert!((f[1] / f[0] - 10.0).abs() < 1e-12 && (f[2] / f[1] - 10.0).abs() < 1e-12);
    }

    #[test]
    fn lin_grid_and_list() {
        let f = parse(
            &json!({"start": 0.0, "stop": 2.0, "points": 3, "spacing": "lin"}),
            "/f",
        )
        .unwrap();
        assert_eq!(f, vec![0.0, 1.0, 2.0]);
        assert_eq!(parse(&json!([1.0, 3.0]), "/f").unwrap(), vec![1.0, 3.0]);
    }

    #[test]
    fn bad_grids_name_the_field() {
        let e = parse(&json!({"start": 0.0, "stop": 2.0, "points": 3}), "/f").unwrap_err();
        assert_eq!(e.errors[0].pointer, "/f/start");
        let e = parse(&json!([1.0, -2.0]), "/f").unwrap_err();
        assert_eq!(e.errors[0].pointer, "/f/1");
        let e = parse(
            &json!({"start": 1.0, "stop": 2.0, "points": 3, "spacing": "cubic"}),
            "/f",
        )
        .unwrap_err();
        assert_eq!(e.errors[0].pointer, "/f/spacing");
        let e = parse(&json!({"start": 1.0, "stop": 2.0, "pts": 3}), "/f").unwrap_err();
        assert_eq!(e.errors[0].pointer, "/f/pts");
        let e = parse(&json!("1 Hz"), "/f").unwrap_err();
        assert_eq!(e.errors[0].pointer, "/f");
    }
}
