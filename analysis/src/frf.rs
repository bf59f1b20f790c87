//! Linear transfer functions of the cabin on its mounts (SDOF forms thesis eq. 26–38): the
//! numbers only; the `transmissibility` kind (input, summary, warnings, plots) is
//! `kinds::transmissibility`.
//!
//! Harmonic convention `e^{+iΩt}` (a lag is a negative phase). With the complex stiffness
//! `K*(f) = Σ Tᵀ diag(k'(f)(1 + iη(f))) T` (hysteretic part included) and viscous `C`:
//! - dynamic stiffness `A(Ω) = K* − Ω² M + iΩ C`;
//! - compliance `G(Ω) = A⁻¹` (force/moment at the CoG → motion);
//! - transmissibility `H(Ω) = A⁻¹ (K* + iΩ C)` (base motion `q_b`, referred to the CoG, →
//!   cabin motion; `H_ij` = response in DOF i per unit base motion in DOF j);
//! - a point at `r`: `u = T H q_b`, `T = [I₃, −skew(r)]`.
//!
//! Hot path: fixed-size `SMatrix` everywhere, no allocation per point; per frequency either a
//! sum over the six pole pairs of the state-space form (frequency-independent viscous models,
//! [`superposition`]) or one Gauss–Jordan elimination (hysteretic and tabulated mounts).

use nalgebra::{Complex, SMatrix};
use serde::{Deserialize, Serialize};

use crate::cabin::{Cabin, DynamicTable, MountStiffness};
use crate::dof::{Mat3x6, Mat6, Vec6, DOF_NAMES};
use crate::error::InputError;
use crate::{AnalysisError, Control};

// The complex solves live in `numerics` so that `modal` can share them without a cycle.
pub use crate::numerics::complex_solve::{solve_columns, solve_g_h, CMat6};
/// Complex 3×6 (point translation per base DOF).
pub type CMat3x6 = SMatrix<Complex<f64>, 3, 6>;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

pub mod superposition;
use superposition::Superposition;

/// How H and G were evaluated over the frequencies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum FrfMethod {
    /// Modal superposition of the state-space form: the model is frequency-independent and
    /// viscous (real K, viscous C), so the first-order system was diagonalised once and H and G
    /// are sums over its six pole pairs at each frequency (within 1e-11 of the direct solve,
    /// checked at the resonances and beyond both ends for each cabin).
    ModalSuperposition,
    /// One solve of `A(Ω) X = [B(Ω) | I]` per frequency: hysteretic loss factors, `k′(f)`/`η(f)`
    /// tables, an undamped or overdamped mode, or an eigenvector basis too ill-conditioned for
    /// the superposition to be as accurate.
    DirectSolve,
}

/// SDOF base-excitation transmissibility `X/X_b = (1 + 2iζr) / (1 − r² + 2iζr)`, `r = Ω/ωₙ`
/// (thesis eq. 26 written for `e^{+iΩt}`: the thesis' `−i` belongs to the other convention;
/// magnitude eq. 27 is the same, the phase of eq. 28 changes sign — deckvib keeps e^{+iΩt}).
pub fn sdof_transmissibility(freq_ratio: f64, damping_ratio: f64) -> Complex<f64> {
    let num = Complex::new(1.0, 2.0 * damping_ratio * freq_ratio);
    let den = Complex::new(
        1.0 - freq_ratio * freq_ratio,
        2.0 * damping_ratio * freq_ratio,
    );
    num / den
}

/// SDOF compliance `X/F₀ = 1 / (k − mΩ² + icΩ) = (1/k) / (1 − r² + 2iζr)` (thesis eq. 34;
/// amplitude eq. 37 reads `(2ζr)²` — the thesis prints `(2ζΩωₙ)²`, a typo — and the lag of
/// eq. 38 is `atan(2ζr / (1 − r²))`).
pub fn sdof_compliance(
    stiffness_n_per_m: f64,
    freq_ratio: f64,
    damping_ratio: f64,
) -> Complex<f64> {
    Complex::new(1.0 / stiffness_n_per_m, 0.0)
        / Complex::new(
            1.0 - freq_ratio * freq_ratio,
            2.0 * damping_ratio * freq_ratio,
        )
}

