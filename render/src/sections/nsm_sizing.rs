//! The `nsm_sizing` section of the printable page.

use std::fmt::Write;

use super::{figure, table, Section};
use crate::fmt::{esc, opt, sig};
use crate::plots::{self, colour, Axis, Chart, Line, Stroke};
use analysis::kinds::nsm_sizing::NsmSizingResult;
use analysis::nsm::sizing::NsmSizing;

impl Section for NsmSizingResult {
    fn section(&self, out: &mut String) {
        nsm_sizing(out, self)
    }
}

fn nsm_parameters(out: &mut String, caption: &str, s: &NsmSizing) {
    let rows = vec![
        vec!["Mass carried [kg]".into(), sig(s.mass_kg, 4)],
        vec![
            "Target frequency [Hz]".into(),
            opt(s.target_frequency_hz, 4),
        ],
        vec![
            "Required stiffness k_req [N/m]".into(),
            sig(s.required_stiffness_n_per_m, 4),
        ],
        vec![
            "Main spring k1 [N/m]".into(),
            sig(s.main_stiffness_n_per_m, 4),
        ],
        vec![
            "Main-spring frequency [Hz]".into(),
            sig(s.main_spring_frequency_hz, 4),
        ],
        vec![
            "NSM stiffness −2P/L [N/m]".into(),
            sig(s.nsm_stiffness_n_per_m, 4),
        ],
        vec!["Bar length L [m]".into(), sig(s.bar_length_m, 4)],
        vec![
            "Secondary spring k2 [N/m]".into(),
            opt(s.secondary_stiffness_n_per_m, 4),
        ],
        vec!["Preload P [N]".into(), sig(s.preload_n, 4)],
        vec![
            "Preload compression Ls [m]".into(),
            opt(s.preload_compression_m, 4),
        ],
        vec!["k(0) [N/m]".into(), sig(s.stiffness_at_zero_n_per_m, 4)],
        vec![
            "Isolation frequency [Hz]".into(),
            opt(s.isolation_frequency_hz, 4),
        ],
        vec![
            "Static deflection [mm]".into(),
            sig(s.static_deflection_m * 1e3, 4),
        ],
        vec![
            "Linear spring's static deflection [mm]".into(),
            opt(s.linear_spring_static_deflection_m.map(|x| x * 1e3), 4),
        ],
        vec!["Stroke ± [m]".into(), sig(s.stroke_m, 4)],
        vec![
            "Cubic stiffness k3 [N/m³]".into(),
            sig(s.cubic_stiffness_n_per_m3, 4),
        ],
        vec!["Linear range ± [m]".into(), sig(s.linear_range_m, 4)],
        vec![
            "k(z) = 2 k(0) at |z| [m]".into(),
            opt(s.doubled_stiffness_deflection_m, 4),
        ],
    ];
    table(out, caption, &["Quantity", "Value"], &rows, &[0]);
    let rows: Vec<Vec<String>> = s
        .payload_sensitivity
        .iter()
        .map(|p| {
            vec![
                sig(p.payload_factor, 3),
                sig(p.mass_kg, 4),
                opt(p.equilibrium_shift_m.map(|x| x * 1e3), 3),
                opt(p.stiffness_n_per_m, 4),
                opt(p.isolation_frequency_hz, 4),
                if p.within_linear_range { "yes" } else { "no" }.into(),
                if p.within_stroke { "yes" } else { "no" }.into(),
            ]
        })
        .collect();
    table(
        out,
        "Payload sensitivity",
        &[
            "Payload ×",
            "Mass [kg]",
            "Equilibrium shift [mm]",
            "k [N/m]",
            "f [Hz]",
            "In linear range",
            "In stroke",
        ],
        &rows,
        &[],
    );
}

fn nsm_curves(out: &mut String, named: &[(String, &NsmSizing)]) {
    let mut force = Chart::new(
        "Restoring force F(z) (thesis Figs. 4-9, 4-11)",
        Axis::lin("deflection z [mm]"),
        Axis::lin("force [N]"),
    );
    let mut stiff = Chart::new(
        "Tangent stiffness k(z) (thesis Figs. 4-10, 4-12)",
        Axis::lin("deflection z [mm]"),
        Axis::lin("stiffness [N/m]"),
    );
    for (i, (name, s)) in named.iter().enumerate() {
        let label = |what: &str| {
            if name.is_empty() {
                what.to_string()
            } else {
                format!("{name}: {what}")
            }
        };
        force.lines.push(Line {
            name: label("total"),
            colour: colour(2 * i),
            stroke: Stroke::Solid,
            points: s
                .curve
                .iter()
                .map(|c| Some((c.deflection_m * 1e3, c.force_n)))
                .collect(),
        });
        force.lines.push(Line {
            name: label("NSM part"),
            colour: colour(2 * i + 1),
            stroke: Stroke::Dashed,
            points: s
                .curve
                .iter()
                .map(|c| Some((c.deflection_m * 1e3, c.nsm_force_n)))
                .collect(),
        });
        stiff.lines.push(Line {
            name: label("k(z)"),
            colour: colour(2 * i),
            stroke: Stroke::Solid,
            points: s
                .curve
                .iter()
                .map(|c| Some((c.deflection_m * 1e3, c.stiffness_n_per_m)))
                .collect(),
        });
    }
    figure(out, plots::line_chart(&force), "Total restoring force k1 z + F_NSM and the mechanism's part over the stroke (thesis eq. 69).");
    figure(
        out,
        plots::line_chart(&stiff),
        "Total tangent stiffness dF/dz over the stroke (thesis eq. 71).",
    );
}

