//! The `modal` kind: `{"cabin": {...}}` → six rigid-body modes, statics, summary, warnings
//! and the two modal charts. The numbers are `crate::modal`'s.

use serde::Deserialize;
use serde_json::{json, Value};

use super::{AnalysisKind, Presentation, Reference};
use crate::cabin::Cabin;
use crate::dof::DOF_NAMES;
use crate::error::InputError;
use crate::modal::{self, ModalResult, Mode, DEFLECTION_SPREAD_LIMIT_M};
use crate::plot::{Plot, VEGA_LITE_SCHEMA};
use crate::stats::min_max;
use crate::{AnalysisError, Control};

/// The `modal` analysis kind.
#[derive(Debug, Clone, Copy, Default)]
pub struct ModalKind;

/// Input of `modal`: the cabin (inline, or `cabin_id`). Its mounts must restrain all six
/// DOFs.
#[derive(Debug, Clone, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct ModalRequest {
    #[cfg_attr(feature = "openapi", schema(value_type = crate::cabin::CabinSpec))]
    pub cabin: Value,
}

impl AnalysisKind for ModalKind {
    type Request = ModalRequest;
    /// A cabin whose stiffness restrains all six DOFs.
    type Input = Cabin;
    type Output = ModalResult;
    type Result = ModalResult;
    const REFERENCES: &'static [Reference] = &[Reference::Cabin];
    /// Microseconds of work: a minute is a runaway.
    const DEFAULT_BUDGET_S: u64 = 60;
    const PRESENT_IN_PARALLEL: bool = false;

    /// Parses `{"cabin": {...}}`. A mechanism or a statically unstable cabin has no six
    /// modes, so it is rejected here (naming the free DOFs) rather than failing as a job.
    fn parse(i: ModalRequest) -> Result<Cabin, InputError> {
        let cabin = Cabin::from_json(&i.cabin, "/cabin")?;
        modal::solve_cabin(&cabin, "/cabin")?;
        Ok(cabin)
    }

    fn compute(cabin: &Cabin, _ctl: &dyn Control) -> Result<ModalResult, AnalysisError> {
        Ok(modal::analyse(cabin)?)
    }

    fn present(cabin: &Cabin, result: &ModalResult) -> Presentation {
        let mut warnings = cabin.warnings().to_vec();
        warnings.extend(modal_warnings(result));
        Presentation {
            summary: summary(cabin, result),
            plots: vec![
                modal_table(&result.modes),
                modal_energy(&result.modes),
                modal_frequencies(&result.modes),
            ],
            warnings,
        }
    }
}

/// Largest/smallest modal damping ratio above which the report warns of the spread.
const DAMPING_SPREAD_FACTOR: f64 = 2.0;

/// Share below which a mode is reported as coupled.
const COUPLED_BELOW_PERCENT: f64 = 80.0;

