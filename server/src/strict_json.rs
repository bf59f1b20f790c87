//! JSON text to `serde_json::Value`, refusing duplicate object keys.
//!
//! `serde_json::Value` keeps the last of two equal keys, so `{"mass_kg": -5, "mass_kg": 12000}`
//! would be stored as 12000 while another reader of the same text (a proxy, a log, a client
//! library) may take -5: the body would mean two things. RFC 8259 leaves duplicates
//! undefined; here they are a 400 naming the key and where it is. serde_json has no option
//! for this, hence this visitor (the same values `Value`'s own visitor builds, one pass).

use std::cell::RefCell;
use std::fmt;

use serde::de::{DeserializeSeed, Error as _, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

/// Why a body is not accepted.
#[derive(Debug)]
pub enum StrictError {
    /// A key appears twice in the object at `pointer`.
    Duplicate { pointer: String, key: String },
    /// Not JSON (serde_json's message, with its line and column).
    Syntax(serde_json::Error),
}

/// Parses `bytes` as one JSON value with no duplicate key in any object.
pub fn from_slice(bytes: &[u8]) -> Result<Value, StrictError> {
    let dup = RefCell::new(None);
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let parsed = Seed {
        pointer: "",
        dup: &dup,
    }
    .deserialize(&mut de)
    .and_then(|v| de.end().map(|()| v));
    match (parsed, dup.into_inner()) {
        (Ok(v), _) => Ok(v),
        (Err(_), Some((pointer, key))) => Err(StrictError::Duplicate { pointer, key }),
        (Err(e), None) => Err(StrictError::Syntax(e)),
    }
}

/// One value at `pointer`; the first duplicate found is written to `dup`.
#[derive(Clone, Copy)]
struct Seed<'a> {
    pointer: &'a str,
    dup: &'a RefCell<Option<(String, String)>>,
}

/// RFC 6901 escaping of one reference token.
fn token(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

impl<'de> DeserializeSeed<'de> for Seed<'_> {
    type Value = Value;
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Seed<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(v.into())
    }
    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(v.into())
    }
    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        Ok(serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number))
    }
    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }
    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut out = Vec::new();
        loop {
            let pointer = format!("{}/{}", self.pointer, out.len());
            let seed = Seed {
                pointer: &pointer,
                dup: self.dup,
            };
            match seq.next_element_seed(seed)? {
                Some(v) => out.push(v),
                None => return Ok(Value::Array(out)),
            }
        }
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                *self.dup.borrow_mut() = Some((self.pointer.to_string(), key.clone()));
                return Err(A::Error::custom(format!("duplicate key `{key}`")));
            }
            let pointer = format!("{}/{}", self.pointer, token(&key));
            let v = map.next_value_seed(Seed {
                pointer: &pointer,
                dup: self.dup,
            })?;
            out.insert(key, v);
        }
        Ok(Value::Object(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_those_serde_json_makes() {
        for text in [
            r#"{"a": 1, "b": [1.5, -2, 1e300, "x", null, true, {"c": {}}], "d": 18446744073709551615}"#,
            "0.1",
            r#""é\u00e9""#,
            "[]",
            r#"{"mass_kg": 4000.000000000001}"#,
        ] {
            let want: Value = serde_json::from_str(text).unwrap();
            assert_eq!(from_slice(text.as_bytes()).unwrap(), want, "{text}");
        }
    }

    #[test]
    fn a_duplicate_key_is_named_with_the_object_it_is_in() {
        let e = from_slice(br#"{"mass_kg": -5, "mass_kg": 12000}"#).unwrap_err();
        assert!(
            matches!(e, StrictError::Duplicate { ref pointer, ref key } if pointer.is_empty() && key == "mass_kg"),
            "{e:?}"
        );
        let e =
            from_slice(br#"{"input": {"mounts": [{"n": 1}, {"a/b": 1, "a/b": 2}]}}"#).unwrap_err();
        assert!(
            matches!(e, StrictError::Duplicate { ref pointer, ref key } if pointer == "/input/mounts/1" && key == "a/b"),
            "{e:?}"
        );
        // The same key in two objects is no duplicate; trailing text is a syntax error.
        assert!(from_slice(br#"[{"a": 1}, {"a": 2}]"#).is_ok());
        assert!(matches!(
            from_slice(br#"{"a": 1} x"#),
            Err(StrictError::Syntax(_))
        ));
    }
}
