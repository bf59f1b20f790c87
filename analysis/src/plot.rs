//! Vega-Lite v5 plot builders. Each plot carries its data inline, so any Vega renderer
//! (the web UI, a notebook, the Vega editor) shows it unchanged.
//!
//! A leaf: generic builders only; the kind-specific charts live with their kind in `kinds/`.

use serde_json::{json, Value};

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
}

/// One line chart: rows `{x, y, series}`; one line per series, coloured, with tooltips.
pub struct LineChart<'a> {
    pub name: &'a str,
    pub title: &'a str,
    pub x_title: &'a str,
    pub y_title: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
}

impl LineChart<'_> {
    /// Builds the plot; rows whose `y` is not finite and positive on a log axis are dropped
    /// (Vega cannot place them; the numbers stay in `result`).
    pub fn build(&self, rows: Vec<(f64, f64, String)>) -> Plot {
        let values: Vec<Value> = rows
            .into_iter()
            .filter(|(x, y, _)| {
                x.is_finite()
                    && y.is_finite()
                    && (self.y_scale == Scale::Linear || *y > 0.0)
                    && (self.x_scale == Scale::Linear || *x > 0.0)
            })
            .map(|(x, y, s)| json!({"x": x, "y": y, "series": s}))
            .collect();
        Plot {
            name: self.name.to_string(),
            title: self.title.to_string(),
            spec: json!({
                "$schema": VEGA_LITE_SCHEMA,
                "title": self.title,
                "width": 640,
                "height": 360,
                "data": {"values": values},
                "mark": {"type": "line", "point": false, "tooltip": true},
                "encoding": {
                    "x": {"field": "x", "type": "quantitative", "title": self.x_title,
                          "scale": {"type": self.x_scale.name()}},
                    "y": {"field": "y", "type": "quantitative", "title": self.y_title,
                          "scale": {"type": self.y_scale.name()}},
                    "color": {"field": "series", "type": "nominal", "title": null}
                }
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