/// A mount whose stiffness depends on frequency: its table and the three axis projectors
/// `t_d t_dᵀ` (`t_d` = row d of T), so `K*(f)` is rebuilt per frequency without allocating.
#[derive(Debug, Clone)]
struct DynamicMount {
    table: DynamicTable,
    projectors: [Mat6; 3],
}

/// The cabin's linear system, assembled once, evaluated at any frequency.
#[derive(Debug, Clone)]
pub struct LinearSystem {
    pub mass: Mat6,
    /// Viscous damping, including classical modal damping when the cabin asks for it.
    pub damping: Mat6,
    /// Complex stiffness of all frequency-independent parts (constant mounts with their loss
    /// factor, NSM `k(0)`).
    constant_stiffness: CMat6,
    dynamic: Vec<DynamicMount>,
    /// The pole–residue form, where the model allows it exactly (see [`FrfMethod`]).
    superposition: Option<Superposition>,
}

/// Transfer matrices at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frf {
    pub transmissibility: CMat6,
    pub compliance: CMat6,
    /// Some mount table was evaluated outside its frequency range.
    pub extrapolated: bool,
}

impl LinearSystem {
    /// Assembles M, C and K* of the cabin. Modal damping (if asked) uses the undamped modes at
    /// the reference frequency: `C_modal = M Φ diag(2ζωᵣ) Φᵀ M` (Φ mass-normalised), which
    /// gives each mode exactly the ratio ζ.
    pub fn new(cabin: &Cabin) -> Result<LinearSystem, InputError> {
        let mass = cabin.mass_matrix();
        let mut damping = cabin.damping_matrix();
        if let Some(zeta) = cabin.modal_damping_ratio().filter(|z| *z > 0.0) {
            let sol = crate::modal::solve_cabin(cabin, "/cabin")?;
            let mut d = Mat6::zeros();
            for r in 0..6 {
                d[(r, r)] = 2.0 * zeta * sol.eigenvalues[r].sqrt();
            }
            let mp = mass * sol.shapes;
            damping += mp * d * mp.transpose();
        }
        let mut constant_stiffness = CMat6::zeros();
        let mut dynamic = Vec::new();
        for m in cabin.mounts() {
            let proj: [Mat6; 3] = std::array::from_fn(|axis| {
                let t: Vec6 = m.transform.row(axis).transpose();
                t * t.transpose()
            });
            match &m.stiffness {
                MountStiffness::Constant(k) => {
                    for axis in 0..3 {
                        let kc = Complex::new(k[axis], k[axis] * m.loss_factor[axis]);
                        constant_stiffness += proj[axis].map(|x| kc * x);
                    }
                }
                MountStiffness::Table(t) => dynamic.push(DynamicMount {
                    table: t.clone(),
                    projectors: proj,
                }),
            }
            if let Some(nsm) = &m.nsm {
                let k0 = nsm.stiffness_at_zero_n_per_m();
                constant_stiffness += proj[2].map(|x| Complex::new(k0 * x, 0.0));
            }
        }
        let superposition = (dynamic.is_empty() && constant_stiffness.iter().all(|k| k.im == 0.0))
            .then(|| Superposition::new(&mass, &damping, &constant_stiffness.map(|k| k.re)))
            .flatten();
        Ok(LinearSystem {
            mass,
            damping,
            constant_stiffness,
            dynamic,
            superposition,
        })
    }

    /// How [`LinearSystem::evaluate`] computes H and G for this cabin.
    pub fn method(&self) -> FrfMethod {
        match self.superposition {
            Some(_) => FrfMethod::ModalSuperposition,
            None => FrfMethod::DirectSolve,
        }
    }

    /// H and G at `f_hz` by the direct solve, whatever [`LinearSystem::method`] says: the
    /// reference the superposition is tested against.
    pub fn evaluate_direct(&self, f_hz: f64) -> Option<Frf> {
        let (a, b, extrapolated) = self.a_and_b(f_hz);
        let (g, h) = solve_g_h(&a, &b)?;
        finite_frf(g, h, extrapolated)
    }

