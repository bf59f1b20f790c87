//! The `modal` section of the printable page.

use std::fmt::Write;

use analysis::dof::DOF_NAMES;

use super::{figure, table, v3, Section};
use crate::fmt::{esc, opt, sig};
use crate::plots::{self};
use analysis::modal::{DampingMethod, ModalDamping, ModalResult};

impl Section for ModalResult {
    fn section(&self, out: &mut String) {
        modal(out, self)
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
    let _ = write!(out, "<p>{}</p>", damping_note(&r.damping));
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

/// One sentence on how ζ was computed, so a reader redoing it knows which method to compare.
pub fn damping_note(d: &ModalDamping) -> String {
    let coupling = sig(d.non_proportionality, 3);
    match d.method {
        DampingMethod::ModalProjection => format!(
            "Damping ratios ζ by modal projection φᵀCφ/(2ω): the damping is near proportional (coupling {coupling}; estimated error {}).",
            d.projection_error_estimate.map_or("—".into(), |e| sig(e, 2))
        ),
        DampingMethod::DampedEigenproblem => format!(
            "Damping ratios ζ from the damped eigenproblem: the damping is too far from proportional for the modal projection (coupling {coupling})."
        ),
    }
}
