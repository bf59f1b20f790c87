//! The parser of a cabin: `CabinSpec` → validated [`Cabin`], every rule checked once and
//! every error named by its JSON pointer, in the order of the spec's fields.

use nalgebra::{Matrix3, Vector3};

use super::bounds::{self, at_most};
use super::dynamic::validate_table;
use super::{
    Cabin, CabinSpec, InertiaConvention, InertiaSpec, Mount, MountSpec, MountStiffness, NamedPoint,
    PerAxis,
};
use crate::dof::point_transform;
use crate::error::{from_value, Errors, InputError};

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

/// A position [m]: finite and within [`bounds::LENGTH_M`].
fn check_vec3(errs: &mut Errors, pointer: &str, v: &[f64; 3]) -> bool {
    let mut ok = true;
    for (i, x) in v.iter().enumerate() {
        let p = format!("{pointer}/{i}");
        ok &= errs.finite(&p, *x) && at_most(errs, &p, *x, bounds::LENGTH_M, "m", "a coordinate");
    }
    ok
}

pub(super) fn check_nonneg3(errs: &mut Errors, pointer: &str, v: &[f64; 3], what: &str) {
    for (i, x) in v.iter().enumerate() {
        let p = format!("{pointer}/{i}");
        if errs.finite(&p, *x) {
            errs.rule(&p, *x >= 0.0, format!("{what} must be ≥ 0"));
        }
    }
}

/// [`check_nonneg3`] and at most `max` [`unit`] per axis.
fn check_bounded3(
    errs: &mut Errors,
    pointer: &str,
    v: &[f64; 3],
    what: &str,
    max: f64,
    unit: &str,
) {
    check_nonneg3(errs, pointer, v, what);
    for (i, x) in v.iter().enumerate() {
        if x.is_finite() {
            at_most(errs, &format!("{pointer}/{i}"), *x, max, unit, what);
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

        if errs.finite(&p("mass_kg"), spec.mass_kg)
            && errs.rule(&p("mass_kg"), spec.mass_kg > 0.0, "mass must be > 0")
        {
            let (lo, hi) = bounds::MASS_KG;
            errs.rule(
                &p("mass_kg"),
                (lo..=hi).contains(&spec.mass_kg),
                format!("mass must be within {lo} … {hi:e} kg (got {:e} kg): outside it the matrices are too badly scaled to solve", spec.mass_kg),
            );
        }
        let cog_ok = check_vec3(&mut errs, &p("cog_m"), &spec.cog_m);

        let inertia = resolve_inertia(&mut errs, spec, base);

        if spec.mounts.is_empty() {
            errs.push(p("mounts"), "at least one mount is required");
        }
        let n_mounts = spec.mounts.len().max(1) as f64;
        let mut names = Vec::new();
        let mut mounts = Vec::with_capacity(spec.mounts.len());
        let mut any_table = false;
        check_cabin_options(&mut errs, spec, base);
        let f_ref = spec
            .reference_frequency_hz
            .filter(|f| f.is_finite() && *f > 0.0);

        for (i, ms) in spec.mounts.iter().enumerate() {
            let mp = format!("{}/{i}", p("mounts"));
            let (mount, table) = parse_mount(
                &mut errs, spec, ms, &mp, &mut names, cog_ok, f_ref, n_mounts,
            );
            any_table |= table;
            mounts.extend(mount);
        }
        if any_table && spec.reference_frequency_hz.is_none() {
            errs.push(p("reference_frequency_hz"), "required when a mount has dynamic_stiffness: the frequency at which the modal analysis and the statics evaluate it");
        }

        let points = parse_points(&mut errs, spec, base, cog_ok);
        errs.into_result()?;

        let warnings = f_ref.map_or_else(Vec::new, |f| reference_warnings(&mounts, f));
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
}

/// The inertia tensor about the CoG: given (`inertia_kg_m2`, checked by [`validate_inertia`])
/// or of a uniform box (`box_m`), exactly one of them.
fn resolve_inertia(errs: &mut Errors, spec: &CabinSpec, base: &str) -> Option<Matrix3<f64>> {
    let p = |s: &str| format!("{base}/{s}");
    match (&spec.inertia_kg_m2, &spec.box_m) {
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
                ok &= errs.finite(&q, *x)
                    && errs.rule(&q, *x > 0.0, "box dimension must be > 0")
                    && at_most(errs, &q, *x, bounds::LENGTH_M, "m", "a box dimension");
            }
            if spec.inertia_convention != InertiaConvention::Tensor {
                errs.push(
                    p("inertia_convention"),
                    "applies to inertia_kg_m2 only, not to box_m",
                );
            }
            (ok && spec.mass_kg > 0.0 && spec.mass_kg.is_finite()).then(|| {
                // Uniform box about its centre (thesis §4.3 models the OC as a rigid block).
                let m = spec.mass_kg / 12.0;
                Matrix3::from_diagonal(&Vector3::new(
                    m * (b[1] * b[1] + b[2] * b[2]),
                    m * (b[0] * b[0] + b[2] * b[2]),
                    m * (b[0] * b[0] + b[1] * b[1]),
                ))
            })
        }
        (Some(i), None) => validate_inertia(errs, &p("inertia_kg_m2"), i, spec.inertia_convention),
    }
}

