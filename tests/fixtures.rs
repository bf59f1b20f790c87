//! Request bodies shared by the end-to-end tests and `deckvib-bench`, so both exercise the
//! same cabin.

use serde_json::{json, Value};

/// The minimal valid cabin of the brief, with a chosen mass.
pub fn cabin(mass_kg: f64) -> Value {
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [4e5, 4e5, 1e6], "damping_ratio": 0.05});
    json!({
        "mass_kg": mass_kg,
        "cog_m": [0.0, 0.0, 1.2],
        "box_m": [3.0, 2.5, 2.4],
        "mounts": [mount("fl", 1.2, 1.0), mount("fr", 1.2, -1.0), mount("al", -1.2, 1.0), mount("ar", -1.2, -1.0)],
        "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]
    })
}

/// A real, long analysis (about 5 s in the dev profile): the 6-DOF nonlinear transmissibility of a cabin on NSM
/// mounts by time integration, progress reported per frequency point.
pub fn long_analysis(mass_kg: f64) -> Value {
    let k = (2.0 * std::f64::consts::PI).powi(2) * 1000.0;
    let nsm = json!({"main_stiffness_n_per_m": 2.0 * k, "secondary_stiffness_n_per_m": k * 0.3 / 2.0 / 0.1,
                     "bar_length_m": 0.3, "preload_compression_m": 0.1});
    let mount = |name: &str, x: f64, y: f64| json!({"name": name, "position_m": [x, y, 0.0], "stiffness_n_per_m": [k, k, 0.0], "damping_ratio": 0.03, "nsm": nsm});
    json!({"kind": "nonlinear_transmissibility", "input": {
        "cabin": {"mass_kg": mass_kg, "cog_m": [0.0, 0.0, 1.2], "box_m": [3.0, 2.5, 2.4],
                  "mounts": [mount("fl", 1.2, 1.0), mount("fr", 1.2, -1.0), mount("al", -1.2, 1.0), mount("ar", -1.2, -1.0)],
                  "points": [{"name": "chair", "position_m": [0.5, 0.0, 1.0]}]},
        "base_direction": "heave",
        "frequencies_hz": {"start": 0.2, "stop": 10.0, "points": 2000},
        "base_amplitudes_m": [0.005, 0.01, 0.025],
        "sweep": "up",
        "method": "time_domain"
    }})
}

pub fn vessel(name: &str) -> Value {
    json!({"name": name, "vessel_type": "cutter_suction_dredger", "length_overall_m": 86.0,
           "beam_m": 17.0, "depth_m": 4.8, "draught_m": 3.2,
           "cutter": {"blades": 6, "rpm_min": 20.0, "rpm_max": 40.0}})
}
