//! Which part of each comfort standard's range the inputs with a known level cover: a
//! comfort value is "assessed" only over the whole range, so an RAO table that ends at
//! 0.5 Hz no longer gives "ISO 6954 assessed, 0.00 mm/s".

use serde::{Deserialize, Serialize};

use super::{DeckInput, ISO2631_RANGE_HZ, ISO6954_RANGE_HZ};

/// How far a comfort value is assessed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Assessment {
    /// The inputs with a level cover the whole evaluation range.
    Assessed,
    /// They cover part of it: the value is a lower bound (`uncovered_hz` is unknown).
    PartiallyAssessed,
    /// None reaches it: the value is 0 and means "not assessed".
    NotAssessed,
}

/// The part of an evaluation range one input covers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct InputCoverage {
    pub input: String,
    /// `[lo, hi]` [Hz]: a broadband input's defined range, a tonal band's speed range (a
    /// measured line: one frequency), inside the evaluation range.
    pub covered_hz: [f64; 2],
}

/// One standard's evaluation range and what covers it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Coverage {
    pub range_hz: [f64; 2],
    pub assessment: Assessment,
    /// The inputs with a known level that reach the range.
    pub inputs: Vec<InputCoverage>,
    /// Their union, and the rest of the range (where no level is known) [Hz].
    pub covered_hz: Vec<[f64; 2]>,
    pub uncovered_hz: Vec<[f64; 2]>,
}

/// ISO 6954:2000 (1–80 Hz) and ISO 2631-1 (0.5–80 Hz) coverage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ComfortCoverage {
    pub iso6954: Coverage,
    pub iso2631: Coverage,
}

/// The coverage of both standards by `inputs`.
pub fn of(inputs: &[DeckInput]) -> ComfortCoverage {
    ComfortCoverage {
        iso6954: coverage(inputs, ISO6954_RANGE_HZ),
        iso2631: coverage(inputs, ISO2631_RANGE_HZ),
    }
}

fn coverage(inputs: &[DeckInput], (lo, hi): (f64, f64)) -> Coverage {
    let mut covered: Vec<InputCoverage> = Vec::new();
    for i in inputs {
        let (label, [a, b]) = match i {
            DeckInput::Tonal {
                label,
                band,
                level: Some(_),
                ..
            } => (label, [band.min_hz, band.max_hz]),
            DeckInput::Tonal { .. } => continue,
            DeckInput::Broadband {
                label, range_hz, ..
            } => (label, *range_hz),
        };
        let (a, b) = (a.max(lo), b.min(hi));
        if a <= b {
            covered.push(InputCoverage {
                input: label.clone(),
                covered_hz: [a, b],
            });
        }
    }
    let mut iv: Vec<[f64; 2]> = covered.iter().map(|c| c.covered_hz).collect();
    iv.sort_by(|x, y| x[0].total_cmp(&y[0]));
    let mut union: Vec<[f64; 2]> = Vec::new();
    for [a, b] in iv {
        match union.last_mut() {
            Some(last) if a <= last[1] => last[1] = last[1].max(b),
            _ => union.push([a, b]),
        }
    }
    let mut uncovered = Vec::new();
    let mut from = lo;
    for [a, b] in &union {
        if *a > from {
            uncovered.push([from, *a]);
        }
        from = from.max(*b);
    }
    if from < hi {
        uncovered.push([from, hi]);
    }
    let assessment = if union.is_empty() {
        Assessment::NotAssessed
    } else if uncovered.is_empty() {
        Assessment::Assessed
    } else {
        Assessment::PartiallyAssessed
    };
    Coverage {
        range_hz: [lo, hi],
        assessment,
        inputs: covered,
        covered_hz: union,
        uncovered_hz: uncovered,
    }
}
