//! Modal analysis of the cabin on its mounts (thesis §2.1.4 eq. 51–55): the numbers only;
//! the `modal` kind (input, summary, warnings, plots) is `kinds::modal`.
//!
//! `K φ = ω² M φ` is solved as a standard symmetric problem: with the Cholesky factor
//! `M = L Lᵀ`, `A = L⁻¹ K L⁻ᵀ` is symmetric, `A ψ = ω² ψ`, and `φ = L⁻ᵀ ψ` is mass-normalised
//! (`Φᵀ M Φ = I`). nalgebra has no generalized symmetric solver, hence the reduction; the
//! eigenvalues come unsorted and are sorted here.

use nalgebra::{Cholesky, LU};
use serde::{Deserialize, Serialize};

use crate::cabin::Cabin;
use crate::dof::{Mat6, Vec6, DOF_NAMES};
use crate::error::InputError;
use crate::STANDARD_GRAVITY_M_PER_S2;

pub mod damping;
pub use damping::{DampingMethod, ModalDamping};

/// Relative size below which an eigenvalue of `L⁻¹ K L⁻ᵀ` counts as zero (a mechanism).
/// Rounding of a well-posed 6×6 problem is ~1e-15 of the largest; 1e-10 leaves margin while
/// any real mount (ω ≥ 1e-5 · ω_max) is still seen as stiffness.
const ZERO_EIGENVALUE_REL: f64 = 1e-10;

/// Sorted eigen-solution of `K φ = ω² M φ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalSolution {
    /// `ω²` [rad²/s²], ascending.
    pub eigenvalues: [f64; 6],
    /// Mass-normalised mode shapes as columns, in the order of `eigenvalues`.
    pub shapes: Mat6,
}

