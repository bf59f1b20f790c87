//! The cabin specification and its validated model: a rigid body on mounts.
//!
//! "Parse, don't validate": [`Cabin::from_json`] is the only way to build a [`Cabin`], and it
//! checks every rule once, naming the field (JSON pointer) and the rule. The analyses take a
//! `&Cabin` and never re-check.
//!
//! Model (thesis §2.1.4, docs/design.md): 6 DOF about the CoG in deck axes. A mount at
//! `r = p − cog` deflects `u = T q`, `T = [I₃, −skew(r)]`; it is three independent springs
//! (and dampers) along the deck axes, so `K = Σ Tᵀ diag(k) T`, `C = Σ Tᵀ diag(c) T`.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use serde::{Deserialize, Serialize};

use crate::dof::{point_transform, Mat3x6, Mat6, Vec6, DOF_NAMES};
use crate::error::{from_value, Errors, InputError};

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

/// Stiffness of a mount, constant or tabulated over frequency.
#[derive(Debug, Clone, PartialEq)]
pub enum MountStiffness {
    /// `[kx, ky, kz]` [N/m], frequency independent.
    Constant([f64; 3]),
    /// Tabulated `k'(f)`, `η(f)`.
    Table(DynamicTable),
}

/// Validated frequency table; `log_f` caches `ln f` for interpolation.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicTable {
    pub frequencies_hz: Vec<f64>,
    log_f: Vec<f64>,
    pub stiffness_n_per_m: Vec<[f64; 3]>,
    pub loss_factor: Vec<[f64; 3]>,
}

impl DynamicTable {
    /// `(k'(f), η(f), extrapolated)`: linear in `ln f` between table points; outside the table
    /// the end value is held and `extrapolated` is true (the report warns).
    pub fn at(&self, f_hz: f64) -> ([f64; 3], [f64; 3], bool) {
        let n = self.frequencies_hz.len();
        if n == 1 || f_hz <= self.frequencies_hz[0] {
            let extra = f_hz < self.frequencies_hz[0] || (n == 1 && f_hz != self.frequencies_hz[0]);
            return (self.stiffness_n_per_m[0], self.loss_factor[0], extra);
        }
        if f_hz >= self.frequencies_hz[n - 1] {
            let extra = f_hz > self.frequencies_hz[n - 1];
            return (
                self.stiffness_n_per_m[n - 1],
                self.loss_factor[n - 1],
                extra,
            );
        }
        // First index with f_i > f: f lies in [i-1, i].
        let i = self.frequencies_hz.partition_point(|&x| x <= f_hz);
        let (a, b) = (i - 1, i);
        let t = (f_hz.ln() - self.log_f[a]) / (self.log_f[b] - self.log_f[a]);
        let lerp = |x: [f64; 3], y: [f64; 3]| {
            [
                x[0] + t * (y[0] - x[0]),
                x[1] + t * (y[1] - x[1]),
                x[2] + t * (y[2] - x[2]),
            ]
        };
        (
            lerp(self.stiffness_n_per_m[a], self.stiffness_n_per_m[b]),
            lerp(self.loss_factor[a], self.loss_factor[b]),
            false,
        )
    }
}

/// A validated mount.
#[derive(Debug, Clone, PartialEq)]
pub struct Mount {
    pub name: String,
    pub position_m: Vector3<f64>,
    /// `T = [I₃, −skew(p − cog)]`: mount deflection per cabin DOF.
    pub transform: Mat3x6,
    pub stiffness: MountStiffness,
    /// Viscous damping per axis, resolved from `damping_n_s_per_m` or `damping_ratio` [N·s/m].
    pub damping_n_s_per_m: [f64; 3],
    /// Constant hysteretic loss factor per axis (0 when none; tables carry their own).
    pub loss_factor: [f64; 3],
    pub nsm: Option<NsmParams>,
}

/// A validated named point.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    pub name: String,
    pub position_m: Vector3<f64>,
    /// `T = [I₃, −skew(p − cog)]`: translation of the point per cabin DOF.
    pub transform: Mat3x6,
}

