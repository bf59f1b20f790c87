//! The report's input hash and the canonical JSON it is computed over. The typed report
//! itself is [`crate::run::Report`], assembled in one place by `run`.

use sha2::{Digest, Sha256};

/// Input hash: SHA-256 over `kind`, a newline and the canonical JSON of `input` (object keys
/// sorted, no whitespace). Independent of key order and formatting of the submitted JSON.
pub fn input_hash(kind: &str, input: &serde_json::Value) -> String {
    let mut canon = String::with_capacity(256);
    canonical_json(input, &mut canon);
    let mut h = Sha256::new();
    h.update(kind.as_bytes());
    h.update(b"\n");
    h.update(canon.as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// Writes `v` with object keys sorted (byte order) and no insignificant whitespace.
pub fn canonical_json(v: &serde_json::Value, out: &mut String) {
    use serde_json::Value;
    match v {
        Value::Object(map) => {
            let mut keys: Vec<&String> = map.keys().collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&Value::String((*k).clone()).to_string());
                out.push(':');
                canonical_json(&map[*k], out);
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (i, x) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical_json(x, out);
            }
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_ignores_key_order_and_whitespace() {
        let a: serde_json::Value =
            serde_json::from_str(r#"{"b": 1, "a": [1, {"y":2,"x":3}]}"#).unwrap();
        let b: serde_json::Value =
            serde_json::from_str(r#"{"a":[1,{"x":3,"y":2}],"b":1}"#).unwrap();
        assert_eq!(input_hash("modal", &a), input_hash("modal", &b));
        assert_ne!(input_hash("modal", &a), input_hash("transmissibility", &a));
        assert_eq!(input_hash("modal", &a).len(), 64);
    }
}