/// Why `K φ = ω² M φ` has no set of six positive frequencies.
#[derive(Debug, Clone, PartialEq)]
pub enum ModalTrouble {
    /// M is not positive definite (cannot happen for a validated cabin).
    MassNotPositiveDefinite,
    /// K is singular: these DOFs (participation ≥ 10 % of a zero-frequency mode) are unrestrained.
    Mechanism(Vec<&'static str>),
    /// K has negative eigenvalues: statically unstable (e.g. an NSM with k(0) < 0) in these DOFs.
    Unstable(Vec<&'static str>),
    /// The eigen-solver did not converge within its iteration cap (matrices far outside the
    /// parsers' bounds, or not finite).
    NoConvergence,
}

/// Solves `K φ = ω² M φ` for symmetric `M` (positive definite) and `K` (thesis eq. 52–53).
pub fn solve(m: &Mat6, k: &Mat6) -> Result<ModalSolution, ModalTrouble> {
    let chol = Cholesky::new(*m).ok_or(ModalTrouble::MassNotPositiveDefinite)?;
    let l = chol.l();
    // A = L⁻¹ K L⁻ᵀ via two triangular solves: Y = L⁻¹ K, A = (L⁻¹ Yᵀ)ᵀ.
    let y = l
        .solve_lower_triangular(k)
        .expect("L has a positive diagonal");
    let a_t = l
        .solve_lower_triangular(&y.transpose())
        .expect("L has a positive diagonal");
    let a = (a_t + a_t.transpose()) * 0.5; // remove rounding asymmetry
    let eig = crate::numerics::eigen::symmetric_eigen(a).ok_or(ModalTrouble::NoConvergence)?;
    let mut order = [0usize, 1, 2, 3, 4, 5];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let lt = l.transpose();
    let mut eigenvalues = [0.0; 6];
    let mut shapes = Mat6::zeros();
    for (c, &i) in order.iter().enumerate() {
        eigenvalues[c] = eig.eigenvalues[i];
        let psi: Vec6 = eig.eigenvectors.column(i).into();
        let phi = lt
            .solve_upper_triangular(&psi)
            .expect("Lᵀ has a positive diagonal");
        shapes.set_column(c, &phi);
    }
    let scale = eigenvalues.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    let zero = ZERO_EIGENVALUE_REL * scale;
    let negative: Vec<usize> = (0..6).filter(|&c| eigenvalues[c] < -zero).collect();
    if !negative.is_empty() {
        return Err(ModalTrouble::Unstable(participating(m, &shapes, &negative)));
    }
    let zeros: Vec<usize> = (0..6).filter(|&c| eigenvalues[c] <= zero).collect();
    if !zeros.is_empty() {
        return Err(ModalTrouble::Mechanism(participating(m, &shapes, &zeros)));
    }
    Ok(ModalSolution {
        eigenvalues,
        shapes,
    })
}

/// DOFs carrying ≥ 10 % of the kinetic energy of the given modes together: the diagonal of the
/// M-orthogonal projector onto their span, so the answer does not depend on how a degenerate
/// (e.g. zero-frequency) eigenspace happened to be split into vectors.
fn participating(m: &Mat6, shapes: &Mat6, cols: &[usize]) -> Vec<&'static str> {
    let mut share = [0.0; 6];
    for &c in cols {
        let phi: Vec6 = shapes.column(c).into();
        let mphi = m * phi;
        for j in 0..6 {
            share[j] += phi[j] * mphi[j];
        }
    }
    (0..6)
        .filter(|&j| share[j] >= 0.1)
        .map(|j| DOF_NAMES[j])
        .collect()
}

/// Kinetic-energy distribution of a mass-normalised mode [%]: `100 φᵢ (M φ)ᵢ` (sums to 100;
/// with products of inertia a rotational entry may hold a small cross term).
pub fn kinetic_energy_percent(m: &Mat6, phi: &Vec6) -> [f64; 6] {
    let mphi = m * phi;
    let total = phi.dot(&mphi);
    let mut e = [0.0; 6];
    for j in 0..6 {
        e[j] = 100.0 * phi[j] * mphi[j] / total + 0.0;
    }
    e
}

/// Sets entries below 1e-12 of the vector's largest magnitude to exactly 0 (and −0.0 to 0):
/// rounding residue like 1e-30 % of kinetic energy in a DOF that symmetry decouples is noise,
/// and an engineer reading the report should see the zero the physics has.
fn chop(v: [f64; 6]) -> [f64; 6] {
    let max = v.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    v.map(|x| if x.abs() < 1e-12 * max { 0.0 } else { x + 0.0 })
}

/// One mode of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Mode {
    /// 1-based, by ascending frequency.
    pub index: usize,
    pub frequency_hz: f64,
    /// Cycles per minute (rpm equivalent), as suppliers quote.
    pub frequency_cpm: f64,
    /// The DOF holding the largest share of the mode's kinetic energy.
    pub dominant_dof: String,
    /// Mode shape scaled so the dominant DOF's entry is 1 (m, rad per unit of that DOF).
    pub shape: [f64; 6],
    /// Mass-normalised shape: `φᵀ M φ = 1`; dominant entry positive.
    pub shape_mass_normalized: [f64; 6],
    /// Kinetic energy per DOF [%], sums to 100: the decoupling measure.
    pub kinetic_energy_percent: [f64; 6],
    /// Effective modal mass per direction, % of the total mass (translations) or of the
    /// inertia about the CoG axis (rotations); each column sums to 100 over the modes.
    pub effective_mass_percent: [f64; 6],
    /// Damping ratio ζ of the mode (viscous mount damping and cabin modal damping), by the
    /// method `damping.method` names: the modal projection `φᵀCφ / (2ωₙ)` where the damping is
    /// near enough proportional (within 1e-4 of the damped eigenproblem, by 5× its
    /// second-order error estimate), else from the damped eigenproblem: the eigenvalue
    /// `λ = −ζωₙ ± iωₙ√(1 − ζ²)` whose shape best matches this mode, `ζ = −Re λ / |λ|`.
    /// `null` when that mode is overdamped (real eigenvalues). Hysteretic loss factors are not
    /// viscous and are not included (they add ≈ η/2 at resonance).
    pub damping_ratio: Option<f64>,
}

/// Static state of one mount under the cabin's weight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MountStatic {
    pub name: String,
    /// Force the mount exerts on the cabin in deck axes [N]; a mount carrying weight has
    /// positive z. Equals `k ⊙ static_deflection_m` (the mount's static stiffness).
    pub static_load_n: [f64; 3],
    /// Mount compression in deck axes [m]: minus the displacement of the cabin at the mount,
    /// so a mount pressed down shows positive z.
    pub static_deflection_m: [f64; 3],
}

