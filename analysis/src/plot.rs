//! Vega-Lite v5 plot builders. Each plot carries its data inline, so any Vega renderer
//! (the web UI, a notebook, the Vega editor) shows it unchanged.
//!
//! A leaf: generic builders only; the kind-specific charts live with their kind in `kinds/`.
//!
//! Conventions every builder keeps (tested in `analysis/tests/validation/plots.rs` against the vendored
//! Vega-Lite schema):
//! - curves over a frequency grid are stored *wide*: one row per frequency, one column per
//!   curve (`c0`, `c1`, …), folded into long form by the spec itself, so the grid is written
//!   once and no row repeats a curve's label — the data carry only what the plot draws;
//! - legends list their series in the order given (an explicit colour `scale.domain`, e.g.
//!   DOF order surge … yaw), never alphabetically;
//! - axis domains are the data's own `[min, max]` (no forced zero, no padding).

use serde_json::{json, Map, Value};

use serde::{Deserialize, Serialize};

pub const VEGA_LITE_SCHEMA: &str = "https://vega.github.io/schema/vega-lite/v5.json";

/// Axis scale of a line chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    Log,
}

impl Scale {
    fn name(self) -> &'static str {
        match self {
            Scale::Linear => "linear",
            Scale::Log => "log",
        }
    }

    /// Whether `v` can be placed on this axis (finite; positive on a log axis).
    pub fn admits(self, v: f64) -> bool {
        v.is_finite() && (self == Scale::Linear || v > 0.0)
    }
}

/// `[min, max]` of the values an axis of `scale` can place: the domain of an axis that
/// follows the data. `None` when there is nothing to place.
pub fn data_domain(values: impl IntoIterator<Item = f64>, scale: Scale) -> Option<[f64; 2]> {
    values
        .into_iter()
        .filter(|v| scale.admits(*v))
        .fold(None, |d, v| match d {
            None => Some([v, v]),
            Some([lo, hi]) => Some([lo.min(v), hi.max(v)]),
        })
}

/// The `scale` of a quantitative axis: its type and, when known, the data's domain (not
/// rounded outwards, no zero forced in).
pub fn axis_scale(scale: Scale, domain: Option<[f64; 2]>) -> Value {
    let mut s = json!({"type": scale.name(), "nice": false});
    if scale == Scale::Linear {
        // A linear quantitative scale includes zero by default; a log scale never does.
        s["zero"] = json!(false);
    }
    // A single value has no extent; let the renderer pad it rather than draw a zero-width axis.
    if let Some(d) = domain.filter(|d| d[0] < d[1]) {
        s["domain"] = json!(d);
    }
    s
}

/// A nominal colour channel whose legend lists `labels` in the order given.
pub fn ordered_color(field: &str, labels: &[String], title: Option<&str>) -> Value {
    json!({"field": field, "type": "nominal", "title": title, "scale": {"domain": labels}})
}

/// One curve over the grid: its legend label and one value per grid point (`None`: not drawn
/// there, e.g. a singular frequency).
#[derive(Debug, Clone)]
pub struct Curve {
    pub label: String,
    pub values: Vec<Option<f64>>,
}

/// The inline data of wide curves: a CSV table `x_key,c0,c1,…` (the column of curve `k` of a
/// group is `{prefix}{k}`), one row per grid point where at least one curve has a value its
/// axis admits; an empty cell means "not drawn there". CSV rather than JSON objects because
/// a grid of 1,000 frequencies × 12 curves is 12,000 numbers: as objects each would repeat
/// its key and cost a map entry to build, here each is written once, in the shortest form that
/// reads back to the same `f64` (Ryū, as serde_json writes numbers).
fn wide_csv(x_key: &str, x: &[f64], x_scale: Scale, groups: &[(&str, &[Curve], Scale)]) -> Value {
    let mut columns = vec![x_key.to_string()];
    for (prefix, curves, _) in groups {
        columns.extend((0..curves.len()).map(|k| format!("{prefix}{k}")));
    }
    let n_cols = columns.len();
    let mut text = String::with_capacity(24 * n_cols * (x.len() + 1));
    let mut buf = ryu::Buffer::new();
    text.push_str(&columns.join(","));
    let mut cells: Vec<Option<f64>> = Vec::with_capacity(n_cols);
    for (i, &xi) in x.iter().enumerate() {
        if !x_scale.admits(xi) {
            continue;
        }
        cells.clear();
        for (_, curves, y_scale) in groups {
            cells.extend(curves.iter().map(|c| {
                c.values
                    .get(i)
                    .copied()
                    .flatten()
                    .filter(|v| y_scale.admits(*v))
            }));
        }
        if cells.iter().all(Option::is_none) {
            continue;
        }
        // Ryū: the shortest representation that parses back to the same value (as in JSON).
        text.push('\n');
        text.push_str(buf.format_finite(xi));
        for c in &cells {
            text.push(',');
            if let Some(v) = c {
                text.push_str(buf.format_finite(*v));
            }
        }
    }
    let parse: Map<String, Value> = columns
        .into_iter()
        .map(|c| (c, Value::String("number".into())))
        .collect();
    json!({"values": text, "format": {"type": "csv", "parse": parse}})
}

