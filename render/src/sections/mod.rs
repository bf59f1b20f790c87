//! The page's tables and plots: the primitives every kind's section uses, the cabin's
//! tables, and the dispatch to each kind's [`Section`] (one file per kind beside this one).
//! The dispatch is generated from the analysis registry, so a kind without a `Section`
//! does not compile.

mod approval_check;
mod modal;
mod nonlinear;
mod nsm_sizing;
mod response;
mod transmissibility;

use std::fmt::Write;

use analysis::cabin::CabinSpec;
use analysis::{KindResult, Report};
use serde_json::Value;

use crate::fmt::{esc, sig};

/// A table; `head` and the cells are HTML already (numbers from `sig`, names through
/// `esc`). Columns whose header is in `text_cols` are left-aligned.
pub(super) fn table(
    out: &mut String,
    caption: &str,
    head: &[&str],
    rows: &[Vec<String>],
    text_cols: &[usize],
) {
    let _ = write!(out, "<table><caption>{}</caption><thead><tr>", esc(caption));
    for (i, h) in head.iter().enumerate() {
        let cls = if text_cols.contains(&i) {
            r#" class="text""#
        } else {
            ""
        };
        let _ = write!(out, "<th{cls}>{h}</th>");
    }
    out.push_str("</tr></thead><tbody>");
    for r in rows {
        out.push_str("<tr>");
        for (i, c) in r.iter().enumerate() {
            let cls = if text_cols.contains(&i) {
                r#" class="text""#
            } else {
                ""
            };
            let _ = write!(out, "<td{cls}>{c}</td>");
        }
        out.push_str("</tr>");
    }
    out.push_str("</tbody></table>");
}

pub(super) fn figure(out: &mut String, svg: String, caption: &str) {
    let _ = write!(
        out,
        "<figure>{svg}<figcaption>{}</figcaption></figure>",
        esc(caption)
    );
}

pub(super) fn v3(v: &[f64; 3], d: usize) -> String {
    format!("{}, {}, {}", sig(v[0], d), sig(v[1], d), sig(v[2], d))
}

/// The cabin as entered: body, mounts, points.
pub fn cabin_tables(out: &mut String, c: &CabinSpec) {
    let mut rows = vec![
        vec![
            "Name".into(),
            esc(c.name.as_deref().unwrap_or("—")).to_string(),
        ],
        vec!["Mass [kg]".into(), sig(c.mass_kg, 4)],
        vec!["CoG [m]".into(), v3(&c.cog_m, 4)],
    ];
    if let Some(b) = c.box_m {
        rows.push(vec!["Box lx, ly, lz [m]".into(), v3(&b, 4)]);
    }
    if let Some(i) = c.inertia_kg_m2 {
        rows.push(vec![
            "Inertia Ixx, Iyy, Izz; Ixy, Ixz, Iyz [kg·m²]".into(),
            format!(
                "{}; {}",
                v3(&[i.ixx, i.iyy, i.izz], 4),
                v3(&[i.ixy, i.ixz, i.iyz], 4)
            ),
        ]);
    }
    if let Some(f) = c.reference_frequency_hz {
        rows.push(vec!["Reference frequency [Hz]".into(), sig(f, 4)]);
    }
    if let Some(z) = c.modal_damping_ratio {
        rows.push(vec!["Modal damping ratio".into(), sig(z, 3)]);
    }
    if let Some(d) = &c.description {
        rows.push(vec!["Description".into(), esc(d).to_string()]);
    }
    table(out, "Cabin", &["Quantity", "Value"], &rows, &[0, 1]);
    let rows: Vec<Vec<String>> = c
        .mounts
        .iter()
        .map(|m| {
            let k = match (&m.stiffness_n_per_m, &m.dynamic_stiffness) {
                (Some(k), _) => v3(k, 4),
                (None, Some(t)) => format!("table, {} frequencies", t.frequencies_hz.len()),
                (None, None) => "—".into(),
            };
            let damping = match (&m.damping_n_s_per_m, m.damping_ratio, &m.loss_factor) {
                (Some(c), _, _) => format!("c {} N·s/m", v3(c, 3)),
                (None, Some(z), _) => format!("ζ {}", sig(z, 3)),
                (None, None, Some(l)) => format!("η {}", v3(&l.get(), 3)),
                _ => "—".into(),
            };
            let nsm = m.nsm.map_or("—".into(), |n| {
                format!(
                    "k1 {}, k2 {} N/m, L {} m, Ls {} m; k(0) {} N/m",
                    sig(n.main_stiffness_n_per_m, 4),
                    sig(n.secondary_stiffness_n_per_m, 4),
                    sig(n.bar_length_m, 3),
                    sig(n.preload_compression_m, 3),
                    sig(n.stiffness_at_zero_n_per_m(), 4)
                )
            });
            vec![
                esc(&m.name).to_string(),
                v3(&m.position_m, 4),
                k,
                damping,
                nsm,
            ]
        })
        .collect();
    table(
        out,
        "Mounts",
        &[
            "Name",
            "Position x, y, z [m]",
            "Stiffness kx, ky, kz [N/m]",
            "Damping",
            "NSM",
        ],
        &rows,
        &[0, 3, 4],
    );
    if !c.points.is_empty() {
        let rows: Vec<Vec<String>> = c
            .points
            .iter()
            .map(|p| vec![esc(&p.name).to_string(), v3(&p.position_m, 4)])
            .collect();
        table(
            out,
            "Named points",
            &["Name", "Position x, y, z [m]"],
            &rows,
            &[0],
        );
    }
}

/// The input's top-level numbers, strings and booleans other than the cabin (frequency
/// grids, amplitudes, targets…), so the page states what the job was asked.
pub fn scalar_parameters(out: &mut String, input: &Value) {
    let Some(obj) = input.as_object() else { return };
    let scalar = |v: &Value| match v {
        Value::Number(n) => n.as_f64().map(|x| sig(x, 6)),
        Value::String(s) => Some(esc(s).to_string()),
        Value::Bool(b) => Some(b.to_string()),
        _ => None,
    };
    let mut rows = Vec::new();
    for (k, v) in obj {
        if k == "cabin" || k == "vessel" || k == "spectra" {
            continue;
        }
        let shown = match v {
            Value::Array(a) if a.len() <= 12 && a.iter().all(|x| scalar(x).is_some()) => {
                Some(a.iter().filter_map(scalar).collect::<Vec<_>>().join(", "))
            }
            Value::Object(o) if o.len() <= 12 && o.values().all(|x| scalar(x).is_some()) => Some(
                o.iter()
                    .filter_map(|(k, x)| Some(format!("{} {}", esc(k), scalar(x)?)))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            other => scalar(other),
        };
        rows.push(vec![
            format!("<code>{}</code>", esc(k)),
            shown.unwrap_or_else(|| "see the appendix".into()),
        ]);
    }
    if !rows.is_empty() {
        table(out, "Parameters", &["Field", "Value"], &rows, &[0, 1]);
    }
}

/// A kind's part of the printable page, from its typed result.
pub trait Section {
    fn section(&self, out: &mut String);
}

/// `results`: the kind's [`Section`], for every kind of the registry.
macro_rules! results_dispatch {
    ( $( $variant:ident = $name:literal => $k:path, )* ) => {
        /// The kind's tables and plots.
        pub fn results(out: &mut String, report: &Report) {
            match &report.result {
                $( KindResult::$variant(r) => Section::section(r, out), )*
            }
        }
    };
}

analysis::for_each_kind!(results_dispatch);
