//! The page's tables and plots per kind, from the typed results.

use std::fmt::Write;

use analysis::cabin::CabinSpec;
use analysis::dof::{AXIS_NAMES, DOF_NAMES};
use analysis::frf::TransmissibilityResult;
use analysis::kinds::approval_check::ApprovalResult;
use analysis::kinds::nonlinear::{CabinResult, IsolatorResult, NonlinearResult};
use analysis::kinds::nsm_sizing::NsmSizingResult;
use analysis::kinds::response::ResponseResult;
use analysis::modal::ModalResult;
use analysis::nonlinear::model::PointOutcome;
use analysis::nsm::sizing::NsmSizing;
use analysis::{KindResult, Report};
use serde_json::Value;

use crate::fmt::{esc, opt, sig};
use crate::plots::{self, colour, Axis, Chart, Line, Stroke};

/// A table; `head` and the cells are HTML already (numbers from `sig`, names through
/// `esc`). Columns whose header is in `text_cols` are left-aligned.
fn table(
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

fn figure(out: &mut String, svg: String, caption: &str) {
    let _ = write!(
        out,
        "<figure>{svg}<figcaption>{}</figcaption></figure>",
        esc(caption)
    );
}

fn v3(v: &[f64; 3], d: usize) -> String {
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

pub fn results(out: &mut String, report: &Report) {
    match &report.result {
        KindResult::Modal(r) => modal(out, r),
        KindResult::Transmissibility(r) => transmissibility(out, r),
        KindResult::Response(r) => response(out, r),
        KindResult::ApprovalCheck(r) => approval(out, r),
        KindResult::Nonlinear(r) => match r {
            NonlinearResult::Isolator(r) => nonlinear_isolator(out, r),
            NonlinearResult::Cabin(r) => nonlinear_cabin(out, r),
        },
        KindResult::NsmSizing(r) => nsm_sizing(out, r),
    }
}

fn modal(out: &mut String, r: &ModalResult) {
    let head: Vec<String> = ["Mode", "f [Hz]", "f [cpm]", "Dominant", "ζ"]
        .into_iter()
        .map(str::to_string)
        .chain(DOF_NAMES.iter().map(|d| format!("KE {d} [%]")))
        .collect();
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    let rows: Vec<Vec<String>> = r
        .modes
        .iter()
        .map(|m| {
            let mut row = vec![
                m.index.to_string(),
                sig(m.frequency_hz, 4),
                sig(m.frequency_cpm, 4),
                esc(&m.dominant_dof).to_string(),
                opt(m.damping_ratio, 3),
            ];
            row.extend(m.kinetic_energy_percent.iter().map(|x| sig(*x, 3)));
            row
        })
        .collect();
    table(out, "Modes (kinetic energy per DOF)", &head, &rows, &[3]);
    let head: Vec<String> = std::iter::once("Mode".to_string())
        .chain(DOF_NAMES.iter().map(|d| format!("{d} [%]")))
        .collect();
    let head: Vec<&str> = head.iter().map(String::as_str).collect();
    let rows: Vec<Vec<String>> = r
        .modes
        .iter()
        .map(|m| {
            std::iter::once(m.index.to_string())
                .chain(m.effective_mass_percent.iter().map(|x| sig(*x, 3)))
                .collect()
        })
        .collect();
    table(out, "Effective modal mass", &head, &rows, &[]);
    let cats: Vec<String> = r
        .modes
        .iter()
        .map(|m| format!("{} ({} Hz)", m.index, sig(m.frequency_hz, 3)))
        .collect();
    let vals: Vec<Vec<f64>> = r
        .modes
        .iter()
        .map(|m| m.kinetic_energy_percent.to_vec())
        .collect();
    figure(
        out,
        plots::stacked_bars(
            "Kinetic energy per mode",
            &cats,
            &DOF_NAMES,
            &vals,
            "kinetic energy [%]",
        ),
        "Kinetic energy distribution of each mode over the DOFs (a decoupled mode is one colour).",
    );
    let rows: Vec<Vec<String>> = r
        .mounts
        .iter()
        .map(|m| {
            vec![
                esc(&m.name).to_string(),
                v3(&m.static_load_n, 4),
                v3(&m.static_deflection_m.map(|x| x * 1e3), 3),
            ]
        })
        .collect();
    table(
        out,
        "Statics under gravity",
        &["Mount", "Load x, y, z [N]", "Deflection x, y, z [mm]"],
        &rows,
        &[0],
    );
    let q = r.static_displacement_cog;
    let _ = write!(
        out,
        "<p>Total mass {} kg. Static displacement of the CoG: {} mm, rotations {} mrad.{}</p>",
        sig(r.total_mass_kg, 4),
        v3(&[q[0] * 1e3, q[1] * 1e3, q[2] * 1e3], 3),
        v3(&[q[3] * 1e3, q[4] * 1e3, q[5] * 1e3], 3),
        r.reference_frequency_hz.map_or(String::new(), |f| format!(
            " Frequency-dependent mounts evaluated at {} Hz.",
            sig(f, 4)
        ))
    );
}

fn transmissibility(out: &mut String, r: &TransmissibilityResult) {
    let rows: Vec<Vec<String>> = r
        .peaks
        .iter()
        .map(|p| {
            vec![
                esc(&p.dof).to_string(),
                sig(p.frequency_hz, 4),
                sig(p.magnitude, 4),
                opt(p.isolation_from_hz, 4),
            ]
        })
        .collect();
    table(
        out,
        "Resonance peaks of the diagonal transmissibility",
        &[
            "DOF",
            "Peak at [Hz]",
            "|H_ii| at peak",
            "Isolation from [Hz]",
        ],
        &rows,
        &[0],
    );
    if !r.singular_frequencies_hz.is_empty() {
        let list: Vec<String> = r
            .singular_frequencies_hz
            .iter()
            .map(|f| sig(*f, 4))
            .collect();
        let _ = write!(
            out,
            "<p>Singular (undamped resonance, left out of the plots): {} Hz.</p>",
            list.join(", ")
        );
    }
    let f = &r.frequencies_hz;
    let series = |get: &dyn Fn(usize) -> Option<f64>| -> Vec<Option<(f64, f64)>> {
        (0..f.len()).map(|k| get(k).map(|y| (f[k], y))).collect()
    };
    let mut mag = Chart::new(
        "Transmissibility |H_ii| (diagonal)",
        Axis::log("frequency [Hz]"),
        Axis::log("|H_ii| [-]"),
    );
    let mut ph = Chart::new(
        "Phase of H_ii (diagonal)",
        Axis::log("frequency [Hz]"),
        Axis::lin("phase [deg]"),
    );
    for (i, d) in DOF_NAMES.iter().enumerate() {
        mag.lines.push(Line {
            name: d.to_string(),
            colour: colour(i),
            stroke: Stroke::Solid,
            points: series(&|k| r.transmissibility.magnitude[k].map(|m| m[i][i])),
        });
        ph.lines.push(Line {
            name: d.to_string(),
            colour: colour(i),
            stroke: Stroke::Solid,
            points: series(&|k| r.transmissibility.phase_deg[k].map(|m| m[i][i])),
        });
    }
    figure(out, plots::line_chart(&mag), "Bode magnitude of the diagonal terms: response in DOF i per unit base motion in DOF i; isolation where |H| < 1.");
    figure(
        out,
        plots::line_chart(&ph),
        "Bode phase of the diagonal terms (e^{+iΩt}: a lag is negative).",
    );
    // The classic couplings of a cabin on mounts below its CoG: sway–roll and surge–pitch.
    let mut cross = Chart::new(
        "Cross terms |H_ij|",
        Axis::log("frequency [Hz]"),
        Axis::log("|H_ij| [rad/m]"),
    );
    for (n, (i, j)) in [(3usize, 1usize), (4, 0)].into_iter().enumerate() {
        cross.lines.push(Line {
            name: format!("{} per {}", DOF_NAMES[i], DOF_NAMES[j]),
            colour: colour(n + 3),
            stroke: Stroke::Solid,
            points: series(&|k| r.transmissibility.magnitude[k].map(|m| m[i][j])),
        });
    }
    if cross
        .lines
        .iter()
        .flat_map(|l| &l.points)
        .any(|p| p.is_some_and(|(_, y)| y != 0.0))
    {
        figure(
            out,
            plots::line_chart(&cross),
            "Rotation per unit base translation: the sway–roll and surge–pitch couplings.",
        );
    } else {
        out.push_str("<p>Cross terms roll per sway and pitch per surge are zero at every frequency: those motions are decoupled in this cabin.</p>");
    }
    // Heave ↔ pitch and heave ↔ roll, where an off-centre CoG couples them: the terms and
    // the threshold are the Vega-Lite plots' (`heave_rotation_terms`).
    let terms = analysis::kinds::transmissibility::heave_rotation_terms(r);
    if !terms.is_empty() {
        let mut mag = Chart::new(
            "Heave–rotation cross terms |H_ij|",
            Axis::log("frequency [Hz]"),
            Axis::log("|H_ij| [m/rad, rad/m]"),
        );
        let mut ph = Chart::new(
            "Phase of the heave–rotation cross terms",
            Axis::log("frequency [Hz]"),
            Axis::lin("phase [deg]"),
        );
        for (n, &(i, j)) in terms.iter().enumerate() {
            let name = format!("{} per base {}", DOF_NAMES[i], DOF_NAMES[j]);
            mag.lines.push(Line {
                name: name.clone(),
                colour: colour(n),
                stroke: Stroke::Solid,
                points: series(&|k| r.transmissibility.magnitude[k].map(|m| m[i][j])),
            });
            ph.lines.push(Line {
                name,
                colour: colour(n),
                stroke: Stroke::Solid,
                points: series(&|k| r.transmissibility.phase_deg[k].map(|m| m[i][j])),
            });
        }
        figure(
            out,
            plots::line_chart(&mag),
            &format!("Bode magnitude of the heave–rotation couplings of a CoG off the mounts' elastic centre (x offset: heave–pitch, y offset: heave–roll); drawn where the coupling ratio √(|H_ij H_ji| / |H_ii H_jj|) exceeds {:e} somewhere on the grid.", analysis::kinds::transmissibility::HEAVE_ROTATION_COUPLING_MIN),
        );
        figure(
            out,
            plots::line_chart(&ph),
            "Bode phase of the heave–rotation cross terms (e^{+iΩt}: a lag is negative).",
        );
    }
    for p in &r.points {
        let mut c = Chart::new(
            &format!("Point {}: translation per unit base translation", p.name),
            Axis::log("frequency [Hz]"),
            Axis::log("|u_a| per unit base motion in a [-]"),
        );
        for (a, ax) in AXIS_NAMES.iter().enumerate() {
            c.lines.push(Line {
                name: format!("{ax} per base {}", DOF_NAMES[a]),
                colour: colour(a),
                stroke: Stroke::Solid,
                points: series(&|k| p.magnitude[k].map(|m| m[a][a])),
            });
        }
        figure(
            out,
            plots::line_chart(&c),
            &format!(
                "Named point {} at ({}) m: transmissibility of each axis for base motion along that axis.",
                p.name,
                v3(&p.position_m, 3)
            ),
        );
    }
}

fn response(out: &mut String, r: &ResponseResult) {
    let _ = write!(
        out,
        "<p>Inputs: {} tonal bands with a deck level, {} without (transmissibility only), {} broadband; {} samples per band; CoG in deck axes ({}) m.</p>",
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
    let weighted = |w: &analysis::response::Weighted, d: usize| {
        if w.assessed {
            sig(w.value, d)
        } else {
            "not assessed".into()
        }
    };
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
    // Response against deck: each band with a known level, deck (dots) and response at the
    // band's worst frequency (crosses), per axis.
    for p in &r.points {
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
    if !r.singular_frequencies_hz.is_empty() {
        let list: Vec<String> = r
            .singular_frequencies_hz
            .iter()
            .map(|f| sig(*f, 4))
            .collect();
        let _ = write!(out, "<p>Singular, left out: {} Hz.</p>", list.join(", "));
    }
}

fn approval(out: &mut String, r: &ApprovalResult) {
    let verdict = serde_json::to_value(r.verdict)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let use_ = serde_json::to_value(r.use_)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default();
    let _ = write!(
        out,
        r#"<p><span class="verdict {v}">Verdict: {V}</span></p><p>Use: {u}; ISO 6954 guideline {lo}/{hi} mm/s.</p>"#,
        v = esc(&verdict),
        V = esc(&verdict.to_uppercase()),
        u = esc(&use_),
        lo = sig(r.comfort_guideline_mm_per_s[0], 2),
        hi = sig(r.comfort_guideline_mm_per_s[1], 2),
    );
    let rows: Vec<Vec<String>> = r
        .findings
        .iter()
        .map(|f| {
            let sev = serde_json::to_value(f.severity)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            vec![
                format!(r#"<span class="sev-{s}">{s}</span>"#, s = esc(&sev)),
                esc(&f.rule).to_string(),
                f.mode.map_or("—".into(), |m| m.to_string()),
                opt(f.frequency_hz, 4),
                f.band.as_ref().map_or("—".into(), |b| {
                    format!(
                        "{} {}–{}",
                        esc(&b.source),
                        sig(b.min_hz, 4),
                        sig(b.max_hz, 4)
                    )
                }),
                opt(f.margin_percent, 3),
                opt(f.value, 4),
                opt(f.limit, 4),
                esc(&f.message).to_string(),
            ]
        })
        .collect();
    table(
        out,
        "Findings",
        &[
            "Severity",
            "Rule",
            "Mode",
            "f [Hz]",
            "Band [Hz]",
            "Margin [%]",
            "Value",
            "Limit",
            "Message",
        ],
        &rows,
        &[0, 1, 4, 8],
    );
    let rows: Vec<Vec<String>> = r
        .natural_frequencies_hz
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let range = r
                .robustness
                .as_ref()
                .and_then(|rb| rb.frequency_range_hz.get(i))
                .map_or("—".into(), |x| {
                    format!("{}–{}", sig(x[0], 4), sig(x[1], 4))
                });
            vec![
                (i + 1).to_string(),
                sig(*f, 4),
                esc(r.mode_dofs.get(i).map_or("", String::as_str)).to_string(),
                range,
            ]
        })
        .collect();
    table(
        out,
        "Natural frequencies",
        &[
            "Mode",
            "f [Hz]",
            "Dominant",
            "Range over the robustness samples [Hz]",
        ],
        &rows,
        &[2],
    );
    let rows: Vec<Vec<String>> = r
        .bands
        .iter()
        .map(|b| {
            let origin = serde_json::to_value(b.origin)
                .ok()
                .and_then(|v| v.get("type").and_then(Value::as_str).map(str::to_string))
                .unwrap_or_default();
            vec![
                esc(&b.source).to_string(),
                esc(&origin).to_string(),
                sig(b.min_hz, 4),
                sig(b.max_hz, 4),
                if b.primary { "yes".into() } else { "no".into() },
            ]
        })
        .collect();
    table(
        out,
        "Excitation bands checked",
        &["Source", "Origin", "From [Hz]", "To [Hz]", "Primary"],
        &rows,
        &[0, 1],
    );
    if let Some(rb) = &r.robustness {
        let _ = write!(
            out,
            "<p>Robustness: {} of {} samples fail{}.</p>",
            rb.failed_samples,
            rb.samples,
            rb.first_failure
                .as_ref()
                .map_or(String::new(), |(rule, n)| format!(
                    " (first: sample {n}, rule {})",
                    esc(rule)
                ))
        );
    }
    // Frequency map: the bands shaded, each mode at its frequency (dot) with its range over
    // the robustness samples (line).
    let mut c = Chart::new(
        "Natural frequencies against the excitation bands",
        Axis::log("frequency [Hz]"),
        Axis::lin("mode"),
    );
    c.bands = r.bands.iter().map(|b| (b.min_hz, b.max_hz)).collect();
    c.lines.push(Line {
        name: "natural frequency".into(),
        colour: colour(0),
        stroke: Stroke::Dots,
        points: r
            .natural_frequencies_hz
            .iter()
            .enumerate()
            .map(|(i, f)| Some((*f, (i + 1) as f64)))
            .collect(),
    });
    if let Some(rb) = &r.robustness {
        let mut pts = Vec::new();
        for (i, x) in rb.frequency_range_hz.iter().enumerate() {
            let y = (i + 1) as f64;
            pts.extend([Some((x[0], y)), Some((x[1], y)), None]);
        }
        c.lines.push(Line {
            name: "range over samples".into(),
            colour: colour(3),
            stroke: Stroke::Solid,
            points: pts,
        });
    }
    figure(
        out,
        plots::line_chart(&c),
        "Excitation bands (shaded) and the natural frequencies; the resonance rule wants every mode clear of every band by the margin.",
    );
    let rules = serde_json::to_value(&r.rules).unwrap_or(Value::Null);
    if let Some(o) = rules.as_object() {
        let rows: Vec<Vec<String>> = o
            .iter()
            .map(|(k, v)| {
                vec![
                    format!("<code>{}</code>", esc(k)),
                    match v {
                        Value::Number(n) => n.as_f64().map_or(n.to_string(), |x| sig(x, 4)),
                        Value::String(s) => esc(s).to_string(),
                        other => esc(&other.to_string()).to_string(),
                    },
                ]
            })
            .collect();
        table(out, "Rules used", &["Rule", "Value"], &rows, &[0, 1]);
    }
    out.push_str("<h3>Response the comfort rule read</h3>");
    response(out, &r.response);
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

/// A nonlinear curve's legend name: its base amplitude and how it was computed.
fn curve_label(
    base_amplitude_m: f64,
    sweep: Option<analysis::nonlinear::time_domain::SweepDirection>,
) -> String {
    format!(
        "A {} mm {}",
        sig(base_amplitude_m * 1e3, 3),
        sweep_label(sweep)
    )
}

fn sweep_label(s: Option<analysis::nonlinear::time_domain::SweepDirection>) -> &'static str {
    use analysis::nonlinear::time_domain::SweepDirection;
    match s {
        Some(SweepDirection::Up) => "up",
        Some(SweepDirection::Down) => "down",
        None => "continuation",
    }
}

/// Splits one curve into the branches the thesis draws apart (Fig. 4-21): stable period-1
/// points (solid), unstable ones (dashed), and points that are not period-1 steady states
/// (crosses, never joined into the curve). `y` reads a point's value, `state` its
/// `(outcome, stable)`.
fn branches<P>(
    name: &str,
    col: plotters::style::RGBColor,
    pts: &[P],
    f: impl Fn(&P) -> f64,
    y: impl Fn(&P) -> Option<f64>,
    state: impl Fn(&P) -> (PointOutcome, Option<bool>),
) -> Vec<Line> {
    let mut stable = Vec::with_capacity(pts.len());
    let mut unstable = Vec::with_capacity(pts.len());
    let mut other = Vec::new();
    for p in pts {
        let v = y(p).map(|v| (f(p), v));
        match state(p) {
            (PointOutcome::Converged, Some(false)) => {
                stable.push(None);
                unstable.push(v);
            }
            (PointOutcome::Converged, _) => {
                stable.push(v);
                unstable.push(None);
            }
            _ => {
                stable.push(None);
                unstable.push(None);
                other.push(v);
            }
        }
    }
    let mut lines = vec![Line {
        name: name.to_string(),
        colour: col,
        stroke: Stroke::Solid,
        points: stable,
    }];
    if unstable.iter().any(Option::is_some) {
        lines.push(Line {
            name: format!("{name}, unstable"),
            colour: col,
            stroke: Stroke::Dashed,
            points: unstable,
        });
    }
    if other.iter().any(Option::is_some) {
        lines.push(Line {
            name: format!("{name}, not period-1"),
            colour: col,
            stroke: Stroke::Crosses,
            points: other,
        });
    }
    lines
}

fn outcomes_table(out: &mut String, o: &analysis::kinds::nonlinear::OutcomeCounts) {
    table(
        out,
        "Point outcomes",
        &[
            "Converged",
            "Not converged",
            "Stroke exceeded",
            "Subharmonic",
            "Non-periodic",
            "Total",
        ],
        &[vec![
            o.converged.to_string(),
            o.not_converged.to_string(),
            o.stroke_exceeded.to_string(),
            o.subharmonic.to_string(),
            o.non_periodic.to_string(),
            o.total().to_string(),
        ]],
        &[],
    );
}

fn folds_table(out: &mut String, folds: &[analysis::kinds::nonlinear::FoldReport]) {
    if folds.is_empty() {
        out.push_str("<p>No jumps or folds.</p>");
        return;
    }
    let rows: Vec<Vec<String>> = folds
        .iter()
        .map(|j| {
            let kind = serde_json::to_value(j.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_default();
            vec![
                sig(j.base_amplitude_m * 1e3, 3),
                sweep_label(j.sweep).into(),
                esc(&kind).to_string(),
                sig(j.frequency_hz, 4),
                sig(j.response_amplitude_m * 1e3, 4),
                opt(j.next_frequency_hz, 4),
                opt(j.next_response_amplitude_m.map(|x| x * 1e3), 4),
            ]
        })
        .collect();
    table(
        out,
        "Jumps and folds",
        &[
            "A [mm]",
            "Sweep",
            "Kind",
            "f [Hz]",
            "Response [mm]",
            "Next f [Hz]",
            "Next response [mm]",
        ],
        &rows,
        &[1, 2],
    );
}

fn nonlinear_isolator(out: &mut String, r: &IsolatorResult) {
    table(
        out,
        "Isolator",
        &["Quantity", "Value"],
        &[
            vec!["k(0) [N/m]".into(), sig(r.stiffness_at_zero_n_per_m, 4)],
            vec![
                "Linearised natural frequency [Hz]".into(),
                sig(r.natural_frequency_hz, 4),
            ],
            vec!["Damping [N·s/m]".into(), sig(r.damping_n_s_per_m, 4)],
            vec!["Damping ratio".into(), sig(r.damping_ratio, 3)],
            vec!["Stroke limit [m]".into(), sig(r.stroke_limit_m, 4)],
            vec!["Steady-state tolerance".into(), sig(r.steady_tolerance, 2)],
        ],
        &[0],
    );
    outcomes_table(out, &r.outcomes);
    folds_table(out, &r.folds);
    let mut c = Chart::new(
        "Nonlinear transmissibility per base amplitude (thesis Fig. 4-21)",
        Axis::log("frequency [Hz]"),
        Axis::log("transmissibility |z|/A [-]"),
    );
    for (i, cv) in r.curves.iter().enumerate() {
        let name = curve_label(cv.base_amplitude_m, cv.sweep);
        c.lines.extend(branches(
            &name,
            colour(i),
            &cv.points,
            |p| p.frequency_hz,
            |p| p.transmissibility,
            |p| (p.outcome, p.stable),
        ));
    }
    c.lines.push(Line {
        name: "linear, k(0)".into(),
        colour: plotters::style::RGBColor(120, 120, 120),
        stroke: Stroke::Dashed,
        points: r
            .linear_reference
            .iter()
            .map(|p| Some((p.frequency_hz, p.transmissibility)))
            .collect(),
    });
    let fold_pts: Vec<_> = r
        .folds
        .iter()
        .map(|j| Some((j.frequency_hz, j.response_amplitude_m / j.base_amplitude_m)))
        .collect();
    if !fold_pts.is_empty() {
        c.lines.push(Line {
            name: "jump / fold".into(),
            colour: plotters::style::RGBColor(0, 0, 0),
            stroke: Stroke::Dots,
            points: fold_pts,
        });
    }
    figure(out, plots::line_chart(&c), "Stable branches solid, unstable dashed, points that are not period-1 steady states as crosses (never joined into a curve); jumps and folds as black dots; the linear isolator with k(0) for reference.");
}

fn nonlinear_cabin(out: &mut String, r: &CabinResult) {
    let dir = r.base_direction.dof();
    let _ = write!(
        out,
        "<p>Base excitation in {}; NSM mounts: {}.</p>",
        DOF_NAMES[dir],
        r.nsm_mounts
            .iter()
            .zip(&r.stroke_limits_m)
            .map(|(n, s)| format!("{} (stroke ±{} m)", esc(n), sig(*s, 3)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    outcomes_table(out, &r.outcomes);
    folds_table(out, &r.folds);
    if !r.stroke_exceedances.is_empty() {
        let rows: Vec<Vec<String>> = r
            .stroke_exceedances
            .iter()
            .map(|s| {
                vec![
                    sig(s.base_amplitude_m * 1e3, 3),
                    sweep_label(s.sweep).into(),
                    sig(s.frequency_hz, 4),
                    esc(&s.mount).to_string(),
                ]
            })
            .collect();
        table(
            out,
            "Stroke exceeded",
            &["A [mm]", "Sweep", "f [Hz]", "Mount"],
            &rows,
            &[1, 3],
        );
    }
    let mut c = Chart::new(
        &format!(
            "Nonlinear transmissibility in {} per base amplitude",
            DOF_NAMES[dir]
        ),
        Axis::log("frequency [Hz]"),
        Axis::log(&format!("|{}| / A [-]", DOF_NAMES[dir])),
    );
    for (i, cv) in r.curves.iter().enumerate() {
        let name = curve_label(cv.base_amplitude_m, cv.sweep);
        c.lines.extend(branches(
            &name,
            colour(i),
            &cv.points,
            |p| p.frequency_hz,
            |p| p.transmissibility.map(|t| t[dir]),
            |p| (p.outcome, p.stable),
        ));
    }
    // The folds' and jumps' amplitudes are the excited DOF's: marked on this chart only.
    let fold_pts: Vec<_> = r
        .folds
        .iter()
        .map(|j| Some((j.frequency_hz, j.response_amplitude_m / j.base_amplitude_m)))
        .collect();
    if !fold_pts.is_empty() {
        c.lines.push(Line {
            name: "jump / fold".into(),
            colour: plotters::style::RGBColor(0, 0, 0),
            stroke: Stroke::Dots,
            points: fold_pts,
        });
    }
    figure(out, plots::line_chart(&c), "Stable branches solid, unstable dashed, points that are not period-1 steady states as crosses (never joined into a curve); jumps and folds of the excited DOF as black dots.");
    for (pi, name) in r.points.iter().enumerate() {
        let mut c = Chart::new(
            &format!("Point {name}: vertical amplitude"),
            Axis::log("frequency [Hz]"),
            Axis::log("|z| [mm]"),
        );
        for (i, cv) in r.curves.iter().enumerate() {
            let label = curve_label(cv.base_amplitude_m, cv.sweep);
            c.lines.extend(branches(
                &label,
                colour(i),
                &cv.points,
                |p| p.frequency_hz,
                |p| {
                    p.point_amplitude_m
                        .as_ref()
                        .and_then(|a| a.get(pi))
                        .map(|a| a[2] * 1e3)
                },
                |p| (p.outcome, p.stable),
            ));
        }
        figure(
            out,
            plots::line_chart(&c),
            &format!("Peak vertical motion of named point {name}."),
        );
    }
}