/// Thesis Figs. 4-10 to 4-12: the design's bar-length, secondary-spring and preload studies,
/// F(z) and k(z) per family (the families are `analysis`'s, as in the Vega-Lite plots).
fn nsm_families(out: &mut String, r: &NsmSizingResult) {
    use analysis::kinds::nsm_sizing::{design_families, family_design};
    let Some((mount, s)) = family_design(r) else {
        return;
    };
    let who = mount
        .map(|m| format!(" Mount {m}, the largest static load."))
        .unwrap_or_default();
    out.push_str("<h3>Design studies (thesis §4.1.3)</h3>");
    for f in design_families(s) {
        let mut force = Chart::new(
            &format!("{}: force F(z)", f.title),
            Axis::lin("deflection z [mm]"),
            Axis::lin("force [N]"),
        );
        let mut stiff = Chart::new(
            &format!("{}: stiffness k(z)", f.title),
            Axis::lin("deflection z [mm]"),
            Axis::lin("stiffness [N/m]"),
        );
        for (i, v) in f.variants.iter().enumerate() {
            // The design solid, its variants dashed.
            let stroke = if v.is_design {
                Stroke::Solid
            } else {
                Stroke::Dashed
            };
            let curve = &v.evaluation.curve;
            force.lines.push(Line {
                name: v.label.clone(),
                colour: colour(i),
                stroke,
                points: curve
                    .iter()
                    .map(|c| Some((c.deflection_m * 1e3, c.force_n)))
                    .collect(),
            });
            stiff.lines.push(Line {
                name: v.label.clone(),
                colour: colour(i),
                stroke,
                points: curve
                    .iter()
                    .map(|c| Some((c.deflection_m * 1e3, c.stiffness_n_per_m)))
                    .collect(),
            });
        }
        let caption = format!(
            "{} The design solid, its variants dashed; each evaluated over the design's stroke with the mechanism's own laws (eq. 69, 71).{who}",
            f.title
        );
        figure(out, plots::line_chart(&force), &caption);
        figure(out, plots::line_chart(&stiff), &caption);
    }
}

fn nsm_sizing(out: &mut String, r: &NsmSizingResult) {
    nsm_sizing_tables(out, r);
    nsm_families(out, r);
}

fn nsm_sizing_tables(out: &mut String, r: &NsmSizingResult) {
    match r {
        NsmSizingResult::Isolator(s) => {
            nsm_parameters(out, "NSM sizing", s);
            nsm_curves(out, &[(String::new(), s)]);
        }
        NsmSizingResult::Cabin(c) => {
            let _ = write!(
                out,
                "<p>Cabin mass {} kg, target frequency {} Hz; every mount sized for its own static load.</p>",
                sig(c.cabin_mass_kg, 4),
                sig(c.target_frequency_hz, 4)
            );
            let rows: Vec<Vec<String>> = c
                .mounts
                .iter()
                .map(|m| {
                    let s = &m.sizing;
                    vec![
                        esc(&m.name).to_string(),
                        sig(m.static_load_n, 4),
                        sig(m.mass_kg, 4),
                        sig(s.main_stiffness_n_per_m, 4),
                        opt(s.secondary_stiffness_n_per_m, 4),
                        sig(s.bar_length_m, 3),
                        opt(s.preload_compression_m, 3),
                        sig(s.preload_n, 4),
                        sig(s.stiffness_at_zero_n_per_m, 4),
                        opt(s.isolation_frequency_hz, 4),
                        sig(s.static_deflection_m * 1e3, 3),
                    ]
                })
                .collect();
            table(
                out,
                "NSM sizing per mount",
                &[
                    "Mount",
                    "Load [N]",
                    "Mass [kg]",
                    "k1 [N/m]",
                    "k2 [N/m]",
                    "L [m]",
                    "Ls [m]",
                    "P [N]",
                    "k(0) [N/m]",
                    "f_is [Hz]",
                    "δ static [mm]",
                ],
                &rows,
                &[0],
            );
            let named: Vec<(String, &NsmSizing)> = c
                .mounts
                .iter()
                .map(|m| (m.name.clone(), &m.sizing))
                .collect();
            nsm_curves(out, &named);
        }
    }
}