/// A validated cabin: only [`Cabin::from_json`] builds one, and its fields are read through
/// the accessors of the same names, so a `Cabin` stays what was validated.
#[derive(Debug, Clone, PartialEq)]
pub struct Cabin {
    name: Option<String>,
    mass_kg: f64,
    cog_m: Vector3<f64>,
    /// Inertia tensor about the CoG in deck axes (off-diagonals = −products) [kg·m²].
    inertia_kg_m2: Matrix3<f64>,
    mounts: Vec<Mount>,
    points: Vec<NamedPoint>,
    reference_frequency_hz: Option<f64>,
    modal_damping_ratio: Option<f64>,
    /// Notes for the report (e.g. extrapolated mount data at the reference frequency).
    warnings: Vec<String>,
}

impl Cabin {
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// Total mass [kg], > 0.
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }

    /// Centre of gravity in deck axes [m].
    pub fn cog_m(&self) -> Vector3<f64> {
        self.cog_m
    }

    /// Inertia tensor about the CoG in deck axes (off-diagonals = −products) [kg·m²];
    /// positive definite.
    pub fn inertia_kg_m2(&self) -> Matrix3<f64> {
        self.inertia_kg_m2
    }

    /// At least one mount, names unique.
    pub fn mounts(&self) -> &[Mount] {
        &self.mounts
    }

    pub fn points(&self) -> &[NamedPoint] {
        &self.points
    }

    pub fn reference_frequency_hz(&self) -> Option<f64> {
        self.reference_frequency_hz
    }

    /// Classical modal damping ratio in [0, 1), if given.
    pub fn modal_damping_ratio(&self) -> Option<f64> {
        self.modal_damping_ratio
    }

    /// Notes for the report (e.g. extrapolated mount data at the reference frequency).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
}

fn check_name(errs: &mut Errors, pointer: &str, name: &str, seen: &mut Vec<String>, what: &str) {
    if name.trim().is_empty() {
        errs.push(pointer, format!("{what} name must not be empty"));
    } else if seen.iter().any(|s| s == name) {
        errs.push(
            pointer,
            format!("{what} name `{name}` is used twice; names must be unique"),
        );
    } else {
        seen.push(name.to_string());
    }
}

fn check_vec3(errs: &mut Errors, pointer: &str, v: &[f64; 3]) -> bool {
    let mut ok = true;
    for (i, x) in v.iter().enumerate() {
        ok &= errs.finite(&format!("{pointer}/{i}"), *x);
    }
    ok
}

fn check_nonneg3(errs: &mut Errors, pointer: &str, v: &[f64; 3], what: &str) {
    for (i, x) in v.iter().enumerate() {
        let p = format!("{pointer}/{i}");
        if errs.finite(&p, *x) {
            errs.rule(&p, *x >= 0.0, format!("{what} must be ≥ 0"));
        }
    }
}

impl Cabin {
    /// Parses and validates a cabin spec. `base` is the JSON pointer of `value` in the whole
    /// input (`"/cabin"` inside a job input, `""` for a stored spec).
    pub fn from_json(value: &serde_json::Value, base: &str) -> Result<Cabin, InputError> {
        let spec: CabinSpec = from_value(value, base)?;
        Cabin::from_spec(&spec, base)
    }

