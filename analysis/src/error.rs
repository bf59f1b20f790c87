//! Errors of the analysis layer.
//!
//! Bad input is an [`InputError`]: one or more [`FieldError`]s, each with a JSON pointer
//! (RFC 6901) into the submitted input and the rule it broke. The HTTP edge renders it as
//! RFC 9457 problem+json, the CLI prints the same on stderr; neither needs to re-parse text.

use serde::{Deserialize, Serialize};

/// One violated rule, located by a JSON pointer into the input (e.g. `/cabin/mounts/2/stiffness_n_per_m/0`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct FieldError {
    /// JSON pointer (RFC 6901) to the offending value; `""` is the whole input.
    pub pointer: String,
    /// The rule that was broken, in words an engineer reads.
    pub detail: String,
}

/// Input that cannot be analysed. Nothing was computed; nothing may be stored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid input: {}", .errors.iter().map(|e| format!("{}: {}", if e.pointer.is_empty() { "/" } else { &e.pointer }, e.detail)).collect::<Vec<_>>().join("; "))]
pub struct InputError {
    pub errors: Vec<FieldError>,
}

impl InputError {
    pub fn new(pointer: impl Into<String>, detail: impl Into<String>) -> Self {
        Self {
            errors: vec![FieldError {
                pointer: pointer.into(),
                detail: detail.into(),
            }],
        }
    }

    /// Renders the error as an RFC 9457 problem document (status 422) — the shape the
    /// server answers with and the CLI prints on stderr.
    pub fn to_problem_json(&self) -> serde_json::Value {
        let first = self.errors.first();
        serde_json::json!({
            "type": "https://deckvib.dev/problems/invalid-input",
            "title": "Invalid input",
            "status": 422,
            "detail": self.to_string(),
            "pointer": first.map(|e| e.pointer.clone()).unwrap_or_default(),
            "errors": self.errors,
        })
    }
}

/// Deserialises `T` from `value`, turning serde's message into a [`FieldError`] whose pointer
/// names the exact field (unknown field, wrong type, missing field). `base` is the pointer of
/// `value` inside the whole input.
pub fn from_value<T: serde::de::DeserializeOwned>(
    value: &serde_json::Value,
    base: &str,
) -> Result<T, InputError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let mut pointer = base.to_string();
        for seg in e.path().iter() {
            use serde_path_to_error::Segment;
            match seg {
                Segment::Seq { index } => pointer.push_str(&format!("/{index}")),
                Segment::Map { key } | Segment::Enum { variant: key } => {
                    pointer.push('/');
                    pointer.push_str(&key.replace('~', "~0").replace('/', "~1"));
                }
                Segment::Unknown => {}
            }
        }
        let msg = e.inner().to_string();
        // Make sure the pointer ends at the unknown or missing field itself (serde reports a
        // missing field at its parent object).
        if let Some(rest) = msg
            .strip_prefix("unknown field `")
            .or_else(|| msg.strip_prefix("missing field `"))
        {
            if let Some(name) = rest.split('`').next() {
                let seg = format!("/{}", name.replace('~', "~0").replace('/', "~1"));
                if !pointer.ends_with(&seg) {
                    pointer.push_str(&seg);
                }
            }
        }
        InputError::new(pointer, msg)
    })
}

/// Why an analysis produced no report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The input is wrong; retrying cannot help.
    #[error(transparent)]
    Invalid(#[from] InputError),
    /// The caller's [`crate::Control`] asked to stop.
    #[error("cancelled")]
    Cancelled,
}

/// Collects field errors so a whole spec is checked in one pass and every problem is named.
#[derive(Debug, Default)]
pub struct Errors(pub Vec<FieldError>);

impl Errors {
    pub fn push(&mut self, pointer: impl Into<String>, detail: impl Into<String>) {
        self.0.push(FieldError {
            pointer: pointer.into(),
            detail: detail.into(),
        });
    }

    /// Requires `x` finite (not NaN, not ±∞).
    pub fn finite(&mut self, pointer: &str, x: f64) -> bool {
        if x.is_finite() {
            true
        } else {
            self.push(pointer, "must be a finite number");
            false
        }
    }

    /// Requires `x` finite and > 0 (`"must be > 0"`); `false` when a rule was broken.
    pub fn positive(&mut self, pointer: &str, x: f64) -> bool {
        self.finite(pointer, x) && self.rule(pointer, x > 0.0, "must be > 0")
    }

    /// Requires `x` finite and ≥ 0 (`"must be ≥ 0"`); `false` when a rule was broken.
    pub fn non_negative(&mut self, pointer: &str, x: f64) -> bool {
        self.finite(pointer, x) && self.rule(pointer, x >= 0.0, "must be ≥ 0")
    }

    /// Records `detail` at `pointer` unless `ok`; returns `ok`.
    pub fn rule(&mut self, pointer: &str, ok: bool, detail: impl Into<String>) -> bool {
        if !ok {
            self.push(pointer, detail);
        }
        ok
    }

    pub fn into_result(self) -> Result<(), InputError> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(InputError { errors: self.0 })
        }
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}
