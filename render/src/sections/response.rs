//! The `response` section of the printable page.

use std::fmt::Write;

use super::{figure, table, v3, Section};
use crate::fmt::{esc, sig};
use crate::plots::{self, colour, Axis, Chart, Line, Stroke};
use analysis::kinds::response::ResponseResult;

impl Section for ResponseResult {
    fn section(&self, out: &mut String) {
        response(out, self)
    }
}

/// The whole section: the inputs, the tables, a chart per point, the singular frequencies.
pub(super) fn response(out: &mut String, r: &ResponseResult) {
    inputs(out, r);
    coverage_and_grids(out, r);
    comfort_table(out, r);
    per_point_table(out, r);
    bands_table(out, r);
    for p in &r.points {
        point_chart(out, p);
    }
    singular_line(out, r);
}

/// What the response was computed from, and the inputs it did not use.
fn inputs(out: &mut String, r: &ResponseResult) {
    let _ = write!(
        out,
        "<p>Inputs: {} tonal bands with a deck level, {} without (transmissibility only), {} broadband; {} samples per band before each band's worst frequency is located; CoG in deck axes ({}) m.</p>",
        r.inputs.bands_with_level,
        r.inputs.bands_without_level,
        r.inputs.broadband,
        r.band_samples,
        v3(&r.cog_deck_m, 4)
    );
    if !r.inputs.not_used.is_empty() {
        out.push_str("<p>Not used:</p><ul>");
        for n in &r.inputs.not_used {
            let _ = write!(out, "<li>{}</li>", esc(n));
        }
        out.push_str("</ul>");
    }
}

/// A weighted comfort value, marked where partial, or "not assessed".
fn weighted(w: &analysis::response::Weighted, d: usize) -> String {
    use analysis::response::Assessment;
    match w.assessment {
        Assessment::Assessed => sig(w.value, d),
        Assessment::PartiallyAssessed => format!("≥ {} (partial)", sig(w.value, d)),
        Assessment::NotAssessed => "not assessed".into(),
    }
}