/// The domain of the values of `curves` that the axis places.
fn curves_domain(curves: &[Curve], scale: Scale) -> Option<[f64; 2]> {
    data_domain(
        curves
            .iter()
            .flat_map(|c| c.values.iter().copied().flatten()),
        scale,
    )
}

/// The x domain: the grid points where at least one curve of `curves` is drawn.
fn x_domain(x: &[f64], x_scale: Scale, groups: &[(&[Curve], Scale)]) -> Option<[f64; 2]> {
    data_domain(
        x.iter().enumerate().filter_map(|(i, &xi)| {
            groups
                .iter()
                .any(|(cs, s)| {
                    cs.iter().any(|c| {
                        c.values
                            .get(i)
                            .copied()
                            .flatten()
                            .is_some_and(|v| s.admits(v))
                    })
                })
                .then_some(xi)
        }),
        x_scale,
    )
}

/// One panel of wide curves: folds the columns `{prefix}k` into `(key, value)`, names each by
/// its curve's label (a lookup, so labels of any spelling stay data, never field names) and
/// draws one line per curve, the legend in the curves' order.
#[allow(clippy::too_many_arguments)]
fn curve_panel(
    prefix: &str,
    curves: &[Curve],
    x_key: &str,
    x_title: &str,
    x_scale: Value,
    y_title: &str,
    y_scale: Value,
    height: u32,
) -> Value {
    let keys: Vec<String> = (0..curves.len()).map(|k| format!("{prefix}{k}")).collect();
    let labels: Vec<String> = curves.iter().map(|c| c.label.clone()).collect();
    let table: Vec<Value> = keys
        .iter()
        .zip(&labels)
        .map(|(k, l)| json!({"key": k, "series": l}))
        .collect();
    json!({
        "width": 640, "height": height,
        "transform": [
            {"fold": keys, "as": ["key", "value"]},
            {"lookup": "key", "from": {"data": {"values": table}, "key": "key", "fields": ["series"]}}
        ],
        "mark": {"type": "line", "clip": true},
        "encoding": {
            "x": {"field": x_key, "type": "quantitative", "title": x_title, "scale": x_scale},
            "y": {"field": "value", "type": "quantitative", "title": y_title, "scale": y_scale},
            "color": ordered_color("series", &labels, None),
            "tooltip": [
                {"field": "series", "type": "nominal"},
                {"field": x_key, "type": "quantitative", "title": x_title, "format": ".4g"},
                {"field": "value", "type": "quantitative", "title": y_title, "format": ".4g"}
            ]
        }
    })
}

/// A line chart of curves over one grid (frequency, usually): one line per curve, coloured,
/// legend in the curves' order, axes on the data's domain.
pub struct LineChart<'a> {
    pub name: &'a str,
    pub title: &'a str,
    pub x_title: &'a str,
    pub y_title: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
}

impl LineChart<'_> {
    /// Builds the plot; values the axes cannot place (not finite, or not positive on a log
    /// axis) are left out (Vega cannot place them; the numbers stay in `result`).
    pub fn build(&self, x: &[f64], curves: &[Curve]) -> Plot {
        let data = wide_csv("x", x, self.x_scale, &[("c", curves, self.y_scale)]);
        let xd = x_domain(x, self.x_scale, &[(curves, self.y_scale)]);
        let yd = curves_domain(curves, self.y_scale);
        let mut spec = curve_panel(
            "c",
            curves,
            "x",
            self.x_title,
            axis_scale(self.x_scale, xd),
            self.y_title,
            axis_scale(self.y_scale, yd),
            360,
        );
        let o = spec.as_object_mut().expect("a panel is an object");
        o.insert("$schema".into(), json!(VEGA_LITE_SCHEMA));
        o.insert("title".into(), json!(self.title));
        o.insert("data".into(), data);
        Plot {
            name: self.name.to_string(),
            title: self.title.to_string(),
            spec,
        }
    }
}