    /// Validates an already deserialised spec (see [`Cabin::from_json`]).
    pub fn from_spec(spec: &CabinSpec, base: &str) -> Result<Cabin, InputError> {
        let mut errs = Errors::default();
        let p = |s: &str| format!("{base}/{s}");

        if errs.finite(&p("mass_kg"), spec.mass_kg) {
            errs.rule(&p("mass_kg"), spec.mass_kg > 0.0, "mass must be > 0");
        }
        let cog_ok = check_vec3(&mut errs, &p("cog_m"), &spec.cog_m);

        let inertia = match (&spec.inertia_kg_m2, &spec.box_m) {
            (Some(_), Some(_)) => {
                errs.push(p("box_m"), "give either inertia_kg_m2 or box_m, not both");
                None
            }
            (None, None) => {
                errs.push(
                    p("inertia_kg_m2"),
                    "required: the inertia tensor about the CoG (or box_m for a uniform box)",
                );
                None
            }
            (None, Some(b)) => {
                let mut ok = true;
                for (i, x) in b.iter().enumerate() {
                    let q = format!("{}/{i}", p("box_m"));
                    ok &=
                        errs.finite(&q, *x) && errs.rule(&q, *x > 0.0, "box dimension must be > 0");
                }
                if spec.inertia_convention != InertiaConvention::Tensor {
                    errs.push(
                        p("inertia_convention"),
                        "applies to inertia_kg_m2 only, not to box_m",
                    );
                }
                (ok && spec.mass_kg > 0.0).then(|| {
                    // Uniform box about its centre (thesis §4.3 models the OC as a rigid block).
                    let m = spec.mass_kg / 12.0;
                    Matrix3::from_diagonal(&Vector3::new(
                        m * (b[1] * b[1] + b[2] * b[2]),
                        m * (b[0] * b[0] + b[2] * b[2]),
                        m * (b[0] * b[0] + b[1] * b[1]),
                    ))
                })
            }
            (Some(i), None) => {
                validate_inertia(&mut errs, &p("inertia_kg_m2"), i, spec.inertia_convention)
            }
        };

        if spec.mounts.is_empty() {
            errs.push(p("mounts"), "at least one mount is required");
        }
        let n_mounts = spec.mounts.len().max(1) as f64;
        let mut names = Vec::new();
        let mut mounts = Vec::with_capacity(spec.mounts.len());
        let mut any_table = false;
        let mut warnings = Vec::new();
        if let Some(f) = spec.reference_frequency_hz {
            if errs.finite(&p("reference_frequency_hz"), f) {
                errs.rule(
                    &p("reference_frequency_hz"),
                    f > 0.0,
                    "reference frequency must be > 0",
                );
            }
        }
        if let Some(z) = spec.modal_damping_ratio {
            if errs.finite(&p("modal_damping_ratio"), z) {
                errs.rule(
                    &p("modal_damping_ratio"),
                    (0.0..1.0).contains(&z),
                    "modal damping ratio must be in [0, 1)",
                );
            }
        }
        let f_ref = spec
            .reference_frequency_hz
            .filter(|f| f.is_finite() && *f > 0.0);

        for (i, ms) in spec.mounts.iter().enumerate() {
            let mp = format!("{}/{i}", p("mounts"));
            check_name(
                &mut errs,
                &format!("{mp}/name"),
                &ms.name,
                &mut names,
                "mount",
            );
            let pos_ok = check_vec3(&mut errs, &format!("{mp}/position_m"), &ms.position_m);
            let stiffness = match (&ms.stiffness_n_per_m, &ms.dynamic_stiffness) {
                (Some(_), Some(_)) => {
                    errs.push(
                        format!("{mp}/dynamic_stiffness"),
                        "give either stiffness_n_per_m or dynamic_stiffness, not both",
                    );
                    None
                }
                (None, None) if ms.nsm.is_some() => {
                    errs.push(
                        format!("{mp}/stiffness_n_per_m"),
                        "required: horizontal stiffness [kx, ky, kz] beside the NSM (kz usually 0)",
                    );
                    None
                }
                (None, None) => {
                    errs.push(
                        format!("{mp}/stiffness_n_per_m"),
                        "required: [kx, ky, kz] in N/m (or dynamic_stiffness)",
                    );
                    None
                }
                (Some(k), None) => {
                    check_nonneg3(
                        &mut errs,
                        &format!("{mp}/stiffness_n_per_m"),
                        k,
                        "stiffness",
                    );
                    Some(MountStiffness::Constant(*k))
                }
                (None, Some(t)) => {
                    any_table = true;
                    validate_table(
                        &mut errs,
                        &format!("{mp}/dynamic_stiffness"),
                        t,
                        ms.loss_factor.map(|l| l.get()),
                    )
                    .map(MountStiffness::Table)
                }
            };
            let loss = ms.loss_factor.map(|l| l.get()).unwrap_or([0.0; 3]);
            if let Some(l) = ms.loss_factor {
                let lp = format!("{mp}/loss_factor");
                match l {
                    PerAxis::Same(v) => {
                        if errs.finite(&lp, v) {
                            errs.rule(&lp, v >= 0.0, "loss factor must be ≥ 0");
                        }
                    }
                    PerAxis::Each(v) => check_nonneg3(&mut errs, &lp, &v, "loss factor"),
                }
            }
            if let Some(nsm) = &ms.nsm {
                let np = format!("{mp}/nsm");
                let q = |name: &str| format!("{np}/{name}");
                errs.positive(&q("main_stiffness_n_per_m"), nsm.main_stiffness_n_per_m);
                errs.non_negative(
                    &q("secondary_stiffness_n_per_m"),
                    nsm.secondary_stiffness_n_per_m,
                );
                errs.positive(&q("bar_length_m"), nsm.bar_length_m);
                errs.non_negative(&q("preload_compression_m"), nsm.preload_compression_m);
            }
            // Damping: viscous coefficients or a ratio, not both; a loss factor may come with either.
            let damping = match (&ms.damping_n_s_per_m, ms.damping_ratio) {
                (Some(_), Some(_)) => {
                    errs.push(
                        format!("{mp}/damping_ratio"),
                        "give either damping_n_s_per_m or damping_ratio, not both",
                    );
                    [0.0; 3]
                }
                (Some(c), None) => {
                    check_nonneg3(&mut errs, &format!("{mp}/damping_n_s_per_m"), c, "damping");
                    *c
                }
                (None, Some(z)) => {
                    let zp = format!("{mp}/damping_ratio");
                    if errs.finite(&zp, z) {
                        errs.rule(
                            &zp,
                            (0.0..=10.0).contains(&z),
                            "damping ratio must be in [0, 10]",
                        );
                    }
                    [0.0; 3] // resolved below, once the stiffness is known
                }
                (None, None) => [0.0; 3],
            };
            if let (Some(stiffness), true) = (stiffness, pos_ok && cog_ok) {
                let r = Vector3::from(ms.position_m) - Vector3::from(spec.cog_m);
                let mut m = Mount {
                    name: ms.name.clone(),
                    position_m: Vector3::from(ms.position_m),
                    transform: point_transform(&r),
                    stiffness,
                    damping_n_s_per_m: damping,
                    loss_factor: loss,
                    nsm: ms.nsm,
                };
                if let Some(z) = ms.damping_ratio {
                    // Per-mount ζ: c = 2ζ√(k·m/N) per direction, k the mount's dynamic stiffness
                    // at the reference frequency (for an NSM: its k(0) in parallel).
                    if spec.mass_kg > 0.0 && spec.mass_kg.is_finite() {
                        let (k, _, _) = m.stiffness_at(f_ref.unwrap_or(1.0));
                        for (c, kd) in m.damping_n_s_per_m.iter_mut().zip(k) {
                            *c = 2.0 * z * (kd.max(0.0) * spec.mass_kg / n_mounts).sqrt();
                        }
                    }
                }
                mounts.push(m);
            }
        }
        if any_table && spec.reference_frequency_hz.is_none() {
            errs.push(p("reference_frequency_hz"), "required when a mount has dynamic_stiffness: the frequency at which the modal analysis and the statics evaluate it");
        }

        let mut pnames = Vec::new();
        let mut points = Vec::with_capacity(spec.points.len());
        for (i, ps) in spec.points.iter().enumerate() {
            let pp = format!("{}/{i}", p("points"));
            check_name(
                &mut errs,
                &format!("{pp}/name"),
                &ps.name,
                &mut pnames,
                "point",
            );
            if check_vec3(&mut errs, &format!("{pp}/position_m"), &ps.position_m) && cog_ok {
                let r = Vector3::from(ps.position_m) - Vector3::from(spec.cog_m);
                points.push(NamedPoint {
                    name: ps.name.clone(),
                    position_m: Vector3::from(ps.position_m),
                    transform: point_transform(&r),
                });
            }
        }
        errs.into_result()?;

        if let Some(f) = f_ref {
            for m in &mounts {
                if let MountStiffness::Table(t) = &m.stiffness {
                    if t.at(f).2 {
                        warnings.push(format!(
                            "mount `{}`: the reference frequency {f} Hz is outside its table ({}–{} Hz); the end value is used",
                            m.name, t.frequencies_hz[0], t.frequencies_hz[t.frequencies_hz.len() - 1]
                        ));
                    }
                }
            }
        }
        Ok(Cabin {
            name: spec.name.clone(),
            mass_kg: spec.mass_kg,
            cog_m: Vector3::from(spec.cog_m),
            inertia_kg_m2: inertia.expect("validated above"),
            mounts,
            points,
            reference_frequency_hz: spec.reference_frequency_hz,
            modal_damping_ratio: spec.modal_damping_ratio,
            warnings,
        })
    }

