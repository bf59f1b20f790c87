//! The serde shapes of a cabin specification: what the JSON looks like. Validation is
//! `Cabin::from_json`'s.

use serde::{Deserialize, Serialize};

/// Inertia tensor entries about the CoG [kg·m²].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct InertiaSpec {
    pub ixx: f64,
    pub iyy: f64,
    pub izz: f64,
    #[serde(default)]
    pub ixy: f64,
    #[serde(default)]
    pub ixz: f64,
    #[serde(default)]
    pub iyz: f64,
}

/// How the off-diagonal inertia entries are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum InertiaConvention {
    /// Entries of the inertia tensor: `ixy = −∫xy dm` (default).
    #[default]
    Tensor,
    /// CAD-style products of inertia: `ixy = +∫xy dm`; the tensor entry is its negative.
    Products,
}

/// A scalar or one value per deck axis `[x, y, z]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(untagged)]
pub enum PerAxis {
    Same(f64),
    Each([f64; 3]),
}

impl PerAxis {
    pub fn get(&self) -> [f64; 3] {
        match *self {
            PerAxis::Same(v) => [v; 3],
            PerAxis::Each(v) => v,
        }
    }
}

/// Frequency-dependent mount data in ISO 10846 style: dynamic stiffness `k'(f)` and loss
/// factor `η(f)` per deck axis, tabulated and interpolated linearly in `log f`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct DynamicStiffnessSpec {
    /// Strictly increasing, > 0.
    pub frequencies_hz: Vec<f64>,
    /// `k'(f)` per axis `[kx, ky, kz]` at each frequency [N/m].
    pub stiffness_n_per_m: Vec<[f64; 3]>,
    /// `η(f)` per axis at each frequency (absent: 0, or the mount's constant `loss_factor`).
    #[serde(default)]
    pub loss_factor: Option<Vec<[f64; 3]>>,
}

/// Parameters of a spring-preloaded negative stiffness mechanism used as a mount's vertical
/// element (thesis §4.1.2, eq. 69).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct NsmParams {
    /// Load-bearing main spring k1 [N/m].
    pub main_stiffness_n_per_m: f64,
    /// Preload (secondary) spring k2 of each bar [N/m].
    pub secondary_stiffness_n_per_m: f64,
    /// Bar length L [m].
    pub bar_length_m: f64,
    /// Preload compression Ls of the secondary springs [m]; preload `P = k2 Ls`.
    pub preload_compression_m: f64,
}

impl NsmParams {
    /// Small-deflection stiffness `k(0) = k1 − 2 P / L`, `P = k2 Ls` (thesis eq. 72).
    pub fn stiffness_at_zero_n_per_m(&self) -> f64 {
        self.main_stiffness_n_per_m
            - 2.0 * self.secondary_stiffness_n_per_m * self.preload_compression_m
                / self.bar_length_m
    }
}

/// One isolator as submitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct MountSpec {
    pub name: String,
    /// Position of the mount's elastic centre in deck axes [m].
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub position_m: [f64; 3],
    /// Translational stiffness `[kx, ky, kz]` [N/m]; required unless `dynamic_stiffness` is given.
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub stiffness_n_per_m: Option<[f64; 3]>,
    /// Frequency-dependent stiffness and loss factor (ISO 10846); replaces `stiffness_n_per_m`.
    #[serde(default)]
    pub dynamic_stiffness: Option<DynamicStiffnessSpec>,
    /// Viscous damping `[cx, cy, cz]` [N·s/m].
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub damping_n_s_per_m: Option<[f64; 3]>,
    /// Viscous damping as a ratio: `c = 2ζ√(k·m/N)` per axis, N = number of mounts.
    #[serde(default)]
    pub damping_ratio: Option<f64>,
    /// Hysteretic loss factor η (rubber): stiffness `k(1 + iη)`; scalar or per axis.
    #[serde(default)]
    pub loss_factor: Option<PerAxis>,
    /// A negative stiffness mechanism as the vertical element, in parallel with `stiffness_n_per_m[2]`.
    #[serde(default)]
    pub nsm: Option<NsmParams>,
}

/// A named point of interest (the dredge master's chair, the corners).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    pub name: String,
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub position_m: [f64; 3],
}

/// A cabin specification: rigid body (mass, CoG, inertia) on its mounts, with named points
/// where responses are reported. Units are in the field names; axes x forward, y port, z up.
// The validated model is `Cabin`, built only by `Cabin::from_json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct CabinSpec {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default)]
    pub description: Option<String>,
    #[cfg_attr(feature = "openapi", schema(exclusive_minimum = 0.0))]
    pub mass_kg: f64,
    /// Centre of gravity in deck axes [m].
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub cog_m: [f64; 3],
    /// Inertia about the CoG; or give `box_m` for a uniform box.
    #[serde(default)]
    pub inertia_kg_m2: Option<InertiaSpec>,
    #[serde(default)]
    pub inertia_convention: InertiaConvention,
    /// Outer dimensions `[lx, ly, lz]` of a uniform box centred on the CoG [m].
    #[serde(default)]
    #[cfg_attr(feature = "openapi", schema(min_items = 3, max_items = 3))]
    pub box_m: Option<[f64; 3]>,
    #[cfg_attr(feature = "openapi", schema(min_items = 1))]
    pub mounts: Vec<MountSpec>,
    #[serde(default)]
    pub points: Vec<PointSpec>,
    /// Frequency at which frequency-dependent mounts are evaluated for the modal analysis and
    /// the statics [Hz]. Required when any mount has `dynamic_stiffness`.
    #[serde(default)]
    pub reference_frequency_hz: Option<f64>,
    /// Classical modal damping ratio added to every mode in the transfer functions
    /// (`C += M Φ diag(2ζω) Φᵀ M`).
    #[serde(default)]
    pub modal_damping_ratio: Option<f64>,
}
