//! One entry point for every analysis kind: `run(kind, input, control) -> Report`.
//! The CLI (`deckvib-worker analyze`) and the job queue both call exactly this.
//!
//! The `validate`, `run` and `run_json` arms are generated from the registry
//! ([`for_each_kind!`](crate::for_each_kind)), so every kind has each of them.

use serde::Serialize;
use serde_json::Value;

use crate::kinds::{self, parse_input, Presentation, Registered};
use crate::plot::Plot;
use crate::{AnalysisError, Control, InputError};

pub use crate::kinds::{Kind, KindResult};

/// A finished analysis: what the queue stores and `GET /jobs/{id}/report` returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Report {
    /// Analysis kind, e.g. `modal`.
    pub kind: Kind,
    /// SHA-256 (hex) of the kind and the canonical JSON of the input: equal inputs, equal hash.
    pub input_hash: String,
    /// One paragraph an engineer reads first.
    pub summary: String,
    /// The kind's numbers; which ones `kind` says (the OpenAPI document names each kind's
    /// result in its own report schema).
    #[cfg_attr(feature = "openapi", schema(value_type = Object))]
    pub result: KindResult,
    /// Vega-Lite v5 specifications with their data inline.
    pub plots: Vec<Plot>,
    /// What the numbers depend on: non-convergence, extrapolated mount data, coupling…
    pub warnings: Vec<String>,
}

/// The one place a report gets its `kind` and `input_hash`.
fn assemble(kind: Kind, input: &Value, p: Presentation, result: KindResult) -> Report {
    Report {
        kind,
        input_hash: crate::report::input_hash(kind.as_str(), input),
        summary: p.summary,
        result,
        plots: p.plots,
        warnings: p.warnings,
    }
}

/// Parse, compute, present: every trait kind runs through here.
fn run_kind<K: Registered>(
    input: &Value,
    ctl: &dyn Control,
    wrap: impl FnOnce(K::Result) -> KindResult,
) -> Result<Report, AnalysisError> {
    let parsed = parse_input::<K>(input)?;
    let output = K::compute(&parsed, ctl)?;
    let presentation = K::present(&parsed, &output);
    Ok(assemble(K::KIND, input, presentation, wrap(output.into())))
}

/// A finished analysis as the queue stores it: the report's JSON text and its input hash.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportJson {
    pub input_hash: String,
    /// Exactly `serde_json::to_string` of the [`Report`] that [`run`] gives.
    pub json: String,
}

/// Presents a computed analysis and writes its report's JSON: the same text as
/// `serde_json::to_string` of [`run`]'s [`Report`], byte for byte, but faster where a second
/// core is free: the kind's `result` — most of the bytes (a 1,000-frequency transmissibility
/// report holds 216,000 numbers there, ~85 % of the serialisation time) — is serialised on
/// another rayon thread while the summary, warnings and plots are built and written. With one
/// thread (a rayon pool of one, as a one-slot worker has) the two halves run one after the
/// other, as before.
pub fn present_to_json<K: Registered>(
    raw_input: &Value,
    parsed: &K::Input,
    output: &K::Output,
) -> ReportJson {
    let present = || {
        let p = K::present(parsed, output);
        let input_hash = crate::report::input_hash(K::KIND.as_str(), raw_input);
        let parts = head_and_tail(K::KIND, &input_hash, &p);
        (input_hash, parts)
    };
    let ((input_hash, (head, tail)), result) = if K::PRESENT_IN_PARALLEL {
        rayon::join(present, || K::result_json(output))
    } else {
        (present(), K::result_json(output))
    };
    let mut json = head;
    json.reserve_exact(result.len() + tail.len());
    json.extend_from_slice(&result);
    json.extend_from_slice(&tail);
    ReportJson {
        input_hash,
        // serde_json writes UTF-8 only, and each part is whole values and punctuation.
        json: String::from_utf8(json).expect("serde_json writes UTF-8"),
    }
}

/// The report's JSON before `result` (`{"kind":…,"input_hash":…,"summary":…,"result":`) and
/// after it (`,"plots":[…],"warnings":[…]}`), in [`Report`]'s field order as its derived
/// `Serialize` writes them (compact). A test holds this writer to the derived one's bytes.
fn head_and_tail(kind: Kind, input_hash: &str, p: &Presentation) -> (Vec<u8>, Vec<u8>) {
    use kinds::put_json as put;
    let mut head = Vec::with_capacity(256 + p.summary.len());
    head.extend_from_slice(b"{\"kind\":");
    put(&mut head, &kind);
    head.extend_from_slice(b",\"input_hash\":");
    put(&mut head, input_hash);
    head.extend_from_slice(b",\"summary\":");
    put(&mut head, &p.summary);
    head.extend_from_slice(b",\"result\":");
    let mut tail = Vec::with_capacity(1 << 16);
    tail.extend_from_slice(b",\"plots\":");
    put(&mut tail, &p.plots);
    tail.extend_from_slice(b",\"warnings\":");
    put(&mut tail, &p.warnings);
    tail.push(b'}');
    (head, tail)
}