    /// `M = diag(m, m, m, J)` about the CoG (thesis eq. 44, 48).
    pub fn mass_matrix(&self) -> Mat6 {
        let mut m = Mat6::zeros();
        for i in 0..3 {
            m[(i, i)] = self.mass_kg;
        }
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&self.inertia_kg_m2);
        m
    }

    /// Frequency at which the modal analysis evaluates the mounts [Hz] (frequency-dependent
    /// mounts only; constant mounts do not depend on it).
    pub fn modal_frequency_hz(&self) -> f64 {
        self.reference_frequency_hz.unwrap_or(1.0)
    }

    /// Linear stiffness at the reference frequency, NSM mounts by their `k(0)`:
    /// `K = Σ Tᵀ diag(k) T` (docs/design.md, Modal analysis).
    pub fn stiffness_matrix(&self) -> Mat6 {
        let f = self.modal_frequency_hz();
        self.assemble(|m| m.stiffness_at(f).0)
    }

    /// As [`Cabin::stiffness_matrix`] but without the NSM's contribution (the nonlinear
    /// analyses add the mechanism's force themselves).
    pub fn stiffness_matrix_without_nsm(&self) -> Mat6 {
        let f = self.modal_frequency_hz();
        self.assemble(|m| m.linear_stiffness_at(f).0)
    }

    /// Stiffness for the statics under gravity: an NSM mount carries its load on the main
    /// spring k1 alone (the mechanism is set to zero force at the loaded position).
    pub fn static_stiffness_matrix(&self) -> Mat6 {
        let f = self.modal_frequency_hz();
        self.assemble(|m| m.static_stiffness(f))
    }

    /// Viscous damping `C = Σ Tᵀ diag(c) T` (without modal damping).
    pub fn damping_matrix(&self) -> Mat6 {
        self.assemble(|m| m.damping_n_s_per_m)
    }

    /// `Σ Tᵀ diag(d(mount)) T`.
    pub fn assemble(&self, d: impl Fn(&Mount) -> [f64; 3]) -> Mat6 {
        let mut k = Mat6::zeros();
        for m in &self.mounts {
            let v = d(m);
            for (axis, &kd) in v.iter().enumerate() {
                if kd != 0.0 {
                    let t: Vec6 = m.transform.row(axis).transpose();
                    k += (t * t.transpose()) * kd;
                }
            }
        }
        k
    }

    /// A copy with each mount's stiffness scaled per axis by `factors[mount]` (robustness
    /// studies; damping is kept as it was resolved). For an NSM mount the vertical factor
    /// scales its tuned `k(0)` (linear spring plus mechanism, thesis eq. 72), not k1: the
    /// preload is set on installation, and ±20 % on k1 would swing k(0) through zero.
    pub fn with_stiffness_factors(&self, factors: &[[f64; 3]]) -> Cabin {
        let mut c = self.clone();
        for (m, f) in c.mounts.iter_mut().zip(factors) {
            let k0 = m.nsm.map_or(0.0, |n| n.stiffness_at_zero_n_per_m());
            // k_lin' + k0 = f (k_lin + k0) for an NSM mount, k_lin' = f k_lin otherwise.
            let scale = |k: &mut [f64; 3]| {
                k[0] *= f[0];
                k[1] *= f[1];
                k[2] = f[2] * (k[2] + k0) - k0;
            };
            match &mut m.stiffness {
                MountStiffness::Constant(k) => scale(k),
                MountStiffness::Table(t) => t.stiffness_n_per_m.iter_mut().for_each(scale),
            }
        }
        c
    }

    /// Whether any mount's stiffness depends on frequency.
    pub fn has_dynamic_mounts(&self) -> bool {
        self.mounts
            .iter()
            .any(|m| matches!(m.stiffness, MountStiffness::Table(_)))
    }
}

