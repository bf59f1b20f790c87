//! The last pass over the generated OpenAPI document, so that it says what the server
//! enforces in the shapes generated clients and schema-driven testers understand.
//!
//! utoipa derives the component schemas from the Rust types; a few facts it cannot express
//! are added here, on the JSON of the document, each by one function:
//!
//! - [`tagged_unions`]: an internally tagged enum (`#[serde(tag = "status")]`) becomes a
//!   `oneOf` of named components with a `discriminator` (utoipa inlines the variants, and a
//!   client generator then names them `…Type0`, `…Type1`, …);
//! - [`typed_jobs`]: `JobRequest` is a `oneOf` over the kinds this build runs, discriminated
//!   on `kind`, each with its input schema; `Report` likewise, with `result` the kind's
//!   result; each kind's names, schemas and example generated from the registry;
//! - [`tuples`]: a Rust tuple's `prefixItems` with `items: false` (valid 3.1, but not read by
//!   common generators) gets `minItems`/`maxItems` and an `items` union;
//! - [`flatten_all_of`]: a `#[serde(flatten)]` struct's `allOf` becomes one object (the
//!   flattened part's `additionalProperties: false` made every body invalid);
//! - [`untagged_any_of`]: an untagged enum (`#[serde(untagged)]`) is an `anyOf`: serde takes
//!   the first variant that fits, and the variants may overlap (a CSV problem is also a
//!   problem), which `oneOf` forbids;
//! - [`links`]: the response links of the flows (created cabin → job by `cabin_id` → report).

use serde_json::{json, Map, Value};

use analysis::{AnalysisKind, Kind, Reference};
use utoipa::openapi::{Components, RefOr, Schema};
use utoipa::ToSchema;

const REF: &str = "#/components/schemas/";

/// Applies every pass, in order.
pub fn finish(mut doc: Value) -> Value {
    if let Some(schemas) = doc
        .pointer_mut("/components/schemas")
        .and_then(Value::as_object_mut)
    {
        tagged_unions(schemas);
        typed_jobs(schemas);
        tuples_in(schemas);
        grid_bounds(schemas);
        flatten_all_of(schemas);
        cabin_bounds(schemas);
        for v in schemas.values_mut() {
            nullable_descriptions(v);
        }
        for v in schemas.values_mut() {
            untagged_any_of(v);
        }
    }
    links(&mut doc);
    security(&mut doc);
    doc
}

/// The roles of [`crate::auth::ROUTES`] on every operation: a bearer `securitySchemes` entry,
/// `security` naming the admitted roles (OpenAPI 3.1 lets a non-OAuth requirement list role
/// names), the roles in the description, and the 401/403 answers.
fn security(doc: &mut Value) {
    if let Some(components) = doc.get_mut("components").and_then(Value::as_object_mut) {
        components.insert(
            "securitySchemes".into(),
            json!({"api_key": {
                "type": "http",
                "scheme": "bearer",
                "bearerFormat": "dvk_<key id>_<secret>",
                "description": "An API key (`POST /api/v1/keys` or `deckvib-server keys create`), \
                    each for a role within an organisation: admin (keys and organisations, and \
                    everything an engineer may do), engineer (reads and writes everything of the \
                    yard), supplier (its own cabins and jobs, and the vessels and spectra shared \
                    with its organisation; another organisation's ids answer 404). A server \
                    bound to loopback with no keys serves requests without a key as the local \
                    engineer."
            }}),
        );
    }
    let problem = json!({"description": "", "content": {"application/problem+json": {
        "schema": {"$ref": "#/components/schemas/Problem"}}}});
    let Some(paths) = doc.get_mut("paths").and_then(Value::as_object_mut) else {
        return;
    };
    for (path, item) in paths.iter_mut() {
        let Some(item) = item.as_object_mut() else {
            continue;
        };
        for (method, op) in item.iter_mut() {
            let Some(op) = op.as_object_mut() else {
                continue;
            };
            let Some(roles) = crate::auth::roles_for(&method.to_uppercase(), path) else {
                continue;
            };
            if roles.is_empty() {
                op.insert("security".into(), json!([]));
                continue;
            }
            let names: Vec<&str> = roles.iter().map(|r| r.as_str()).collect();
            op.insert("security".into(), json!([{"api_key": names}]));
            let line = format!("Roles: {}.", names.join(", "));
            let text = match op.get("description").and_then(Value::as_str) {
                Some(d) if !d.is_empty() => format!("{d}\n\n{line}"),
                _ => line,
            };
            op.insert("description".into(), Value::String(text));
            if let Some(responses) = op.get_mut("responses").and_then(Value::as_object_mut) {
                let mut unauthorized = problem.clone();
                unauthorized["description"] = json!(
                    "No valid API key (a revoked or unknown key, or none where keys are required)"
                );
                responses.insert("401".into(), unauthorized);
                if names.len() < 3 {
                    let mut forbidden = problem.clone();
                    forbidden["description"] =
                        json!(format!("The key's role is not {}", names.join(" or ")));
                    responses.insert("403".into(), forbidden);
                }
            }
        }
    }
}