fn modal_warnings(r: &ModalResult) -> Vec<String> {
    let mut w = Vec::new();
    for md in &r.modes {
        let mut shares: Vec<(usize, f64)> = md
            .kinetic_energy_percent
            .iter()
            .copied()
            .enumerate()
            .collect();
        shares.sort_by(|a, b| b.1.total_cmp(&a.1));
        if shares[0].1 < COUPLED_BELOW_PERCENT {
            w.push(format!(
                "mode {} ({:.2} Hz) is coupled: {:.0} % {}, {:.0} % {} of its kinetic energy — it is excited by, and responds in, both",
                md.index, md.frequency_hz, shares[0].1, DOF_NAMES[shares[0].0], shares[1].1, DOF_NAMES[shares[1].0]
            ));
        }
    }
    for pair in r.modes.windows(2) {
        if pair[1].frequency_hz - pair[0].frequency_hz < 0.01 * pair[1].frequency_hz {
            w.push(format!(
                "modes {} and {} are within 1 % ({:.3} and {:.3} Hz): their shapes are ill-conditioned — a small change of mass or stiffness mixes them, so read their shapes and energy shares as uncertain",
                pair[0].index, pair[1].index, pair[0].frequency_hz, pair[1].frequency_hz
            ));
        }
    }
    let ratios: Vec<(usize, f64)> = r
        .modes
        .iter()
        .filter_map(|m| m.damping_ratio.map(|z| (m.index, z)))
        .collect();
    if let (Some(lo), Some(hi)) = (
        ratios.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)),
        ratios.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)),
    ) {
        if hi.1 > DAMPING_SPREAD_FACTOR * lo.1 {
            w.push(format!(
                "modal damping ratios spread widely, from {:.1} % (mode {}) to {:.1} % (mode {}): a per-mount `damping_ratio` ζ sets c = 2ζ√(k·m/N) per mount and direction (N counts every mount, also one with no stiffness in that direction), which is the modal ratio only for the heave of equal mounts; give `damping_n_s_per_m` or the cabin's `modal_damping_ratio` where a mode's damping matters",
                lo.1 * 100.0,
                lo.0,
                hi.1 * 100.0,
                hi.0
            ));
        }
    }
    for md in r.modes.iter().filter(|m| m.damping_ratio.is_none()) {
        w.push(format!(
            "mode {} ({:.2} Hz) is overdamped (no oscillating eigenvalue of the damped system matches it): `damping_ratio` is null",
            md.index, md.frequency_hz
        ));
    }
    for m in &r.mounts {
        if m.static_load_n[2] < 0.0 {
            w.push(format!(
                "mount `{}` is in tension under the cabin's weight ({:.0} N): it must be able to hold down, or the layout changed",
                m.name, m.static_load_n[2]
            ));
        }
    }
    if r.mounts.len() > 1 {
        let (lo, hi) = min_max(r.mounts.iter().map(|m| m.static_deflection_m[2]));
        if hi - lo > DEFLECTION_SPREAD_LIMIT_M {
            w.push(format!(
                "vertical static deflections differ by {:.1} mm across the mounts (engine builders' practice allows 2 mm): the cabin sits tilted or the mounts are loaded unevenly",
                (hi - lo) * 1e3
            ));
        }
    }
    w
}

fn summary(cabin: &Cabin, r: &ModalResult) -> String {
    let first = &r.modes[0];
    let last = &r.modes[5];
    let coupled: Vec<String> = r
        .modes
        .iter()
        .filter(|m| {
            m.kinetic_energy_percent.iter().cloned().fold(0.0, f64::max) < COUPLED_BELOW_PERCENT
        })
        .map(|m| m.index.to_string())
        .collect();
    let decoupling = if coupled.is_empty() {
        "Every mode keeps at least 80 % of its kinetic energy in one DOF (well decoupled)."
            .to_string()
    } else {
        format!(
            "Modes {} are coupled (under 80 % of their kinetic energy in one DOF).",
            coupled.join(", ")
        )
    };
    let list: Vec<String> = r
        .modes
        .iter()
        .map(|m| match m.damping_ratio {
            Some(z) => format!(
                "{} {:.2} Hz (ζ {:.1} %)",
                m.dominant_dof,
                m.frequency_hz,
                100.0 * z
            ),
            None => format!("{} {:.2} Hz (overdamped)", m.dominant_dof, m.frequency_hz),
        })
        .collect();
    let (lo, hi) = min_max(r.mounts.iter().map(|m| m.static_deflection_m[2]));
    format!(
        "{}{:.0} kg on {} mounts: six rigid-body modes from {:.2} Hz ({}, {:.0} cpm) to {:.2} Hz ({}, {:.0} cpm) — {}. {} Under gravity the mounts deflect {:.1}–{:.1} mm vertically.",
        cabin.name().map(|n| format!("{n}: ")).unwrap_or_default(),
        cabin.mass_kg(),
        cabin.mounts().len(),
        first.frequency_hz,
        first.dominant_dof,
        first.frequency_cpm,
        last.frequency_hz,
        last.dominant_dof,
        last.frequency_cpm,
        list.join(", "),
        decoupling,
        lo * 1e3,
        hi * 1e3
    )
}

fn mode_label(m: &Mode) -> String {
    format!(
        "{} · {} · {:.2} Hz",
        m.index, m.dominant_dof, m.frequency_hz
    )
}