impl Mount {
    /// Linear springs only (no NSM): `(k'(f), η(f), extrapolated)`.
    pub fn linear_stiffness_at(&self, f_hz: f64) -> ([f64; 3], [f64; 3], bool) {
        match &self.stiffness {
            MountStiffness::Constant(k) => (*k, self.loss_factor, false),
            MountStiffness::Table(t) => {
                let (k, eta, extra) = t.at(f_hz);
                (k, eta, extra)
            }
        }
    }

    /// Dynamic stiffness with an NSM's `k(0)` added vertically: `(k'(f), η(f), extrapolated)`.
    /// The loss factor acts on the linear springs only (the NSM is a steel mechanism), so the
    /// returned vertical η is scaled to give the same hysteretic part `k_lin η`.
    pub fn stiffness_at(&self, f_hz: f64) -> ([f64; 3], [f64; 3], bool) {
        let (mut k, mut eta, extra) = self.linear_stiffness_at(f_hz);
        if let Some(nsm) = &self.nsm {
            let k_lin = k[2];
            k[2] += nsm.stiffness_at_zero_n_per_m();
            eta[2] = if k[2] != 0.0 {
                eta[2] * k_lin / k[2]
            } else {
                0.0
            };
        }
        (k, eta, extra)
    }

    /// Static stiffness: linear springs at `f_hz`, an NSM by its main spring k1.
    pub fn static_stiffness(&self, f_hz: f64) -> [f64; 3] {
        let (mut k, _, _) = self.linear_stiffness_at(f_hz);
        if let Some(nsm) = &self.nsm {
            k[2] += nsm.main_stiffness_n_per_m;
        }
        k
    }
}