/// `snake_case` → `PascalCase` (`stroke_exceeded` → `StrokeExceeded`).
fn pascal(s: &str) -> String {
    s.split(['_', '-', ' '])
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut c = w.chars();
            match c.next() {
                Some(f) => f.to_uppercase().chain(c).collect::<String>(),
                None => String::new(),
            }
        })
        .collect()
}

/// The tag of an internally tagged `oneOf`: a property that every member (an inline object)
/// requires with exactly one string value. Returns the property and each member's value.
fn union_tag(members: &[Value]) -> Option<(String, Vec<String>)> {
    let first = members.first()?.get("properties")?.as_object()?;
    'candidates: for name in first.keys() {
        let mut values = Vec::with_capacity(members.len());
        for m in members {
            if m.get("type") != Some(&json!("object")) {
                return None;
            }
            let required = m
                .get("required")
                .and_then(Value::as_array)
                .is_some_and(|r| r.iter().any(|x| x == name));
            let single = m
                .pointer(&format!("/properties/{name}/enum"))
                .and_then(Value::as_array)
                .filter(|e| e.len() == 1)
                .and_then(|e| e[0].as_str());
            match single {
                Some(v) if required => values.push(v.to_string()),
                _ => continue 'candidates,
            }
        }
        return Some((name.clone(), values));
    }
    None
}

/// Every component that is an internally tagged union: each variant becomes the component
/// `{Name}{Variant}` (its tag a `const`) and the union a `oneOf` of references with a
/// `discriminator` whose mapping names each value's component.
pub fn tagged_unions(schemas: &mut Map<String, Value>) {
    let names: Vec<String> = schemas.keys().cloned().collect();
    for name in names {
        let Some(members) = schemas[&name].get("oneOf").and_then(Value::as_array) else {
            continue;
        };
        let Some((tag, values)) = union_tag(members) else {
            continue;
        };
        let members = members.clone();
        let mut refs = Vec::new();
        let mut mapping = Map::new();
        for (mut m, value) in members.into_iter().zip(values) {
            let variant = format!("{name}{}", pascal(&value));
            if let Some(p) = m.pointer_mut(&format!("/properties/{tag}")) {
                *p = json!({"type": "string", "const": value});
            }
            m.as_object_mut()
                .map(|o| o.insert("title".into(), json!(variant)));
            let r = format!("{REF}{variant}");
            refs.push(json!({"$ref": r}));
            mapping.insert(value, json!(r));
            schemas.insert(variant, m);
        }
        let union = schemas.get_mut(&name).and_then(Value::as_object_mut);
        if let Some(u) = union {
            u.insert("oneOf".into(), Value::Array(refs));
            u.insert(
                "discriminator".into(),
                json!({"propertyName": tag, "mapping": mapping}),
            );
        }
    }
}

/// The component names of a kind: its job request, its input (the kind's request type) and
/// its report's result.
pub fn kind_schemas(kind: Kind) -> (String, String, String) {
    let (input, result) = kind_schema_names(kind);
    (
        format!("{}JobRequest", pascal(kind.as_str())),
        input,
        result,
    )
}