/// Kinetic-energy distribution of each mode (the decoupling measure): one bar chart per mode,
/// bars in DOF order; the share axis is the whole 0–100 % (a share's own range).
pub fn modal_energy(modes: &[Mode]) -> Plot {
    // Each mode's label once (formatting its frequency is most of the cost of a bar).
    let order: Vec<String> = modes.iter().map(mode_label).collect();
    let mut values = Vec::with_capacity(36);
    for (m, label) in modes.iter().zip(&order) {
        for (j, name) in DOF_NAMES.iter().enumerate() {
            values.push(json!({
                "mode": label, "dof": name,
                "kinetic_energy_percent": m.kinetic_energy_percent[j]
            }));
        }
    }
    Plot {
        name: "modal_kinetic_energy".into(),
        title: "Kinetic-energy distribution per mode".into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": "Kinetic-energy distribution per mode",
            "data": {"values": values},
            "facet": {"field": "mode", "type": "ordinal", "sort": order, "title": null},
            "columns": 3,
            "spec": {
                "width": 200, "height": 140,
                "mark": {"type": "bar", "tooltip": true},
                "encoding": {
                    "x": {"field": "dof", "type": "nominal", "sort": DOF_NAMES, "title": null},
                    "y": {"field": "kinetic_energy_percent", "type": "quantitative",
                          "title": "kinetic energy [%]", "scale": {"domain": [0, 100]}},
                    "color": {"field": "dof", "type": "nominal", "scale": {"domain": DOF_NAMES}, "legend": null}
                }
            }
        }),
    }
}

/// Columns of the mode table, in the order they are drawn.
const TABLE_COLUMNS: [&str; 6] = [
    "mode",
    "frequency [Hz]",
    "frequency [cpm]",
    "damping ratio ζ [%]",
    "dominant DOF",
    "its KE share [%]",
];

/// The mode table as a chart (text marks in a grid), so it travels with the plots into any
/// Vega renderer and design file: per mode its frequency (Hz, cpm), damping ratio, dominant
/// DOF and that DOF's share of the kinetic energy.
pub fn modal_table(modes: &[Mode]) -> Plot {
    let mut values = Vec::with_capacity(modes.len() * TABLE_COLUMNS.len());
    for m in modes {
        let dominant = DOF_NAMES
            .iter()
            .position(|d| *d == m.dominant_dof)
            .map_or(f64::NAN, |j| m.kinetic_energy_percent[j]);
        let cells = [
            m.index.to_string(),
            format!("{:.3}", m.frequency_hz),
            format!("{:.1}", m.frequency_cpm),
            m.damping_ratio
                .map_or("overdamped".into(), |z| format!("{:.2}", 100.0 * z)),
            m.dominant_dof.clone(),
            format!("{dominant:.1}"),
        ];
        for (col, text) in TABLE_COLUMNS.iter().zip(cells) {
            values.push(json!({"row": m.index, "column": col, "text": text}));
        }
    }
    Plot {
        name: "modal_table".into(),
        title: "Rigid-body modes".into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": "Rigid-body modes",
            "width": 720, "height": {"step": 24},
            "data": {"values": values},
            "mark": {"type": "text", "align": "center"},
            "encoding": {
                "x": {"field": "column", "type": "ordinal", "sort": TABLE_COLUMNS, "title": null,
                      "axis": {"orient": "top", "labelAngle": 0, "ticks": false, "domain": false}},
                "y": {"field": "row", "type": "ordinal", "sort": "ascending", "axis": null},
                "text": {"field": "text", "type": "nominal"}
            }
        }),
    }
}

/// Natural frequencies (Hz, with cycles per minute in the tooltip).
pub fn modal_frequencies(modes: &[Mode]) -> Plot {
    let values: Vec<Value> = modes
        .iter()
        .map(|m| {
            json!({"mode": mode_label(m), "index": m.index, "dominant_dof": m.dominant_dof,
                   "frequency_hz": m.frequency_hz, "frequency_cpm": m.frequency_cpm})
        })
        .collect();
    Plot {
        name: "modal_frequencies".into(),
        title: "Natural frequencies".into(),
        spec: json!({
            "$schema": VEGA_LITE_SCHEMA,
            "title": "Natural frequencies",
            "width": 480, "height": 300,
            "data": {"values": values},
            "mark": {"type": "bar", "tooltip": true},
            "encoding": {
                "x": {"field": "mode", "type": "ordinal", "sort": {"field": "index"}, "title": "mode"},
                "y": {"field": "frequency_hz", "type": "quantitative", "title": "frequency [Hz]"},
                "color": {"field": "dominant_dof", "type": "nominal", "scale": {"domain": DOF_NAMES}, "title": "dominant DOF"}
            }
        }),
    }
}