    /// `K*(f)`: constant part plus the tables at `f` (linear in log f).
    #[inline]
    pub fn complex_stiffness(&self, f_hz: f64) -> (CMat6, bool) {
        let mut k = self.constant_stiffness;
        let mut extrapolated = false;
        for d in &self.dynamic {
            let (kv, eta, extra) = d.table.at(f_hz);
            extrapolated |= extra;
            for axis in 0..3 {
                let kc = Complex::new(kv[axis], kv[axis] * eta[axis]);
                let p = &d.projectors[axis];
                for (dst, src) in k.iter_mut().zip(p.iter()) {
                    *dst += kc * *src;
                }
            }
        }
        (k, extrapolated)
    }

    /// `A(Ω) = K* + iΩC − Ω²M` and `B(Ω) = K* + iΩC` at `f_hz` (thesis eq. 26 in 6 DOF:
    /// `H = A⁻¹B`), and whether a mount table was extrapolated there.
    #[inline]
    fn a_and_b(&self, f_hz: f64) -> (CMat6, CMat6, bool) {
        let omega = TWO_PI * f_hz;
        let (k, extrapolated) = self.complex_stiffness(f_hz);
        let mut a = k;
        let mut b = k;
        let w2 = omega * omega;
        for idx in 0..36 {
            let ic = Complex::new(0.0, omega * self.damping[idx]);
            a[idx] += ic - Complex::new(w2 * self.mass[idx], 0.0);
            b[idx] += ic;
        }
        (a, b, extrapolated)
    }

    /// `H(f) e`: the CoG motion per unit base motion `e`, by one solve of `A x = B e` (a
    /// fraction of the work of the whole H, which the response does not need). `None` where
    /// `A` is singular or the result is not finite.
    #[inline]
    pub fn transmit(&self, f_hz: f64, e: &[Complex<f64>; 6]) -> Option<[Complex<f64>; 6]> {
        let (a, b, _) = self.a_and_b(f_hz);
        let be: [Complex<f64>; 6] = std::array::from_fn(|i| (0..6).map(|j| b[(i, j)] * e[j]).sum());
        let [x] = solve_columns(&a, [be])?;
        Some(x)
    }

    /// The first three columns of H (base translations x, y, z), by one solve with three
    /// right-hand sides: what the isolation rule reads.
    #[inline]
    pub fn translation_columns(&self, f_hz: f64) -> Option<[[Complex<f64>; 6]; 3]> {
        let (a, b, _) = self.a_and_b(f_hz);
        solve_columns(
            &a,
            std::array::from_fn(|c| std::array::from_fn(|i| b[(i, c)])),
        )
    }

    /// H and G at `f_hz` by [`LinearSystem::method`]; `None` where `A(Ω)` is singular (an
    /// undamped system exactly at a natural frequency) or the result is not finite.
    #[inline]
    pub fn evaluate(&self, f_hz: f64) -> Option<Frf> {
        let mut slot = None;
        self.evaluate_into(f_hz, &mut slot);
        slot
    }

    /// [`LinearSystem::evaluate`] written into `slot`: the superposition fills the matrices
    /// in place instead of moving 1.2 kB per frequency.
    #[inline]
    fn evaluate_into(&self, f_hz: f64, slot: &mut Option<Frf>) {
        match &self.superposition {
            Some(s) => {
                let frf = slot.insert(Frf {
                    transmissibility: CMat6::zeros(),
                    compliance: CMat6::zeros(),
                    extrapolated: false,
                });
                if !s.at_into(
                    TWO_PI * f_hz,
                    &mut frf.compliance,
                    &mut frf.transmissibility,
                ) {
                    *slot = None;
                }
            }
            None => *slot = self.evaluate_direct(f_hz),
        }
    }

    /// Evaluates every frequency into `out` (cleared first; its capacity is reused, so a
    /// sweep allocates at most once). Reports progress per point and stops when cancelled.
    pub fn sweep(
        &self,
        freqs_hz: &[f64],
        out: &mut Vec<Option<Frf>>,
        ctl: &dyn Control,
    ) -> Result<(), AnalysisError> {
        out.clear();
        out.reserve(freqs_hz.len());
        let n = freqs_hz.len() as f64;
        for (i, &f) in freqs_hz.iter().enumerate() {
            if ctl.is_cancelled() {
                return Err(AnalysisError::Cancelled);
            }
            out.push(None);
            let slot = out.last_mut().expect("pushed just now");
            self.evaluate_into(f, slot);
            ctl.progress((i + 1) as f64 / n);
        }
        Ok(())
    }
}