/// [`kind_schema_names`] and [`add_kind_schemas`], from the analysis registry: every kind's
/// request and result types carry their own schemas.
macro_rules! kind_contracts {
    ( $( $variant:ident = $name:literal => $k:path, )* ) => {
        /// The schema names of a kind's request (the job's `input`) and result.
        pub fn kind_schema_names(kind: Kind) -> (String, String) {
            match kind {
                $( Kind::$variant => (
                    <<$k as AnalysisKind>::Request as ToSchema>::name().into_owned(),
                    <<$k as AnalysisKind>::Result as ToSchema>::name().into_owned(),
                ), )*
            }
        }

        /// The kind's example input (`examples/<kind>.json`; a kind without one does not
        /// compile): the request schema's example, which the web forms start from.
        pub fn kind_example(kind: Kind) -> &'static str {
            match kind {
                $( Kind::$variant => include_str!(concat!(
                    env!("CARGO_MANIFEST_DIR"), "/../examples/", $name, ".json"
                )), )*
            }
        }

        /// Every kind's request and result schemas, with the schemas they reference, into
        /// the document's components.
        pub fn add_kind_schemas(components: &mut Components) {
            let mut all = Vec::new();
            $(
                push_schema::<<$k as AnalysisKind>::Request>(&mut all);
                push_schema::<<$k as AnalysisKind>::Result>(&mut all);
            )*
            for (name, schema) in all {
                components.schemas.entry(name).or_insert(schema);
            }
        }
    };
}

analysis::for_each_kind!(kind_contracts);

fn push_schema<T: ToSchema>(out: &mut Vec<(String, RefOr<Schema>)>) {
    out.push((T::name().into_owned(), T::schema()));
    T::schemas(out);
}

/// Adds the stored-spec reference `{name}_id` (+ `{name}_revision`) beside an inline `{name}`
/// property of an input schema: the server resolves it before validating (`app::submit_job`).
fn add_reference(input: &mut Value, name: &str, what: &str) {
    let Some(props) = input.get_mut("properties").and_then(Value::as_object_mut) else {
        return;
    };
    if !props.contains_key(name) {
        return;
    }
    props.insert(
        format!("{name}_id"),
        json!({"type": "string", "format": "uuid",
            "description": format!("Id of a stored {what}, instead of an inline `{name}` (give one of them); the server resolves it and the job records the revision used.")}),
    );
    props.insert(
        format!("{name}_revision"),
        json!({"type": "integer", "format": "int64", "minimum": 1,
            "description": format!("Revision of `{name}_id` (default the latest); only with `{name}_id`.")}),
    );
    if let Some(req) = input.get_mut("required").and_then(Value::as_array_mut) {
        req.retain(|r| r != name);
        if req.is_empty() {
            input.as_object_mut().map(|o| o.remove("required"));
        }
    }
}

/// The stored spectra an input names by id (`spectrum_ids`), resolved into `spectra`.
fn add_spectrum_ids(input: &mut Value) {
    if let Some(props) = input.get_mut("properties").and_then(Value::as_object_mut) {
        props.insert(
            "spectrum_ids".into(),
            json!({"type": "array", "items": {"type": "string", "format": "uuid"},
                "description": "Stored spectra, read at their latest revisions."}),
        );
    }
}