/// Inertia rules: finite, symmetric (by construction), positive definite, and the principal
/// moments satisfy the triangle inequalities `I₁ + I₂ ≥ I₃` (any real mass distribution does:
/// `I₁ + I₂ − I₃ = 2∫x₃² dm ≥ 0`).
fn validate_inertia(
    errs: &mut Errors,
    pointer: &str,
    i: &InertiaSpec,
    conv: InertiaConvention,
) -> Option<Matrix3<f64>> {
    let vals = [
        ("ixx", i.ixx),
        ("iyy", i.iyy),
        ("izz", i.izz),
        ("ixy", i.ixy),
        ("ixz", i.ixz),
        ("iyz", i.iyz),
    ];
    let mut ok = true;
    for (name, v) in vals {
        ok &= errs.finite(&format!("{pointer}/{name}"), v);
    }
    for (name, v) in &vals[..3] {
        if v.is_finite() {
            ok &= errs.rule(
                &format!("{pointer}/{name}"),
                *v > 0.0,
                "moment of inertia must be > 0",
            );
        }
    }
    if !ok {
        return None;
    }
    let s = match conv {
        InertiaConvention::Tensor => 1.0,
        InertiaConvention::Products => -1.0,
    };
    let j = Matrix3::new(
        i.ixx,
        s * i.ixy,
        s * i.ixz,
        s * i.ixy,
        i.iyy,
        s * i.iyz,
        s * i.ixz,
        s * i.iyz,
        i.izz,
    );
    let eig = SymmetricEigen::new(j);
    let mut p = [eig.eigenvalues[0], eig.eigenvalues[1], eig.eigenvalues[2]];
    p.sort_by(f64::total_cmp);
    let scale = p[2].abs().max(f64::MIN_POSITIVE);
    if p[0] <= 1e-12 * scale {
        errs.push(
            pointer,
            format!(
                "inertia tensor is not positive definite (principal moments {:.6e}, {:.6e}, {:.6e} kg·m²); check the signs of the off-diagonal entries and inertia_convention",
                p[0], p[1], p[2]
            ),
        );
        return None;
    }
    // Triangle inequality on the principal moments; a relative 1e-9 lets a thin plate
    // (equality) through while rejecting impossible bodies.
    if p[0] + p[1] < p[2] * (1.0 - 1e-9) {
        errs.push(
            pointer,
            format!(
                "principal moments {:.6e}, {:.6e}, {:.6e} kg·m² violate the triangle inequality I1 + I2 ≥ I3: no rigid body has this inertia",
                p[0], p[1], p[2]
            ),
        );
        return None;
    }
    Some(j)
}