#[inline]
fn finite_frf(g: CMat6, h: CMat6, extrapolated: bool) -> Option<Frf> {
    // One test on the sum instead of 144: a NaN or an infinity anywhere makes it non-finite
    // (so does an overflow of finite entries, which is as unusable).
    let sum: f64 = g.iter().chain(h.iter()).map(|z| z.re + z.im).sum();
    sum.is_finite().then_some(Frf {
        transmissibility: h,
        compliance: g,
        extrapolated,
    })
}

/// 6×6 matrices per frequency, magnitude and phase; `null` where the system is singular.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct MatrixSeries {
    /// `magnitude[k][i][j]` = |X_ij| at `frequencies_hz[k]`: response in DOF i per unit in DOF j.
    pub magnitude: Vec<Option<[[f64; 6]; 6]>>,
    /// `phase_deg[k][i][j]` = arg X_ij in degrees, (−180, 180]; a lag is negative.
    pub phase_deg: Vec<Option<[[f64; 6]; 6]>>,
}

/// Translation of a named point per unit base motion of each base DOF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PointSeries {
    pub name: String,
    pub position_m: [f64; 3],
    /// `magnitude[k][axis][j]`: |u_axis| (m) per unit base motion in DOF j (m or rad); axis x, y, z.
    pub magnitude: Vec<Option<[[f64; 6]; 3]>>,
    pub phase_deg: Vec<Option<[[f64; 6]; 3]>>,
}

/// Resonance peak of a diagonal transmissibility on the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct DiagonalPeak {
    pub dof: String,
    /// Grid frequency of the largest |H_ii| [Hz].
    pub frequency_hz: f64,
    pub magnitude: f64,
    /// First grid frequency above the peak where |H_ii| < 1 (isolation begins); null if none.
    pub isolation_from_hz: Option<f64>,
}

/// The `transmissibility` kind's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct TransmissibilityResult {
    pub frequencies_hz: Vec<f64>,
    /// `H = (K* − Ω²M + iΩC)⁻¹ (K* + iΩC)`, dimensionless (rotations: rad/rad; cross terms m/rad, rad/m).
    pub transmissibility: MatrixSeries,
    /// `G = (K* − Ω²M + iΩC)⁻¹`: m/N, m/(N·m), rad/N, rad/(N·m) by block; null unless the
    /// input asked for it (`outputs.compliance`).
    pub compliance: Option<MatrixSeries>,
    pub points: Vec<PointSeries>,
    pub peaks: Vec<DiagonalPeak>,
    /// Frequencies at which the dynamic stiffness matrix is singular (undamped resonance).
    pub singular_frequencies_hz: Vec<f64>,
    /// How H and G were evaluated: modal superposition for a frequency-independent viscous
    /// model, the direct solve otherwise.
    pub method: FrfMethod,
}

fn mag_phase<const R: usize>(m: &SMatrix<Complex<f64>, R, 6>) -> ([[f64; 6]; R], [[f64; 6]; R]) {
    let mut mag = [[0.0; 6]; R];
    let mut ph = [[0.0; 6]; R];
    for i in 0..R {
        for j in 0..6 {
            let z = m[(i, j)];
            mag[i][j] = z.norm();
            // arg in (−180, 180]; −0.0 becomes 0.0 so a real positive entry reads 0°.
            ph[i][j] = z.im.atan2(z.re).to_degrees() + 0.0;
        }
    }
    (mag, ph)
}

// The kind's input `outputs`, taken by `analyse` as it is. H is always in the result: its
// peaks, summary and plots are drawn from it.
/// The tables a `transmissibility` report holds beside H.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields, default)]
pub struct TransmissibilityOutputs {
    /// The named points' translations per unit base motion (`points`).
    #[cfg_attr(feature = "openapi", schema(default = true))]
    pub points: bool,
    /// The 6×6 compliance G = (K* − Ω²M + iΩC)⁻¹ at every frequency (`compliance`), as many
    /// numbers again as H; null in the report unless asked for.
    #[cfg_attr(feature = "openapi", schema(default = false))]
    pub compliance: bool,
}

impl TransmissibilityOutputs {
    /// Everything: H, G and the points.
    pub const ALL: TransmissibilityOutputs = TransmissibilityOutputs {
        points: true,
        compliance: true,
    };
}