/// `JobRequest`, `Report` and `Kind` per kind (see the module comment).
pub fn typed_jobs(schemas: &mut Map<String, Value>) {
    let kinds = Kind::ALL;
    for k in &kinds {
        let (_, input, _) = kind_schemas(*k);
        let Some(s) = schemas.get_mut(&input) else {
            continue;
        };
        let example: Value =
            serde_json::from_str(kind_example(*k)).expect("the kind's example is JSON");
        s["examples"] = json!([example]);
        for r in k.references() {
            match r {
                Reference::Cabin => add_reference(s, "cabin", "cabin"),
                Reference::Vessel => add_reference(s, "vessel", "vessel"),
                Reference::Spectra => add_spectrum_ids(s),
            }
        }
    }
    let request = schemas.get("JobRequest").cloned().unwrap_or(json!({}));
    let report = schemas.get("Report").cloned().unwrap_or(json!({}));
    let (mut req_refs, mut req_map) = (Vec::new(), Map::new());
    let (mut rep_refs, mut rep_map) = (Vec::new(), Map::new());
    for k in &kinds {
        let (req_name, input, result) = kind_schemas(*k);
        let mut r = json!({
            "type": "object",
            "title": req_name,
            "description": format!("A `{}` job.", k.as_str()),
            "required": ["kind", "input"],
            "properties": {
                "kind": {"type": "string", "const": k.as_str()},
                "input": {"$ref": format!("{REF}{input}")},
            },
            "additionalProperties": false,
        });
        if let Some(p) = request.pointer("/properties/priority") {
            r["properties"]["priority"] = p.clone();
        }
        let r_ref = format!("{REF}{req_name}");
        schemas.insert(req_name, r);
        req_refs.push(json!({"$ref": r_ref}));
        req_map.insert(k.as_str().into(), json!(r_ref));

        let rep_name = format!("{}Report", pascal(k.as_str()));
        let mut rep = report.clone();
        rep["title"] = json!(rep_name);
        rep["description"] = json!(format!("The report of a `{}` job.", k.as_str()));
        rep["properties"]["kind"] = json!({"type": "string", "const": k.as_str()});
        rep["properties"]["result"] = json!({"$ref": format!("{REF}{result}")});
        let rep_ref = format!("{REF}{rep_name}");
        schemas.insert(rep_name, rep);
        rep_refs.push(json!({"$ref": rep_ref}));
        rep_map.insert(k.as_str().into(), json!(rep_ref));
    }
    schemas.insert(
        "JobRequest".into(),
        json!({
            "description": request.get("description").cloned().unwrap_or(json!("An analysis to run.")),
            "oneOf": req_refs,
            "discriminator": {"propertyName": "kind", "mapping": req_map},
        }),
    );
    schemas.insert(
        "Report".into(),
        json!({
            "description": report.get("description").cloned().unwrap_or(json!("A finished analysis.")),
            "oneOf": rep_refs,
            "discriminator": {"propertyName": "kind", "mapping": rep_map},
        }),
    );
    // The per-kind reports name their results; the untagged union is no longer used.
    schemas.remove("KindResult");
}

/// The list form of a frequency grid: 1 to `MAX_POINTS` frequencies in `[0, MAX_FREQUENCY_HZ]`
/// (what `FrequencyGrid::parse` accepts; utoipa cannot put bounds on a `Vec`'s items).
pub fn grid_bounds(schemas: &mut Map<String, Value>) {
    let Some(list) = schemas
        .get_mut("GridSpec")
        .and_then(|g| g.get_mut("oneOf"))
        .and_then(Value::as_array_mut)
        .and_then(|m| {
            m.iter_mut()
                .find(|x| x.get("type") == Some(&json!("array")))
        })
    else {
        return;
    };
    list["minItems"] = json!(1);
    list["maxItems"] = json!(analysis::grid::MAX_POINTS);
    list["items"]["minimum"] = json!(0.0);
    list["items"]["maximum"] = json!(analysis::grid::MAX_FREQUENCY_HZ);
}