/// Which part of each comfort range the inputs cover, and each broadband grid's check.
fn coverage_and_grids(out: &mut String, r: &ResponseResult) {
    for (name, c) in [
        ("ISO 6954", &r.comfort_coverage.iso6954),
        ("ISO 2631-1", &r.comfort_coverage.iso2631),
    ] {
        let ranges = |v: &[[f64; 2]]| {
            v.iter()
                .map(|[a, b]| format!("{}–{}", sig(*a, 4), sig(*b, 4)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = write!(
            out,
            "<p>{name} ({}–{} Hz): covered {} Hz{}.</p>",
            sig(c.range_hz[0], 3),
            sig(c.range_hz[1], 3),
            if c.covered_hz.is_empty() {
                "nowhere".into()
            } else {
                ranges(&c.covered_hz)
            },
            if c.uncovered_hz.is_empty() {
                String::new()
            } else {
                format!("; no level known in {} Hz", ranges(&c.uncovered_hz))
            }
        );
    }
    let rows: Vec<Vec<String>> = r
        .broadband_grids
        .iter()
        .map(|g| {
            vec![
                esc(&g.input).to_string(),
                format!("{}–{}", sig(g.range_hz[0], 4), sig(g.range_hz[1], 4)),
                format!("{} ({} refined)", g.initial_points, g.refined_points),
                format!("{} ({} halvings)", g.points, g.halvings),
                sig(g.velocity_rms_mm_per_s, 4),
                sig(g.velocity_rms_coarser_mm_per_s, 4),
                format!("{} %", sig(g.change_percent, 2)),
                if g.converged {
                    "yes".into()
                } else {
                    "no".into()
                },
            ]
        })
        .collect();
    if !rows.is_empty() {
        table(
            out,
            "Broadband integration grids",
            &[
                "Input",
                "Range [Hz]",
                "Initial points",
                "Final points",
                "Velocity rms, final grid [mm/s]",
                "On every other point [mm/s]",
                "Change",
                "Converged (≤ 0.5 %)",
            ],
            &rows,
            &[0],
        );
    }
}

/// The ISO 6954 and ISO 2631-1 values per point and axis.
fn comfort_table(out: &mut String, r: &ResponseResult) {
    let rows: Vec<Vec<String>> = r
        .points
        .iter()
        .flat_map(|p| {
            p.axes.iter().map(move |a| {
                vec![
                    esc(&p.name).to_string(),
                    esc(&a.axis).to_string(),
                    weighted(&a.iso6954_velocity_mm_per_s, 3),
                    weighted(&a.iso2631_acceleration_m_per_s2, 3),
                ]
            })
        })
        .collect();
    table(
        out,
        "Comfort values per point and axis",
        &[
            "Point",
            "Axis",
            "ISO 6954 v_w [mm/s]",
            "ISO 2631-1 a_w [m/s²]",
        ],
        &rows,
        &[0, 1],
    );
}

/// Per point: its position and its worst comfort values.
fn per_point_table(out: &mut String, r: &ResponseResult) {
    let rows: Vec<Vec<String>> = r
        .points
        .iter()
        .map(|p| {
            vec![
                esc(&p.name).to_string(),
                v3(&p.position_m, 4),
                sig(p.iso6954_max_mm_per_s, 3),
                sig(p.iso2631_vector_sum_m_per_s2, 3),
            ]
        })
        .collect();
    table(
        out,
        "Per point",
        &[
            "Point",
            "Position [m]",
            "ISO 6954 max [mm/s]",
            "ISO 2631-1 vector sum [m/s²]",
        ],
        &rows,
        &[0],
    );
}

/// Every tonal and broadband input per point and axis (no table when there is none).
fn bands_table(out: &mut String, r: &ResponseResult) {
    let mut rows = Vec::new();
    for p in &r.points {
        for a in &p.axes {
            for b in &a.bands {
                rows.push(vec![
                    esc(&p.name).to_string(),
                    esc(&a.axis).to_string(),
                    esc(&b.input).to_string(),
                    format!("{}–{}", sig(b.band.min_hz, 4), sig(b.band.max_hz, 4)),
                    sig(b.transmissibility_max, 3),
                    sig(b.transmissibility_max_at_hz, 4),
                    sig(b.transmissibility_centre, 3),
                    b.deck
                        .map_or("—".into(), |m| sig(m.velocity_rms_mm_per_s, 3)),
                    b.response_max
                        .map_or("—".into(), |m| sig(m.velocity_rms_mm_per_s, 3)),
                ]);
            }
            for b in &a.broadband {
                rows.push(vec![
                    esc(&p.name).to_string(),
                    esc(&a.axis).to_string(),
                    esc(&b.input).to_string(),
                    "broadband".into(),
                    "—".into(),
                    "—".into(),
                    "—".into(),
                    sig(b.deck_velocity_rms_mm_per_s, 3),
                    sig(b.velocity_rms_mm_per_s, 3),
                ]);
            }
        }
    }
    if !rows.is_empty() {
        table(
            out,
            "Response bands",
            &[
                "Point",
                "Axis",
                "Input",
                "Band [Hz]",
                "T max",
                "at [Hz]",
                "T centre",
                "Deck v rms [mm/s]",
                "Response v rms [mm/s]",
            ],
            &rows,
            &[0, 1, 2],
        );
    }
}

/// Response against deck of one point: each band with a known level, deck (dots) and
/// response at the band's worst frequency (crosses), per axis (no figure without a level).
fn point_chart(out: &mut String, p: &analysis::response::PointResponse) {
    let mut c = Chart::new(
        &format!("Point {}: response against deck", p.name),
        Axis::log("frequency [Hz]"),
        Axis::log("velocity rms [mm/s]"),
    );
    for (ai, a) in p.axes.iter().enumerate() {
        let deck: Vec<_> = a
            .bands
            .iter()
            .filter_map(|b| {
                b.deck
                    .map(|m| Some((m.frequency_hz, m.velocity_rms_mm_per_s)))
            })
            .collect();
        let resp: Vec<_> = a
            .bands
            .iter()
            .filter_map(|b| {
                b.response_max
                    .map(|m| Some((m.frequency_hz, m.velocity_rms_mm_per_s)))
            })
            .collect();
        if !deck.is_empty() {
            c.lines.push(Line {
                name: format!("deck {}", a.axis),
                colour: colour(ai),
                stroke: Stroke::Dots,
                points: deck,
            });
        }
        if !resp.is_empty() {
            c.lines.push(Line {
                name: format!("response {}", a.axis),
                colour: colour(ai),
                stroke: Stroke::Crosses,
                points: resp,
            });
        }
    }
    if !c.lines.is_empty() {
        figure(
            out,
            plots::line_chart(&c),
            "Tonal bands with a known deck level: deck velocity (dots) and the point's response at the band's worst frequency (crosses).",
        );
    }
}

/// The singular frequencies left out (nothing when there is none).
fn singular_line(out: &mut String, r: &ResponseResult) {
    if !r.singular_frequencies_hz.is_empty() {
        let list: Vec<String> = r
            .singular_frequencies_hz
            .iter()
            .map(|f| sig(*f, 4))
            .collect();
        let _ = write!(out, "<p>Singular, left out: {} Hz.</p>", list.join(", "));
    }
}