/// The `modal` kind's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ModalResult {
    /// Six modes, ascending frequency.
    pub modes: Vec<Mode>,
    pub mounts: Vec<MountStatic>,
    pub total_mass_kg: f64,
    /// Frequency at which frequency-dependent mounts were evaluated [Hz] (null if none).
    pub reference_frequency_hz: Option<f64>,
    /// Static displacement of the CoG under gravity `[x, y, z, rx, ry, rz]` (m, rad).
    pub static_displacement_cog: [f64; 6],
    /// `M` about the CoG (kg, kg·m²), rows in DOF order — for review by hand.
    pub mass_matrix: [[f64; 6]; 6],
    /// `K` at the reference frequency (N/m, N/rad, N·m/rad).
    pub stiffness_matrix: [[f64; 6]; 6],
    /// How the modes' damping ratios were computed, and how far the damping is from
    /// proportional.
    pub damping: ModalDamping,
}

/// Solves the cabin's modal problem, mapping trouble to an input error that names the DOFs.
pub fn solve_cabin(cabin: &Cabin, pointer: &str) -> Result<ModalSolution, InputError> {
    solve_matrices(&cabin.mass_matrix(), &cabin.stiffness_matrix(), pointer)
}

/// What a stored cabin must satisfy beyond its parser: its mounts restrain all six DOFs, so
/// a cabin no analysis can run is refused when it is saved, not first when a job runs. A
/// cabin with NSM mounts is exempt: at k(0) ≈ 0 (quasi-zero stiffness, what an NSM aims at)
/// its linearisation may be singular by design, and the nonlinear kinds take it.
pub fn check_storable(cabin: &Cabin, pointer: &str) -> Result<(), InputError> {
    if cabin.has_nsm_mounts() {
        return Ok(());
    }
    solve_cabin(cabin, pointer).map(|_| ())
}

/// [`solve`] with its trouble turned into an input error naming the DOFs (see [`solve_cabin`]).
fn solve_matrices(m: &Mat6, k: &Mat6, pointer: &str) -> Result<ModalSolution, InputError> {
    solve(m, k).map_err(|t| match t {
        ModalTrouble::MassNotPositiveDefinite => {
            InputError::new(format!("{pointer}/inertia_kg_m2"), "mass matrix is not positive definite")
        }
        ModalTrouble::Mechanism(dofs) => InputError::new(
            format!("{pointer}/mounts"),
            format!(
                "the cabin is a mechanism: the stiffness matrix is singular and nothing restrains {} — give the mounts stiffness in that direction (e.g. horizontal stiffness) or spread them out",
                dofs.join(", ")
            ),
        ),
        ModalTrouble::Unstable(dofs) => InputError::new(
            format!("{pointer}/mounts"),
            format!(
                "the cabin is statically unstable in {}: the stiffness matrix has a negative eigenvalue (an NSM with k(0) = k1 − 2P/L < 0 snaps through)",
                dofs.join(", ")
            ),
        ),
        ModalTrouble::NoConvergence => InputError::new(
            format!("{pointer}/mounts"),
            format!(
                "the eigen-solver did not converge within {} iterations: the mass and stiffness matrices are too badly scaled to solve (check the units of the stiffnesses and the inertia)",
                crate::numerics::eigen::MAX_ITERATIONS
            ),
        ),
    })
}

/// Per-mount static loads and deflections under gravity (see [`statics_with_cog`]).
pub fn statics(cabin: &Cabin) -> Result<Vec<MountStatic>, InputError> {
    statics_with_cog(cabin).map(|(_, m)| m)
}

/// Static equilibrium under gravity (statically indeterminate: `K_s q = W`, `W = −m g e_z`
/// at the CoG; thesis eq. 40–43 for one mount). Returns the CoG displacement and the mounts.
pub fn statics_with_cog(cabin: &Cabin) -> Result<(Vec6, Vec<MountStatic>), InputError> {
    statics_from(cabin, cabin.static_stiffness_matrix())
}

/// [`statics_with_cog`] with the static stiffness matrix `ks` already assembled.
fn statics_from(cabin: &Cabin, ks: Mat6) -> Result<(Vec6, Vec<MountStatic>), InputError> {
    let mut w = Vec6::zeros();
    w[2] = -cabin.mass_kg() * STANDARD_GRAVITY_M_PER_S2;
    let q = LU::new(ks)
        .solve(&w)
        .filter(|q| q.iter().all(|x| x.is_finite()))
        .ok_or_else(|| {
            InputError::new("/cabin/mounts", "the static stiffness matrix is singular: the cabin has no static equilibrium under gravity")
        })?;
    let f = cabin.modal_frequency_hz();
    let mounts = cabin
        .mounts()
        .iter()
        .map(|m| {
            let u = m.transform * q;
            let k = m.static_stiffness(f);
            // `+ 0.0` turns −0.0 into 0.0 so an unloaded axis does not print as "-0.0".
            let d = [-u[0] + 0.0, -u[1] + 0.0, -u[2] + 0.0];
            MountStatic {
                name: m.name.clone(),
                static_load_n: [k[0] * d[0] + 0.0, k[1] * d[1] + 0.0, k[2] * d[2] + 0.0],
                static_deflection_m: d,
            }
        })
        .collect();
    Ok((q, mounts))
}