/// The physical bounds of a cabin's numbers (`analysis::cabin::bounds`) and the non-empty
/// names, written into the schemas the cabin parser reads, so a schema-valid cabin is within
/// every bound a single field can state (the cross-field rules stay 422s). utoipa cannot put
/// bounds on a tuple's items or take them from constants, hence this pass.
pub fn cabin_bounds(schemas: &mut Map<String, Value>) {
    use analysis::cabin::bounds;
    let len = bounds::LENGTH_M;
    let k = bounds::STIFFNESS_N_PER_M;
    // (schema, property, items' minimum (None: -max), maximum, exclusive minimum)
    let items: [(&str, &str, Option<f64>, f64, bool); 6] = [
        ("CabinSpec", "cog_m", None, len, false),
        ("CabinSpec", "box_m", Some(0.0), len, true),
        ("MountSpec", "position_m", None, len, false),
        ("MountSpec", "stiffness_n_per_m", Some(0.0), k, false),
        (
            "MountSpec",
            "damping_n_s_per_m",
            Some(0.0),
            bounds::DAMPING_N_S_PER_M,
            false,
        ),
        ("PointSpec", "position_m", None, len, false),
    ];
    for (schema, prop, min, max, exclusive) in items {
        if let Some(p) = schemas
            .get_mut(schema)
            .and_then(|s| s.pointer_mut(&format!("/properties/{prop}/items")))
        {
            let lo = min.unwrap_or(-max);
            if exclusive {
                p["exclusiveMinimum"] = json!(lo);
            } else {
                p["minimum"] = json!(lo);
            }
            p["maximum"] = json!(max);
        }
    }
    let (m_lo, m_hi) = bounds::MASS_KG;
    if let Some(m) = schemas
        .get_mut("CabinSpec")
        .and_then(|s| s.pointer_mut("/properties/mass_kg"))
    {
        if let Some(o) = m.as_object_mut() {
            o.remove("exclusiveMinimum");
        }
        m["minimum"] = json!(m_lo);
        m["maximum"] = json!(m_hi);
    }
    // (schema, property, exclusive minimum 0 (else minimum 0), maximum)
    let scalars: [(&str, &str, bool, f64); 4] = [
        ("NsmParams", "main_stiffness_n_per_m", true, k),
        ("NsmParams", "secondary_stiffness_n_per_m", false, k),
        ("NsmParams", "bar_length_m", true, len),
        ("NsmParams", "preload_compression_m", false, len),
    ];
    for (schema, prop, exclusive, max) in scalars {
        if let Some(p) = schemas
            .get_mut(schema)
            .and_then(|s| s.pointer_mut(&format!("/properties/{prop}")))
        {
            p[if exclusive {
                "exclusiveMinimum"
            } else {
                "minimum"
            }] = json!(0.0);
            p["maximum"] = json!(max);
        }
    }
    for prop in ["ixx", "iyy", "izz"] {
        if let Some(p) = schemas
            .get_mut("InertiaSpec")
            .and_then(|s| s.pointer_mut(&format!("/properties/{prop}")))
        {
            p["exclusiveMinimum"] = json!(0.0);
            p["maximum"] = json!(bounds::INERTIA_KG_M2);
        }
    }
    for prop in ["ixy", "ixz", "iyz"] {
        if let Some(p) = schemas
            .get_mut("InertiaSpec")
            .and_then(|s| s.pointer_mut(&format!("/properties/{prop}")))
        {
            p["minimum"] = json!(-bounds::INERTIA_KG_M2);
            p["maximum"] = json!(bounds::INERTIA_KG_M2);
        }
    }
    if let Some(items) = schemas
        .get_mut("VesselSpec")
        .and_then(|s| s.pointer_mut("/properties/spectrum_ids/items"))
    {
        items["format"] = json!("uuid");
    }
    // Names the parsers refuse when empty (or blank: the pattern needs one non-space).
    for schema in [
        "MountSpec",
        "PointSpec",
        "VesselSpec",
        "SourceSpec",
        "SpectrumSpec",
    ] {
        if let Some(p) = schemas
            .get_mut(schema)
            .and_then(|s| s.pointer_mut("/properties/name"))
        {
            p["minLength"] = json!(1);
            p["pattern"] = json!(r"\S");
        }
    }
}