/// Parse, compute, and write the report's JSON ([`present_to_json`]).
fn run_kind_json<K: Registered>(
    input: &Value,
    ctl: &dyn Control,
) -> Result<ReportJson, AnalysisError> {
    let parsed = parse_input::<K>(input)?;
    let output = K::compute(&parsed, ctl)?;
    Ok(present_to_json::<K>(input, &parsed, &output))
}

/// The per-kind arms of [`validate`], [`run`] and [`run_json`], from the registry.
macro_rules! dispatch {
    ( $( $variant:ident = $name:literal => $k:path, )* ) => {
        /// Checks `input` for `kind` without computing anything (the kind's `parse` only):
        /// what the service calls before it stores a job, so bad input is a 4xx and nothing
        /// is written.
        pub fn validate(kind: Kind, input: &Value) -> Result<(), InputError> {
            match kind {
                $( Kind::$variant => parse_input::<$k>(input).map(|_| ()), )*
            }
        }

        /// Runs one analysis. Pure: the same `(kind, input)` gives the same report, bit for
        /// bit.
        pub fn run(kind: Kind, input: &Value, ctl: &dyn Control) -> Result<Report, AnalysisError> {
            match kind {
                $( Kind::$variant => run_kind::<$k>(input, ctl, KindResult::$variant), )*
            }
        }

        /// [`run`], with the report written as JSON ([`present_to_json`]): what the queue
        /// stores, the same text as `serde_json::to_string(&run(..)?)`.
        pub fn run_json(
            kind: Kind,
            input: &Value,
            ctl: &dyn Control,
        ) -> Result<ReportJson, AnalysisError> {
            match kind {
                $( Kind::$variant => run_kind_json::<$k>(input, ctl), )*
            }
        }
    };
}

crate::for_each_kind!(dispatch);

/// The stored report with its result typed; `kind` and `plots` are skipped (serde ignores
/// unknown fields without building them).
struct Stored {
    input_hash: String,
    summary: String,
    warnings: Vec<String>,
    result: KindResult,
}

impl Report {
    /// The typed report from its stored JSON text (`GET …/report`'s body), the inverse of
    /// [`run_json`] but for `plots`, which stay empty (the printable page draws its own from
    /// the numbers). One pass reads the kind, one the typed result, never through a
    /// `serde_json::Value` tree (for a 1,000-frequency transmissibility report, 3.6 MB of
    /// JSON, the tree costs most of the time).
    pub fn from_stored(s: &str) -> Result<Report, String> {
        #[derive(serde::Deserialize)]
        struct Head {
            kind: Kind,
        }
        let kind = serde_json::from_str::<Head>(s)
            .map_err(|e| format!("the stored report does not read back: {e}"))?
            .kind;
        let st = stored_seed(kind, s).map_err(|e| {
            format!(
                "the stored {} result does not read back: {e}",
                kind.as_str()
            )
        })?;
        Ok(Report {
            kind,
            input_hash: st.input_hash,
            summary: st.summary,
            result: st.result,
            plots: Vec::new(),
            warnings: st.warnings,
        })
    }
}

/// Reads a stored report whose kind is known: its `result` as that kind's type.
fn stored_seed(kind: Kind, s: &str) -> Result<Stored, serde_json::Error> {
    use serde::de::{DeserializeSeed, IgnoredAny, MapAccess, Visitor};
    struct Seed(Kind);
    struct ResultSeed(Kind);
    impl<'de> DeserializeSeed<'de> for ResultSeed {
        type Value = KindResult;
        fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<KindResult, D::Error> {
            KindResult::deserialize_as(self.0, d)
        }
    }
    impl<'de> Visitor<'de> for Seed {
        type Value = Stored;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a report object")
        }
        fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Stored, A::Error> {
            let (mut input_hash, mut summary, mut warnings, mut result) =
                (None, None, Vec::new(), None);
            while let Some(key) = m.next_key::<std::borrow::Cow<'de, str>>()? {
                match key.as_ref() {
                    "input_hash" => input_hash = Some(m.next_value()?),
                    "summary" => summary = Some(m.next_value()?),
                    "warnings" => warnings = m.next_value()?,
                    "result" => result = Some(m.next_value_seed(ResultSeed(self.0))?),
                    _ => {
                        m.next_value::<IgnoredAny>()?;
                    }
                }
            }
            use serde::de::Error;
            Ok(Stored {
                input_hash: input_hash.ok_or_else(|| A::Error::missing_field("input_hash"))?,
                summary: summary.ok_or_else(|| A::Error::missing_field("summary"))?,
                warnings,
                result: result.ok_or_else(|| A::Error::missing_field("result"))?,
            })
        }
    }
    impl<'de> DeserializeSeed<'de> for Seed {
        type Value = Stored;
        fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> Result<Stored, D::Error> {
            d.deserialize_map(self)
        }
    }
    let mut de = serde_json::Deserializer::from_str(s);
    let st = Seed(kind).deserialize(&mut de)?;
    de.end()?;
    Ok(st)
}