impl Default for TransmissibilityOutputs {
    fn default() -> Self {
        TransmissibilityOutputs {
            points: true,
            compliance: false,
        }
    }
}

/// Computes the result for a cabin on a grid: H, and G and the points where `outputs` asks.
pub fn analyse(
    cabin: &Cabin,
    freqs_hz: &[f64],
    outputs: TransmissibilityOutputs,
    ctl: &dyn Control,
) -> Result<(TransmissibilityResult, bool), AnalysisError> {
    let sys = LinearSystem::new(cabin)?;
    let mut frfs = Vec::new();
    sys.sweep(freqs_hz, &mut frfs, ctl)?;
    let n = freqs_hz.len();
    let mut h = MatrixSeries {
        magnitude: Vec::with_capacity(n),
        phase_deg: Vec::with_capacity(n),
    };
    let mut g = outputs.compliance.then(|| h.clone());
    let named = if outputs.points { cabin.points() } else { &[] };
    let transforms: Vec<Mat3x6> = named.iter().map(|p| p.transform).collect();
    let mut points: Vec<PointSeries> = named
        .iter()
        .map(|p| PointSeries {
            name: p.name.clone(),
            position_m: p.position_m.into(),
            magnitude: Vec::with_capacity(n),
            phase_deg: Vec::with_capacity(n),
        })
        .collect();
    let mut singular = Vec::new();
    let mut extrapolated = false;
    for (k, frf) in frfs.iter().enumerate() {
        match frf {
            Some(frf) => {
                extrapolated |= frf.extrapolated;
                let (m, p) = mag_phase(&frf.transmissibility);
                h.magnitude.push(Some(m));
                h.phase_deg.push(Some(p));
                if let Some(g) = &mut g {
                    let (m, p) = mag_phase(&frf.compliance);
                    g.magnitude.push(Some(m));
                    g.phase_deg.push(Some(p));
                }
                for (pt, t) in points.iter_mut().zip(&transforms) {
                    let u: CMat3x6 = t.map(|x| Complex::new(x, 0.0)) * frf.transmissibility;
                    let (m, p) = mag_phase(&u);
                    pt.magnitude.push(Some(m));
                    pt.phase_deg.push(Some(p));
                }
            }
            None => {
                singular.push(freqs_hz[k]);
                h.magnitude.push(None);
                h.phase_deg.push(None);
                if let Some(g) = &mut g {
                    g.magnitude.push(None);
                    g.phase_deg.push(None);
                }
                for pt in points.iter_mut() {
                    pt.magnitude.push(None);
                    pt.phase_deg.push(None);
                }
            }
        }
    }
    let peaks = (0..6)
        .filter_map(|i| {
            let mut best: Option<(usize, f64)> = None;
            for (k, m) in h.magnitude.iter().enumerate() {
                if let Some(m) = m {
                    if best.is_none_or(|(_, b)| m[i][i] > b) {
                        best = Some((k, m[i][i]));
                    }
                }
            }
            best.map(|(k, mag)| {
                let isolation_from_hz = (k..n).find_map(|q| {
                    h.magnitude[q].and_then(|m| {
                        (m[i][i] < 1.0 && freqs_hz[q] > freqs_hz[k]).then_some(freqs_hz[q])
                    })
                });
                DiagonalPeak {
                    dof: DOF_NAMES[i].to_string(),
                    frequency_hz: freqs_hz[k],
                    magnitude: mag,
                    isolation_from_hz,
                }
            })
        })
        .collect();
    Ok((
        TransmissibilityResult {
            frequencies_hz: freqs_hz.to_vec(),
            transmissibility: h,
            compliance: g,
            points,
            peaks,
            singular_frequencies_hz: singular,
            method: sys.method(),
        },
        extrapolated,
    ))
}

/// Whether some mount table is evaluated outside its frequency range at `f_hz` (the end value
/// is held there), as [`Frf::extrapolated`] reports it.
pub fn extrapolated_at(cabin: &Cabin, f_hz: f64) -> bool {
    cabin.mounts().iter().any(|m| match &m.stiffness {
        MountStiffness::Table(t) => t.at(f_hz).2,
        MountStiffness::Constant(_) => false,
    })
}
