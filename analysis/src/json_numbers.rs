//! The report's big arrays of numbers (H and G per frequency, the named points) written as
//! JSON text by hand, byte for byte what serde_json writes for them, and handed to the
//! serializer as one raw fragment.
//!
//! Why: a 1,000-frequency transmissibility report holds 216,000 numbers; through serde's data
//! model each costs a `serialize_f64`, a separator and a write into the output, which made
//! serialising `result` most of the report's 5 ms budget. Here each number is formatted with
//! the formatter serde_json itself uses (`zmij`, shortest round-trip, the same crate and
//! version) straight into one buffer, and a series' magnitude and phase are written side by
//! side (`rayon::join`: on the worker's pool, in parallel; on one thread, in turn).
//!
//! The text is emitted through the two calls serde_json's own `RawValue` makes (a struct named
//! with its private token, one field of the same name holding the text):
//! - serde_json's writer (`to_vec`, `to_string`, `to_writer`: the worker stores reports this
//!   way) copies the text verbatim (the `raw_value` feature, enabled in analysis/Cargo.toml);
//! - serde_json's `Value` serializer (`to_value`: the CLI, `KindResult::to_value`) parses it
//!   back, exactly (`float_roundtrip`), into the `Value` the derived code would have built.
//!
//! `RawValue::from_string` is not used because it re-parses the text to validate it, which
//! costs about what the hand-written writer saves. Reports are serialised only with
//! serde_json; `analysis/tests/report_bytes.rs` pins the bytes and the `Value` against the
//! derived serialisation, so a serde_json that renamed its token fails there, not silently.

use serde::ser::{Serialize, SerializeStruct, Serializer};

/// serde_json's token for a raw JSON fragment (`serde_json::raw::TOKEN`, not exported).
const RAW_VALUE_TOKEN: &str = "$serde_json::private::RawValue";

/// Upper bound of the bytes of one number as serde_json writes it (`-1.2345678901234567e-308`
/// is 24) plus its separator: the buffer is sized once from it.
const MAX_NUMBER_BYTES: usize = 25;

/// Appends `x` as serde_json writes an `f64`: `null` if it is not finite, else the shortest
/// text that reads back to the same value.
#[inline]
fn push_f64(out: &mut String, fmt: &mut zmij::Buffer, x: f64) {
    if x.is_finite() {
        out.push_str(fmt.format_finite(x));
    } else {
        out.push_str("null");
    }
}

/// Appends `rows` as serde_json writes a `Vec<Option<[[f64; C]; R]>>`: `[` rows `]`, each
/// row `null` or `[[…],…]`, no whitespace.
pub fn write_matrices<const R: usize, const C: usize>(
    out: &mut String,
    rows: &[Option<[[f64; C]; R]>],
) {
    out.reserve(2 + rows.len() * (R * C * MAX_NUMBER_BYTES + 2 * R + 2));
    let mut fmt = zmij::Buffer::new();
    out.push('[');
    for (k, row) in rows.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        match row {
            None => out.push_str("null"),
            Some(m) => {
                out.push('[');
                for (i, line) in m.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    out.push('[');
                    for (j, x) in line.iter().enumerate() {
                        if j > 0 {
                            out.push(',');
                        }
                        push_f64(out, &mut fmt, *x);
                    }
                    out.push(']');
                }
                out.push(']');
            }
        }
    }
    out.push(']');
}

/// The JSON text of `rows` (see [`write_matrices`]).
pub fn matrices_text<const R: usize, const C: usize>(rows: &[Option<[[f64; C]; R]>]) -> String {
    let mut out = String::new();
    write_matrices(&mut out, rows);
    out
}

/// Already written JSON text, emitted as it is (see the module documentation for how).
pub struct Raw<'a>(pub &'a str);

impl Serialize for Raw<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut s = serializer.serialize_struct(RAW_VALUE_TOKEN, 1)?;
        s.serialize_field(RAW_VALUE_TOKEN, self.0)?;
        s.end()
    }
}

/// The text of a magnitude and a phase array, written side by side: the two halves of a
/// series are independent, and in a 1,000-frequency report each is ~1 MB of numbers, so on
/// a pool with two threads (the worker's) they are written at once (on one thread in turn).
pub fn matrices_text_pair<const R: usize, const C: usize>(
    a: &[Option<[[f64; C]; R]>],
    b: &[Option<[[f64; C]; R]>],
) -> (String, String) {
    rayon::join(|| matrices_text(a), || matrices_text(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_as_serde_json_writes_them() {
        let rows: Vec<Option<[[f64; 2]; 1]>> = vec![
            Some([[1.0, -0.0]]),
            None,
            Some([[f64::NAN, 0.1 + 0.2]]),
            Some([[1e300, -5e-324]]),
            Some([[f64::INFINITY, 123456789.0]]),
        ];
        let text = matrices_text(&rows);
        assert_eq!(text, serde_json::to_string(&rows).unwrap());
        assert_eq!(serde_json::to_string(&Raw(&text)).unwrap(), text);
        assert_eq!(matrices_text::<1, 2>(&[]), "[]");
    }
}