/// A Bode plot: magnitude (log–log) above phase (log frequency, linear degrees) of the same
/// curves, sharing one wide data table (`m{k}` magnitude, `p{k}` phase) and one legend.
pub struct BodeChart<'a> {
    pub name: &'a str,
    pub title: &'a str,
    pub x_title: &'a str,
    pub magnitude_title: &'a str,
    pub x_scale: Scale,
}

impl BodeChart<'_> {
    /// `magnitude[k]` and `phase_deg[k]` belong to the same curve `k` (same label). A phase is
    /// drawn only where its magnitude is (the phase of a value too small to place is noise).
    pub fn build(&self, x: &[f64], magnitude: &[Curve], phase_deg: &[Curve]) -> Plot {
        let phase: Vec<Curve> = phase_deg
            .iter()
            .zip(magnitude)
            .map(|(p, m)| Curve {
                label: p.label.clone(),
                values: p
                    .values
                    .iter()
                    .zip(&m.values)
                    .map(|(p, m)| m.filter(|m| Scale::Log.admits(*m)).and(*p))
                    .collect(),
            })
            .collect();
        let data = wide_csv(
            "f",
            x,
            self.x_scale,
            &[("m", magnitude, Scale::Log), ("p", &phase, Scale::Linear)],
        );
        let xd = x_domain(x, self.x_scale, &[(magnitude, Scale::Log)]);
        let x_scale = axis_scale(self.x_scale, xd);
        Plot {
            name: self.name.to_string(),
            title: self.title.to_string(),
            spec: json!({
                "$schema": VEGA_LITE_SCHEMA,
                "title": self.title,
                "data": data,
                "vconcat": [
                    curve_panel("m", magnitude, "f", self.x_title, x_scale.clone(), self.magnitude_title,
                                axis_scale(Scale::Log, curves_domain(magnitude, Scale::Log)), 300),
                    curve_panel("p", &phase, "f", self.x_title, x_scale, "phase [deg] (lag negative)",
                                axis_scale(Scale::Linear, curves_domain(&phase, Scale::Linear)), 200)
                ]
            }),
        }
    }
}

/// One plot: a Vega-Lite v5 spec any Vega renderer shows unchanged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Plot {
    /// Stable identifier, e.g. `transmissibility_diagonal`.
    pub name: String,
    pub title: String,
    /// The Vega-Lite v5 specification (`$schema`, `data.values`, marks, encodings).
    #[cfg_attr(feature = "openapi", schema(value_type = Object))]
    pub spec: serde_json::Value,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_domain_is_the_data_s_and_a_log_axis_skips_what_it_cannot_place() {
        assert_eq!(
            data_domain([3.0, -1.0, 2.0], Scale::Linear),
            Some([-1.0, 3.0])
        );
        assert_eq!(
            data_domain([3.0, -1.0, 0.0, 2.0, f64::NAN], Scale::Log),
            Some([2.0, 3.0])
        );
        assert_eq!(data_domain([0.0], Scale::Log), None);
    }

    #[test]
    fn wide_csv_writes_the_grid_once_and_leaves_undrawable_cells_empty() {
        let c = [
            Curve {
                label: "a".into(),
                values: vec![Some(1.0), None, Some(0.0), None],
            },
            Curve {
                label: "b".into(),
                values: vec![Some(2.5e-7), Some(3.0), None, None],
            },
        ];
        let d = wide_csv(
            "f",
            &[1.0, 2.0, 3.0, 4.0],
            Scale::Log,
            &[("c", &c, Scale::Log)],
        );
        assert_eq!(d["values"], "f,c0,c1\n1.0,1.0,2.5e-7\n2.0,,3.0");
        assert_eq!(
            d["format"],
            json!({"type": "csv", "parse": {"f": "number", "c0": "number", "c1": "number"}})
        );
        let x = 0.1 + 0.2;
        assert_eq!(
            ryu::Buffer::new().format_finite(x).parse::<f64>().unwrap(),
            x
        );
    }
}
