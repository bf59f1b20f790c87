//! The plots of `nsm_sizing`: F(z) and k(z) of each isolator or mount, and the design
//! families.

use serde_json::{json, Value};

use super::{design_families, family_design, DesignFamily, NsmSizingResult};
use crate::nsm::sizing::NsmSizing;
use crate::plot::{axis_scale, data_domain, ordered_color, Plot, Scale, VEGA_LITE_SCHEMA};

/// F(z) and k(z) over the stroke (thesis Fig. 4-9: force and stiffness of the spring-preloaded
/// NSM against deflection): per isolator/mount the total (solid) and the mechanism's own part
/// (dashed: F_NSM, and k(z) − k1), with the ±linear range shaded; legend in the mounts' order,
/// axes on the data's domain (a total force of ±kN next to a zero would flatten the curve).
pub(super) fn curve_plots(series: &[(String, &NsmSizing)]) -> Vec<Plot> {
    let labels: Vec<String> = series.iter().map(|(n, _)| n.clone()).collect();
    let mut force = Vec::new();
    let mut stiffness = Vec::new();
    let mut ranges = Vec::new();
    for (name, s) in series {
        for c in &s.curve {
            let z = c.deflection_m * 1e3;
            force.push(
                json!({"series": name, "deflection_mm": z, "part": "total", "value": c.force_n}),
            );
            force.push(
                json!({"series": name, "deflection_mm": z, "part": "NSM", "value": c.nsm_force_n}),
            );
            stiffness.push(json!({"series": name, "deflection_mm": z, "part": "total", "value": c.stiffness_n_per_m}));
            stiffness.push(json!({"series": name, "deflection_mm": z, "part": "NSM",
                                  "value": c.stiffness_n_per_m - s.main_stiffness_n_per_m}));
        }
        let r = s.linear_range_m.min(s.stroke_m);
        ranges.push(json!({"series": name, "from_mm": -r * 1e3, "to_mm": r * 1e3}));
    }
    let chart = |name: &str, title: &str, values: Vec<Value>, y_title: &str| {
        let x_domain = data_domain(
            values
                .iter()
                .chain(&ranges)
                .flat_map(|v| {
                    [
                        v["deflection_mm"].as_f64(),
                        v["from_mm"].as_f64(),
                        v["to_mm"].as_f64(),
                    ]
                })
                .flatten(),
            Scale::Linear,
        );
        let y_domain = data_domain(
            values.iter().filter_map(|v| v["value"].as_f64()),
            Scale::Linear,
        );
        let x = json!({"field": "deflection_mm", "type": "quantitative",
                       "title": "deflection z from the loaded position [mm] (shaded: linear range ±10 %)",
                       "scale": axis_scale(Scale::Linear, x_domain)});
        let color = ordered_color("series", &labels, None);
        Plot {
            name: name.into(),
            title: title.into(),
            spec: json!({
                "$schema": VEGA_LITE_SCHEMA,
                "title": title,
                "width": 560, "height": 320,
                "layer": [
                    {
                        "data": {"values": ranges},
                        "mark": {"type": "rect", "opacity": 0.12},
                        "encoding": {
                            "x": {"field": "from_mm", "type": "quantitative", "scale": axis_scale(Scale::Linear, x_domain)},
                            "x2": {"field": "to_mm"},
                            "color": color
                        }
                    },
                    {
                        "data": {"values": values},
                        "mark": {"type": "line", "tooltip": true, "clip": true},
                        "encoding": {
                            "x": x,
                            "y": {"field": "value", "type": "quantitative", "title": y_title,
                                  "scale": axis_scale(Scale::Linear, y_domain)},
                            "color": color,
                            "strokeDash": {"field": "part", "type": "nominal", "title": null,
                                           "scale": {"domain": ["total", "NSM"]}}
                        }
                    }
                ]
            }),
        }
    };
    vec![
        chart(
            "nsm_force",
            "NSM: force F(z) = k1 z + F_NSM(z) (thesis eq. 69, Fig. 4-9)",
            force,
            "force [N] (solid: total F, dashed: F_NSM)",
        ),
        chart(
            "nsm_stiffness",
            "NSM: stiffness k(z) = dF/dz (thesis eq. 71, Fig. 4-9)",
            stiffness,
            "stiffness [N/m] (solid: total k, dashed: k − k1)",
        ),
    ]
}

/// A family as a Vega-Lite plot: F(z) above k(z), one colour per variant in the family's
/// order, axes on the data's domain.
fn family_plot(f: &DesignFamily, mount: Option<&str>) -> Plot {
    let labels: Vec<String> = f.variants.iter().map(|v| v.label.clone()).collect();
    let rows: Vec<Value> = f
        .variants
        .iter()
        .flat_map(|v| {
            v.evaluation.curve.iter().map(|c| {
                json!({"series": v.label, "deflection_mm": c.deflection_m * 1e3,
                       "force_n": c.force_n, "stiffness_n_per_m": c.stiffness_n_per_m})
            })
        })
        .collect();
    let domain =
        |field: &str| data_domain(rows.iter().filter_map(|r| r[field].as_f64()), Scale::Linear);
    let x = json!({"field": "deflection_mm", "type": "quantitative",
                   "title": "deflection z from the loaded position [mm]",
                   "scale": axis_scale(Scale::Linear, domain("deflection_mm"))});
    let color = ordered_color("series", &labels, None);
    let panel = |field: &str, y_title: &str| {
        json!({
            "width": 560, "height": 240,
            "mark": {"type": "line", "tooltip": true, "clip": true},
            "encoding": {
                "x": x, "color": color,
                "y": {"field": field, "type": "quantitative", "title": y_title,
                      "scale": axis_scale(Scale::Linear, domain(field))}
            }
        })
    };
    let title = match mount {
        Some(m) => format!("{}, mount `{m}` (the largest static load)", f.title),
        None => f.title.to_string(),
    };
    Plot {
        name: f.name.into(),
        title: title.clone(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": title,
            "data": {"values": rows},
            "vconcat": [
                panel("force_n", "force F(z) [N] (eq. 69)"),
                panel("stiffness_n_per_m", "stiffness k(z) [N/m] (eq. 71)")
            ]
        }),
    }
}

/// The family plots of a result (see [`family_design`], [`design_families`]).
pub(super) fn family_plots(r: &NsmSizingResult) -> Vec<Plot> {
    family_design(r)
        .map(|(mount, s)| {
            design_families(s)
                .iter()
                .map(|f| family_plot(f, mount))
                .collect()
        })
        .unwrap_or_default()
}