/// A nullable reference (`oneOf: [{type: null}, {$ref, description}]`, utoipa's form of an
/// `Option<T>` field) keeps its description at the property, where readers and generators
/// look (openapi-python-client drops a description beside a `$ref` inside `oneOf`).
pub fn nullable_descriptions(v: &mut Value) {
    match v {
        Value::Object(o) => {
            if !o.contains_key("description") {
                let moved = o
                    .get_mut("oneOf")
                    .and_then(Value::as_array_mut)
                    .and_then(|m| {
                        let nullable = m.iter().any(|x| x.get("type") == Some(&json!("null")));
                        let inner = m
                            .iter_mut()
                            .find(|x| x.get("$ref").is_some() && x.get("description").is_some())?;
                        nullable.then(|| inner.as_object_mut()?.remove("description"))?
                    });
                if let Some(d) = moved {
                    o.insert("description".into(), d);
                }
            }
            for x in o.values_mut() {
                nullable_descriptions(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(nullable_descriptions),
        _ => {}
    }
}

/// `allOf` of objects (inline or references to components) → one object with every
/// member's properties and required fields, open to other properties (serde's `flatten`
/// cannot deny unknown fields; the kind's parser does).
pub fn flatten_all_of(schemas: &mut Map<String, Value>) {
    let names: Vec<String> = schemas.keys().cloned().collect();
    for name in names {
        let Some(members) = schemas[&name]
            .get("allOf")
            .and_then(Value::as_array)
            .cloned()
        else {
            continue;
        };
        let mut props = Map::new();
        let mut required: Vec<Value> = Vec::new();
        let mut flat = true;
        for m in &members {
            let m = match m.get("$ref").and_then(Value::as_str) {
                Some(r) => match schemas.get(r.trim_start_matches(REF)) {
                    Some(t) => t.clone(),
                    None => {
                        flat = false;
                        break;
                    }
                },
                None => m.clone(),
            };
            if m.get("type") != Some(&json!("object")) {
                flat = false;
                break;
            }
            if let Some(p) = m.get("properties").and_then(Value::as_object) {
                props.extend(p.clone());
            }
            if let Some(r) = m.get("required").and_then(Value::as_array) {
                required.extend(r.iter().cloned());
            }
        }
        if !flat {
            continue;
        }
        if let Some(o) = schemas.get_mut(&name).and_then(Value::as_object_mut) {
            o.remove("allOf");
            o.insert("type".into(), json!("object"));
            o.insert("properties".into(), Value::Object(props));
            if !required.is_empty() {
                o.insert("required".into(), Value::Array(required));
            }
        }
    }
}

/// A `oneOf` without a discriminator and without a `null` member (an untagged enum) → `anyOf`.
pub fn untagged_any_of(v: &mut Value) {
    match v {
        Value::Object(o) => {
            let untagged = !o.contains_key("discriminator")
                && o.get("oneOf")
                    .and_then(Value::as_array)
                    .is_some_and(|m| m.iter().all(|x| x.get("type") != Some(&json!("null"))));
            if untagged {
                if let Some(m) = o.remove("oneOf") {
                    o.insert("anyOf".into(), m);
                }
            }
            for x in o.values_mut() {
                untagged_any_of(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(untagged_any_of),
        _ => {}
    }
}

/// [`tuples`] over every schema.
fn tuples_in(schemas: &mut Map<String, Value>) {
    for s in schemas.values_mut() {
        tuples(s);
    }
}

/// A tuple (`prefixItems`, `items: false`): exactly that many items, each one of the
/// positions' schemas (the positions stay in `prefixItems` for validators that read them).
pub fn tuples(v: &mut Value) {
    match v {
        Value::Object(o) => {
            if o.get("items") == Some(&Value::Bool(false)) {
                if let Some(prefix) = o.get("prefixItems").and_then(Value::as_array).cloned() {
                    let n = prefix.len();
                    o.insert("items".into(), json!({"anyOf": prefix}));
                    o.insert("minItems".into(), json!(n));
                    o.insert("maxItems".into(), json!(n));
                }
            }
            for x in o.values_mut() {
                tuples(x);
            }
        }
        Value::Array(a) => a.iter_mut().for_each(tuples),
        _ => {}
    }
}

/// Adds `links` to the response `status` of `method path`.
fn link(doc: &mut Value, path: &str, method: &str, status: &str, name: &str, l: Value) {
    let Some(res) = doc
        .get_mut("paths")
        .and_then(|p| p.get_mut(path))
        .and_then(|p| p.get_mut(method))
        .and_then(|o| o.pointer_mut(&format!("/responses/{status}")))
        .and_then(Value::as_object_mut)
    else {
        return;
    };
    let links = res.entry("links").or_insert_with(|| json!({}));
    links[name] = l;
}

/// The flows between operations, for stateful testers and readers: a created spec → its
/// reads, revisions and archive; a created cabin → a modal job on it; a job → its reads,
/// cancel and report.
pub fn links(doc: &mut Value) {
    for (items, what) in [
        ("/api/v1/cabins", "cabin"),
        ("/api/v1/vessels", "vessel"),
        ("/api/v1/spectra", "spectrum"),
    ] {
        let by_id = |op: String| {
            json!({"operationId": op, "parameters": {"id": "$response.body#/id"},
                "description": format!("The {what} just stored")})
        };
        let w = pascal(what);
        link(
            doc,
            items,
            "post",
            "201",
            &format!("Get{w}"),
            by_id(format!("get_{what}")),
        );
        link(
            doc,
            items,
            "post",
            "201",
            &format!("Revise{w}"),
            by_id(format!("put_{what}")),
        );
        link(
            doc,
            items,
            "post",
            "201",
            &format!("Archive{w}"),
            by_id(format!("delete_{what}")),
        );
        link(
            doc,
            items,
            "post",
            "201",
            &format!("Get{w}Revision"),
            json!({"operationId": format!("get_{what}_revision"),
                "parameters": {"id": "$response.body#/id", "revision": "$response.body#/revision"},
                "description": format!("The revision of the {what} just stored")}),
        );
    }
    link(
        doc,
        "/api/v1/cabins",
        "post",
        "201",
        "ModalJobOnCabin",
        json!({"operationId": "create_job",
            "requestBody": {"kind": "modal", "input": {"cabin_id": "$response.body#/id"}},
            "description": "A modal analysis of the cabin just stored, by reference"}),
    );
    for (op, name) in [
        ("get_job", "GetJob"),
        ("cancel_job", "CancelJob"),
        ("get_report", "GetReport"),
    ] {
        link(
            doc,
            "/api/v1/jobs",
            "post",
            "202",
            name,
            json!({"operationId": op, "parameters": {"id": "$response.body#/id"},
                "description": "The job just submitted"}),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tagged_union_gets_named_variants_and_a_discriminator() {
        let mut s = Map::new();
        s.insert(
            "Outcome".into(),
            json!({"oneOf": [
                {"type": "object", "required": ["status"], "properties": {"status": {"type": "string", "enum": ["completed"]}}},
                {"type": "object", "required": ["f", "status"], "properties": {"f": {"type": "number"}, "status": {"type": "string", "enum": ["max_points"]}}},
            ]}),
        );
        tagged_unions(&mut s);
        assert_eq!(s["Outcome"]["discriminator"]["propertyName"], "status");
        assert_eq!(
            s["Outcome"]["discriminator"]["mapping"]["max_points"],
            "#/components/schemas/OutcomeMaxPoints"
        );
        assert_eq!(
            s["OutcomeMaxPoints"]["properties"]["status"]["const"],
            "max_points"
        );
        assert_eq!(s["OutcomeCompleted"]["required"], json!(["status"]));
    }

    #[test]
    fn untagged_union_is_left_alone() {
        let mut s = Map::new();
        let u = json!({"oneOf": [{"$ref": "#/components/schemas/A"}, {"type": "number"}]});
        s.insert("U".into(), u.clone());
        tagged_unions(&mut s);
        assert_eq!(s["U"], u);
    }

    #[test]
    fn tuple_gets_its_length() {
        let mut v = json!({"type": "array", "items": false, "prefixItems": [{"type": "string"}, {"type": "integer"}]});
        tuples(&mut v);
        assert_eq!(v["minItems"], 2);
        assert_eq!(v["maxItems"], 2);
        assert_eq!(v["items"]["anyOf"][1]["type"], "integer");
    }

    #[test]
    fn pascal_case() {
        assert_eq!(pascal("stroke_exceeded"), "StrokeExceeded");
        assert_eq!(pascal("nsm_sizing"), "NsmSizing");
    }
}