/// The numbers of the modal report (no text): frequencies, shapes, energies, statics.
pub fn analyse(cabin: &Cabin) -> Result<ModalResult, InputError> {
    let m = cabin.mass_matrix();
    let k = cabin.stiffness_matrix();
    let sol = solve_matrices(&m, &k, "/cabin")?;
    let mut modes = Vec::with_capacity(6);
    for c in 0..6 {
        let mut phi: Vec6 = sol.shapes.column(c).into();
        let ke = kinetic_energy_percent(&m, &phi);
        let dom = (0..6).fold(0, |b, j| if ke[j] > ke[b] { j } else { b });
        if phi[dom] < 0.0 {
            phi = -phi;
        }
        let mphi = m * phi;
        let mut eff = [0.0; 6];
        for j in 0..6 {
            // Participation Γ_j = φᵀ M e_j; effective mass Γ_j² as a share of M_jj.
            eff[j] = 100.0 * mphi[j] * mphi[j] / m[(j, j)];
        }
        let f_hz = sol.eigenvalues[c].sqrt() / (2.0 * std::f64::consts::PI);
        modes.push(Mode {
            damping_ratio: None,
            index: c + 1,
            frequency_hz: f_hz,
            frequency_cpm: 60.0 * f_hz,
            dominant_dof: DOF_NAMES[dom].to_string(),
            shape: chop(std::array::from_fn(|j| phi[j] / phi[dom])),
            shape_mass_normalized: chop(phi.into()),
            kinetic_energy_percent: chop(ke),
            effective_mass_percent: chop(eff),
        });
    }
    let (zetas, damping) = mode_damping(&m, &k, &viscous_damping(cabin, &sol), &sol);
    for (md, z) in modes.iter_mut().zip(zetas) {
        md.damping_ratio = z;
    }
    // Without an NSM the static stiffness is K itself (the same springs at the same
    // frequency: `Mount::static_stiffness` differs only by the mechanism).
    let ks = if cabin.has_nsm_mounts() {
        cabin.static_stiffness_matrix()
    } else {
        k
    };
    let (q, mounts) = statics_from(cabin, ks)?;
    Ok(ModalResult {
        modes,
        mounts,
        total_mass_kg: cabin.mass_kg(),
        reference_frequency_hz: cabin
            .has_dynamic_mounts()
            .then(|| cabin.modal_frequency_hz()),
        static_displacement_cog: q.into(),
        mass_matrix: std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])),
        stiffness_matrix: std::array::from_fn(|i| std::array::from_fn(|j| k[(i, j)])),
        damping,
    })
}

/// The modes' damping ratios: the projection where its error estimate is within
/// [`damping::PROJECTION_TOLERANCE`], the damped eigenproblem otherwise — by Newton per mode,
/// or by the 12×12 eigenvalues where Newton does not settle (see [`damping`]).
pub fn mode_damping(
    m: &Mat6,
    k: &Mat6,
    c: &Mat6,
    sol: &ModalSolution,
) -> ([Option<f64>; 6], ModalDamping) {
    let p = damping::project(c, &sol.shapes, &sol.eigenvalues);
    let (ratios, method) = if damping::projection_suffices(&p) {
        (p.ratios.map(Some), DampingMethod::ModalProjection)
    } else {
        let ratios = damping::newton_ratios(&p.modal_damping, &sol.eigenvalues)
            .map(|z| z.map(Some))
            .unwrap_or_else(|| damping_ratios(m, k, c, &sol.shapes));
        (ratios, DampingMethod::DampedEigenproblem)
    };
    let assessment = ModalDamping {
        method,
        non_proportionality: p.non_proportionality,
        projection_error_estimate: p.error_estimate,
    };
    (ratios, assessment)
}

/// Engine builders' practice: static compressions under one machine may differ by ≤ 2 mm
/// (the modal report warns above it; NSM sizing of a cabin too).
pub const DEFLECTION_SPREAD_LIMIT_M: f64 = 0.002;