fn validate_table(
    errs: &mut Errors,
    pointer: &str,
    t: &DynamicStiffnessSpec,
    constant_loss: Option<[f64; 3]>,
) -> Option<DynamicTable> {
    let n = t.frequencies_hz.len();
    let before = errs.0.len();
    if n == 0 {
        errs.push(
            format!("{pointer}/frequencies_hz"),
            "at least one frequency is required",
        );
        return None;
    }
    for (i, f) in t.frequencies_hz.iter().enumerate() {
        let q = format!("{pointer}/frequencies_hz/{i}");
        if errs.finite(&q, *f)
            && errs.rule(
                &q,
                *f > 0.0,
                "frequency must be > 0 (the table is interpolated in log f)",
            )
        {
            errs.rule(
                &q,
                !(i > 0 && *f <= t.frequencies_hz[i - 1]),
                "frequencies must be strictly increasing",
            );
        }
    }
    if t.stiffness_n_per_m.len() != n {
        errs.push(
            format!("{pointer}/stiffness_n_per_m"),
            format!(
                "needs one [kx, ky, kz] per frequency: {n} expected, {} given",
                t.stiffness_n_per_m.len()
            ),
        );
    }
    for (i, k) in t.stiffness_n_per_m.iter().enumerate() {
        check_nonneg3(
            errs,
            &format!("{pointer}/stiffness_n_per_m/{i}"),
            k,
            "stiffness",
        );
    }
    if let Some(l) = &t.loss_factor {
        if constant_loss.is_some() {
            errs.push(
                format!("{pointer}/loss_factor"),
                "give the loss factor either in the table or as the mount's loss_factor, not both",
            );
        }
        if l.len() != n {
            errs.push(
                format!("{pointer}/loss_factor"),
                format!(
                    "needs one [ηx, ηy, ηz] per frequency: {n} expected, {} given",
                    l.len()
                ),
            );
        }
        for (i, e) in l.iter().enumerate() {
            check_nonneg3(
                errs,
                &format!("{pointer}/loss_factor/{i}"),
                e,
                "loss factor",
            );
        }
    }
    if errs.0.len() != before {
        return None;
    }
    Some(DynamicTable {
        log_f: t.frequencies_hz.iter().map(|f| f.ln()).collect(),
        frequencies_hz: t.frequencies_hz.clone(),
        stiffness_n_per_m: t.stiffness_n_per_m.clone(),
        loss_factor: t
            .loss_factor
            .clone()
            .unwrap_or_else(|| vec![constant_loss.unwrap_or([0.0; 3]); n]),
    })
}

/// Names the DOF with the largest entry of `v` (by magnitude).
pub fn dominant_dof_name(v: &[f64; 6]) -> &'static str {
    let mut best = 0;
    for i in 1..6 {
        if v[i].abs() > v[best].abs() {
            best = i;
        }
    }
    DOF_NAMES[best]
}