/// The cabin-wide options: the reference frequency (> 0) and the modal damping ratio
/// (in [0, 1)), when given.
fn check_cabin_options(errs: &mut Errors, spec: &CabinSpec, base: &str) {
    let p = |s: &str| format!("{base}/{s}");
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
}

/// One mount at pointer `mp`: its name (unique among `names`), position, stiffness, loss
/// factor, NSM and damping. The mount when all of it is valid (and the cabin's CoG is), and
/// whether its stiffness is a frequency table. A damping ratio is resolved here, per
/// direction, from the mount's stiffness at `f_ref` and the cabin's mass shared by
/// `n_mounts`.
#[allow(clippy::too_many_arguments)]
fn parse_mount(
    errs: &mut Errors,
    spec: &CabinSpec,
    ms: &MountSpec,
    mp: &str,
    names: &mut Vec<String>,
    cog_ok: bool,
    f_ref: Option<f64>,
    n_mounts: f64,
) -> (Option<Mount>, bool) {
    check_name(errs, &format!("{mp}/name"), &ms.name, names, "mount");
    let pos_ok = check_vec3(errs, &format!("{mp}/position_m"), &ms.position_m);
    let (stiffness, table) = mount_stiffness(errs, ms, mp);
    let loss = ms.loss_factor.map(|l| l.get()).unwrap_or([0.0; 3]);
    check_loss_factor_and_nsm(errs, ms, mp);
    let damping = mount_damping(errs, ms, mp);
    let (Some(stiffness), true) = (stiffness, pos_ok && cog_ok) else {
        return (None, table);
    };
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
    (Some(m), table)
}

/// A mount's stiffness: constant (`stiffness_n_per_m`) or a frequency table
/// (`dynamic_stiffness`), exactly one of them; the bool says it is a table.
fn mount_stiffness(errs: &mut Errors, ms: &MountSpec, mp: &str) -> (Option<MountStiffness>, bool) {
    match (&ms.stiffness_n_per_m, &ms.dynamic_stiffness) {
        (Some(_), Some(_)) => {
            errs.push(
                format!("{mp}/dynamic_stiffness"),
                "give either stiffness_n_per_m or dynamic_stiffness, not both",
            );
            (None, false)
        }
        (None, None) if ms.nsm.is_some() => {
            errs.push(
                format!("{mp}/stiffness_n_per_m"),
                "required: horizontal stiffness [kx, ky, kz] beside the NSM (kz usually 0)",
            );
            (None, false)
        }
        (None, None) => {
            errs.push(
                format!("{mp}/stiffness_n_per_m"),
                "required: [kx, ky, kz] in N/m (or dynamic_stiffness)",
            );
            (None, false)
        }
        (Some(k), None) => {
            check_bounded3(
                errs,
                &format!("{mp}/stiffness_n_per_m"),
                k,
                "stiffness",
                bounds::STIFFNESS_N_PER_M,
                "N/m",
            );
            (Some(MountStiffness::Constant(*k)), false)
        }
        (None, Some(t)) => {
            let table = validate_table(
                errs,
                &format!("{mp}/dynamic_stiffness"),
                t,
                ms.loss_factor.map(|l| l.get()),
            )
            .map(MountStiffness::Table);
            (table, true)
        }
    }
}