/// The cabin's viscous damping: the mounts' dashpots plus, when asked, classical modal
/// damping `M Φ diag(2ζωᵣ) Φᵀ M` (as the transfer functions use it, `frf::LinearSystem`).
fn viscous_damping(cabin: &Cabin, sol: &ModalSolution) -> Mat6 {
    let mut c = cabin.damping_matrix();
    if let Some(zeta) = cabin.modal_damping_ratio().filter(|z| *z > 0.0) {
        let m = cabin.mass_matrix();
        let mut d = Mat6::zeros();
        for r in 0..6 {
            d[(r, r)] = 2.0 * zeta * sol.eigenvalues[r].max(0.0).sqrt();
        }
        let mp = m * sol.shapes;
        c += mp * d * mp.transpose();
    }
    c
}

/// Damping ratio of each undamped mode (columns of `shapes`, mass-normalised) from the
/// damped eigenproblem `(λ² M + λ C + K) φ = 0`, i.e. the eigenvalues of the state-space
/// matrix `[[0, I], [−M⁻¹K, −M⁻¹C]]` (thesis eq. 51–53 with damping). Each underdamped
/// eigenvalue (Im λ > 0) is matched to the undamped mode its shape resembles most (modal
/// assurance criterion `|φᵣᵀ M ψ|² / (φᵣᵀMφᵣ · ψᴴMψ)`, ψ the null vector of
/// `λ²M + λC + K`, greedy by the largest MAC), and gives `ζ = −Re λ / |λ|`. A mode with no
/// underdamped partner is overdamped: `None`.
pub fn damping_ratios(m: &Mat6, k: &Mat6, c: &Mat6, shapes: &Mat6) -> [Option<f64>; 6] {
    use nalgebra::{Complex, SMatrix};
    type C6 = SMatrix<Complex<f64>, 6, 6>;
    let mut out = [None; 6];
    let Some(minv) = m.try_inverse() else {
        return out;
    };
    let mut a = SMatrix::<f64, 12, 12>::zeros();
    a.fixed_view_mut::<6, 6>(0, 6).copy_from(&Mat6::identity());
    a.fixed_view_mut::<6, 6>(6, 0).copy_from(&(-(minv * k)));
    a.fixed_view_mut::<6, 6>(6, 6).copy_from(&(-(minv * c)));
    let Some(all) = crate::numerics::eigen::complex_eigenvalues(a) else {
        return out;
    };
    let lambdas: Vec<Complex<f64>> = all
        .iter()
        .copied()
        .filter(|l| l.im > 1e-9 * l.norm() && l.re.is_finite() && l.im.is_finite())
        .collect();
    // MAC of every damped shape against every undamped mode.
    let mut pairs = Vec::new();
    for (di, &l) in lambdas.iter().enumerate() {
        let q = C6::from_fn(|i, j| {
            Complex::new(m[(i, j)], 0.0) * l * l
                + Complex::new(c[(i, j)], 0.0) * l
                + Complex::new(k[(i, j)], 0.0)
        });
        let Some(svd) = crate::numerics::eigen::svd(q, false, true) else {
            continue;
        };
        let Some(vt) = svd.v_t else { continue };
        let (imin, _) =
            svd.singular_values
                .iter()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |b, (i, v)| if *v < b.1 { (i, *v) } else { b },
                );
        // Null vector ψ = conj(row imin of Vᴴ).
        let psi: Vec<Complex<f64>> = (0..6).map(|j| vt[(imin, j)].conj()).collect();
        let mpsi: Vec<Complex<f64>> = (0..6)
            .map(|i| (0..6).map(|j| psi[j] * m[(i, j)]).sum())
            .collect();
        let psi_m_psi: f64 = (0..6).map(|i| (psi[i].conj() * mpsi[i]).re).sum();
        for r in 0..6 {
            let phi = shapes.column(r);
            let num: Complex<f64> = (0..6).map(|i| mpsi[i] * phi[i]).sum();
            let phi_m_phi = (phi.transpose() * m * phi)[(0, 0)];
            let mac = num.norm_sqr() / (phi_m_phi * psi_m_psi);
            if mac.is_finite() {
                pairs.push((mac, di, r));
            }
        }
    }
    pairs.sort_by(|x, y| y.0.total_cmp(&x.0));
    let mut used = vec![false; lambdas.len()];
    for (_, di, r) in pairs {
        if used[di] || out[r].is_some() {
            continue;
        }
        used[di] = true;
        let l = lambdas[di];
        out[r] = Some(-l.re / l.norm());
    }
    out
}