/// A mount's constant loss factor (≥ 0, one or per axis) and its NSM's parameters.
fn check_loss_factor_and_nsm(errs: &mut Errors, ms: &MountSpec, mp: &str) {
    if let Some(l) = ms.loss_factor {
        let lp = format!("{mp}/loss_factor");
        match l {
            PerAxis::Same(v) => {
                if errs.finite(&lp, v) {
                    errs.rule(&lp, v >= 0.0, "loss factor must be ≥ 0");
                }
            }
            PerAxis::Each(v) => check_nonneg3(errs, &lp, &v, "loss factor"),
        }
    }
    if let Some(nsm) = &ms.nsm {
        let np = format!("{mp}/nsm");
        let q = |name: &str| format!("{np}/{name}");
        // (field, value, > 0 (else ≥ 0), bound, unit, what it is)
        let (k, l) = (bounds::STIFFNESS_N_PER_M, bounds::LENGTH_M);
        let fields = [
            (
                "main_stiffness_n_per_m",
                nsm.main_stiffness_n_per_m,
                true,
                k,
                "N/m",
                "a spring stiffness",
            ),
            (
                "secondary_stiffness_n_per_m",
                nsm.secondary_stiffness_n_per_m,
                false,
                k,
                "N/m",
                "a spring stiffness",
            ),
            (
                "bar_length_m",
                nsm.bar_length_m,
                true,
                l,
                "m",
                "a bar length",
            ),
            (
                "preload_compression_m",
                nsm.preload_compression_m,
                false,
                l,
                "m",
                "a preload compression",
            ),
        ];
        for (name, v, positive, max, unit, what) in fields {
            let p = q(name);
            let ok = if positive {
                errs.positive(&p, v)
            } else {
                errs.non_negative(&p, v)
            };
            if ok {
                at_most(errs, &p, v, max, unit, what);
            }
        }
    }
}

/// Damping: viscous coefficients or a ratio, not both; a loss factor may come with either.
/// The viscous coefficients per axis (zero for a ratio: resolved once the stiffness is known,
/// in [`parse_mount`]).
fn mount_damping(errs: &mut Errors, ms: &MountSpec, mp: &str) -> [f64; 3] {
    match (&ms.damping_n_s_per_m, ms.damping_ratio) {
        (Some(_), Some(_)) => {
            errs.push(
                format!("{mp}/damping_ratio"),
                "give either damping_n_s_per_m or damping_ratio, not both",
            );
            [0.0; 3]
        }
        (Some(c), None) => {
            check_bounded3(
                errs,
                &format!("{mp}/damping_n_s_per_m"),
                c,
                "damping",
                bounds::DAMPING_N_S_PER_M,
                "N·s/m",
            );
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
    }
}

/// The named points: names unique, positions finite; each with its transform about the CoG.
fn parse_points(errs: &mut Errors, spec: &CabinSpec, base: &str, cog_ok: bool) -> Vec<NamedPoint> {
    let mut pnames = Vec::new();
    let mut points = Vec::with_capacity(spec.points.len());
    for (i, ps) in spec.points.iter().enumerate() {
        let pp = format!("{base}/points/{i}");
        check_name(errs, &format!("{pp}/name"), &ps.name, &mut pnames, "point");
        if check_vec3(errs, &format!("{pp}/position_m"), &ps.position_m) && cog_ok {
            let r = Vector3::from(ps.position_m) - Vector3::from(spec.cog_m);
            points.push(NamedPoint {
                name: ps.name.clone(),
                position_m: Vector3::from(ps.position_m),
                transform: point_transform(&r),
            });
        }
    }
    points
}

/// The report's notes on a valid cabin: each mount table the reference frequency `f` lies
/// outside of (its end value is used).
fn reference_warnings(mounts: &[Mount], f: f64) -> Vec<String> {
    let mut warnings = Vec::new();
    for m in mounts {
        if let MountStiffness::Table(t) = &m.stiffness {
            if t.at(f).2 {
                warnings.push(format!(
                    "mount `{}`: the reference frequency {f} Hz is outside its table ({}–{} Hz); the end value is used",
                    m.name, t.frequencies_hz[0], t.frequencies_hz[t.frequencies_hz.len() - 1]
                ));
            }
        }
    }
    warnings
}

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
        let p = format!("{pointer}/{name}");
        ok &= errs.finite(&p, v)
            && at_most(
                errs,
                &p,
                v,
                bounds::INERTIA_KG_M2,
                "kg·m²",
                "an inertia entry",
            );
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
    let Some(eig) = crate::numerics::eigen::symmetric_eigen(j) else {
        errs.push(
            pointer,
            "the inertia tensor could not be diagonalised (its entries are not finite or far too large)",
        );
        return None;
    };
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
