//! The 6-DOF cabin with NSM mounts (thesis §4.3.5): the base-excited model in relative
//! coordinates, its sweeps and its slowest decay rate.

use nalgebra::Complex;

use super::sweep::sweep;
use super::{BaseExcited, Signal, Steady, SweepDirection, Swept, TimeDomainOptions};
use crate::dof::{Mat6, Vec6};
use crate::nonlinear::model::{Cabin6, CurvePoint6, PointOutcome};
use crate::{AnalysisError, Control};

/// The cabin in relative coordinates `y = q − q_b`: state `[y (6), ẏ (6)]`,
/// `M ÿ + C ẏ + K_lin y + Σ_e t_e F_e(t_eᵀ y) = A Ω² M e_j sin Ωt` (base rotations disregarded,
/// thesis §4.3.5), precomputed as `ÿ = A Ω² e_j sin Ωt − M⁻¹(C ẏ + K_lin y) − Σ (M⁻¹ t_e) F_e`.
struct Six<'a> {
    cabin: &'a Cabin6,
    base_dof: usize,
    minv_k: Mat6,
    minv_c: Mat6,
    minv_t: Vec<Vec6>,
    sigma: f64,
    omega_ref: f64,
    rot_scale_m: f64,
    /// Absolute DOFs, element strokes, named points' absolute translations (x, y, z each).
    signals: Vec<Signal<12>>,
    minv_c_rows: [f64; 36],
}

impl<'a> Six<'a> {
    fn new(cabin: &'a Cabin6, base_dof: usize) -> Option<Six<'a>> {
        let minv = cabin.mass.try_inverse()?;
        let minv_t = cabin
            .vertical_elements
            .iter()
            .map(|e| minv * e.t_z)
            .collect();
        // Slowest decay of the linearised (k(0)) damped system: σ = min −Re λ of the state
        // matrix [[0, I], [−M⁻¹K0, −M⁻¹C]]; lowest natural frequency from K0 φ = ω² M φ.
        let k0 = cabin.stiffness_at_zero();
        let mut a = nalgebra::SMatrix::<f64, 12, 12>::zeros();
        a.fixed_view_mut::<6, 6>(0, 6).copy_from(&Mat6::identity());
        a.fixed_view_mut::<6, 6>(6, 0).copy_from(&(-(minv * k0)));
        a.fixed_view_mut::<6, 6>(6, 6)
            .copy_from(&(-(minv * cabin.damping)));
        // Without convergence, no decay is known: σ = 0 (the settling estimate then relies on
        // the frequency alone).
        let sigma = crate::numerics::eigen::complex_eigenvalues(a)
            .map_or(0.0, |l| l.iter().fold(f64::INFINITY, |m, l| m.min(-l.re)))
            .max(0.0);
        let omega_ref = crate::modal::solve(&cabin.mass, &k0)
            .map(|s| s.eigenvalues[0].max(0.0).sqrt())
            .unwrap_or(0.0);
        // Rotations are compared with translations through the largest lever arm of the mounts.
        let rot_scale_m = cabin
            .vertical_elements
            .iter()
            .map(|e| (e.t_z[3] * e.t_z[3] + e.t_z[4] * e.t_z[4]).sqrt())
            .fold(0.1f64, f64::max);
        let mut signals = Vec::new();
        for d in 0..6 {
            let mut w = [0.0; 12];
            w[d] = 1.0;
            signals.push(Signal {
                w,
                base: if d == base_dof { 1.0 } else { 0.0 },
            });
        }
        for e in &cabin.vertical_elements {
            let mut w = [0.0; 12];
            w[..6].copy_from_slice(e.t_z.as_slice());
            signals.push(Signal { w, base: 0.0 });
        }
        for (_, tp) in &cabin.points {
            for ax in 0..3 {
                let mut w = [0.0; 12];
                for (i, wi) in w.iter_mut().enumerate().take(6) {
                    *wi = tp[(ax, i)];
                }
                signals.push(Signal {
                    w,
                    base: tp[(ax, base_dof)],
                });
            }
        }
        let minv_c = minv * cabin.damping;
        let minv_c_rows = std::array::from_fn(|k| minv_c[(k / 6, k % 6)]);
        Some(Six {
            cabin,
            base_dof,
            minv_k: minv * cabin.linear_stiffness,
            minv_c,
            signals,
            minv_c_rows,
            minv_t,
            sigma: if sigma.is_finite() { sigma } else { 0.0 },
            omega_ref,
            rot_scale_m,
        })
    }

    fn deflection(&self, e: usize, x: &[f64; 12]) -> f64 {
        let t = &self.cabin.vertical_elements[e].t_z;
        (0..6).map(|i| t[i] * x[i]).sum()
    }
}

impl BaseExcited<12> for Six<'_> {
    #[inline]
    fn rhs(&self, a: f64, w: f64, t: f64, x: &[f64; 12]) -> Option<[f64; 12]> {
        let y = Vec6::from_column_slice(&x[..6]);
        let v = Vec6::from_column_slice(&x[6..]);
        let mut acc = -(self.minv_k * y + self.minv_c * v);
        acc[self.base_dof] += a * w * w * (w * t).sin();
        for (e, el) in self.cabin.vertical_elements.iter().enumerate() {
            let d = el.t_z.dot(&y);
            let mut f = el.element.force_n(d)?;
            if let Some(es) = &el.end_stop {
                f += es.force_and_stiffness(d).0;
            }
            acc -= self.minv_t[e] * f;
        }
        let mut out = [0.0; 12];
        out[..6].copy_from_slice(&x[6..]);
        out[6..].copy_from_slice(acc.as_slice());
        Some(out)
    }
    fn stroke_exceeded(&self, x: &[f64; 12]) -> Option<usize> {
        self.cabin
            .vertical_elements
            .iter()
            .enumerate()
            .find_map(|(e, el)| {
                let lim = if el.end_stop.is_some() {
                    el.element.domain_limit_m()
                } else {
                    el.stroke_limit_m
                };
                (self.deflection(e, x).abs() >= lim).then_some(e)
            })
    }
    fn base_unit(&self) -> [f64; 12] {
        let mut b = [0.0; 12];
        b[self.base_dof] = 1.0;
        b
    }
    fn decay_rate_and_omega(&self) -> (f64, f64) {
        (self.sigma, self.omega_ref)
    }
    fn atol(&self, a: f64, w: f64, rtol: f64) -> [f64; 12] {
        let mut t = [0.0; 12];
        for i in 0..6 {
            let s = if i < 3 { a } else { a / self.rot_scale_m };
            t[i] = rtol * s;
            t[6 + i] = rtol * s * w;
        }
        t
    }
    fn dofs(&self) -> usize {
        6
    }
    fn extrapolation_order(&self) -> usize {
        // The slowest three mode pairs; faster modes have decayed by the time it matters.
        6
    }
    fn signals(&self) -> &[Signal<12>] {
        &self.signals
    }
    fn elements(&self) -> usize {
        self.cabin.vertical_elements.len()
    }
    fn stroke_cutoff_m(&self, e: usize) -> f64 {
        let el = &self.cabin.vertical_elements[e];
        if el.end_stop.is_some() {
            el.element.domain_limit_m()
        } else {
            el.stroke_limit_m
        }
    }
    fn stroke_limit_m(&self, e: usize) -> f64 {
        self.cabin.vertical_elements[e].stroke_limit_m
    }
    fn tangent_minv_k(&self, x: &[f64; 12], out: &mut [f64]) -> Option<()> {
        // M⁻¹(K_lin + Σ t_e t_eᵀ k_e(t_e·y)).
        for (k, o) in out.iter_mut().enumerate().take(36) {
            *o = self.minv_k[(k / 6, k % 6)];
        }
        for (e, el) in self.cabin.vertical_elements.iter().enumerate() {
            let d = self.deflection(e, x);
            let mut k = el.element.stiffness_n_per_m(d)?;
            if let Some(es) = &el.end_stop {
                k += es.force_and_stiffness(d).1;
            }
            let mt = &self.minv_t[e];
            for i in 0..6 {
                let wi = mt[i] * k;
                if wi != 0.0 {
                    for l in 0..6 {
                        out[i * 6 + l] += wi * el.t_z[l];
                    }
                }
            }
        }
        Some(())
    }
    fn minv_c(&self) -> &[f64] {
        &self.minv_c_rows
    }
}

/// Slowest decay rate σ = min(−Re λ) [1/s] of the cabin's transients, linearised about the
/// loaded position (k(0)); 0 when some mode is undamped (or the mass matrix is singular).
pub fn slowest_decay_rate_per_s(cabin: &Cabin6) -> f64 {
    Six::new(cabin, 2).map_or(0.0, |s| {
        if s.sigma > 1e-9 * s.omega_ref {
            s.sigma
        } else {
            0.0
        }
    })
}

/// Frequency sweep of the cabin with NSM mounts, base motion `A sin Ωt` in `base_dof`
/// (0 surge, 1 sway, 2 heave; thesis §4.3.5). Points in ascending frequency order; a point
/// where any mount's relative vertical deflection reaches its stroke limit is
/// `stroke_exceeded` with that mount named, and the next point restarts from rest.
pub fn sweep_6dof(
    cabin: &Cabin6,
    base_dof: usize,
    base_amplitude_m: f64,
    frequencies_hz: &[f64],
    dir: SweepDirection,
    opts: &TimeDomainOptions,
    ctl: &dyn Control,
) -> Result<Vec<CurvePoint6>, AnalysisError> {
    sweep_6dof_with(
        cabin,
        base_dof,
        base_amplitude_m,
        frequencies_hz,
        dir,
        opts,
        ctl,
        &|| {},
    )
}

/// [`sweep_6dof`] with a callback after every point.
#[allow(clippy::too_many_arguments)]
pub fn sweep_6dof_with(
    cabin: &Cabin6,
    base_dof: usize,
    base_amplitude_m: f64,
    frequencies_hz: &[f64],
    dir: SweepDirection,
    opts: &TimeDomainOptions,
    ctl: &dyn Control,
    on_point: &(dyn Fn() + Sync),
) -> Result<Vec<CurvePoint6>, AnalysisError> {
    assert!(
        base_dof < 3,
        "base excitation is a translation: 0 surge, 1 sway, 2 heave"
    );
    let Some(sys) = Six::new(cabin, base_dof) else {
        // A singular mass matrix cannot come from a validated cabin; report every point as
        // not converged rather than panic.
        return Ok(frequencies_hz
            .iter()
            .map(|&f| CurvePoint6 {
                frequency_hz: f,
                response_amplitude: None,
                transmissibility: None,
                point_amplitude_m: None,
                max_relative_stroke_m: None,
                critical_mount: None,
                stable: None,
                floquet_multiplier_max: None,
                floquet_multiplier_critical: None,
                period_multiple: None,
                window_periods: None,
                outcome: PointOutcome::NotConverged,
            })
            .collect());
    };
    sweep(
        &sys,
        base_amplitude_m,
        frequencies_hz,
        dir,
        opts,
        ctl,
        on_point,
    )
}

impl Swept<12> for Six<'_> {
    type Point = CurvePoint6;

    fn static_point(&self, frequency_hz: f64, a: f64) -> CurvePoint6 {
        let d = self.base_dof;
        let mut r = [0.0; 6];
        r[d] = a;
        let mut t = [0.0; 6];
        t[d] = 1.0;
        CurvePoint6 {
            frequency_hz,
            response_amplitude: Some(r),
            transmissibility: Some(t),
            point_amplitude_m: Some(
                self.cabin
                    .points
                    .iter()
                    .map(|(_, tp)| std::array::from_fn(|ax| (tp[(ax, d)] * a).abs()))
                    .collect(),
            ),
            max_relative_stroke_m: Some(0.0),
            critical_mount: None,
            stable: Some(true),
            floquet_multiplier_max: None,
            floquet_multiplier_critical: None,
            period_multiple: Some(1),
            window_periods: Some(1),
            outcome: PointOutcome::Converged,
        }
    }

    fn linear_start(&self, a: f64, w: f64) -> [f64; 12] {
        linear_start_6dof(self.cabin, self.base_dof, a, w).unwrap_or([0.0; 12])
    }

    fn point(
        &self,
        frequency_hz: f64,
        a: f64,
        s: &Steady<12>,
        _opts: &TimeDomainOptions,
    ) -> CurvePoint6 {
        let critical_mount = self
            .cabin
            .vertical_elements
            .get(s.peak_stroke.1)
            .map(|el| el.mount_name.clone());
        if s.outcome == PointOutcome::StrokeExceeded {
            return CurvePoint6 {
                frequency_hz,
                response_amplitude: None,
                transmissibility: None,
                point_amplitude_m: None,
                max_relative_stroke_m: Some(s.peak_stroke.0),
                critical_mount,
                stable: None,
                floquet_multiplier_max: None,
                floquet_multiplier_critical: None,
                period_multiple: None,
                window_periods: None,
                outcome: s.outcome,
            };
        }
        let r: [f64; 6] = std::array::from_fn(|d| s.peak_abs[d]);
        // Named points: extrema of T_p q located on the dense output (absolute motion).
        let first = 6 + self.cabin.vertical_elements.len();
        let point_amp = (0..self.cabin.points.len())
            .map(|k| std::array::from_fn(|ax| s.signal_peaks[first + 3 * k + ax]))
            .collect();
        CurvePoint6 {
            frequency_hz,
            response_amplitude: Some(r),
            transmissibility: Some(r.map(|v| v / a)),
            point_amplitude_m: Some(point_amp),
            max_relative_stroke_m: Some(s.peak_stroke.0),
            critical_mount,
            stable: s.floquet.map(|m| m.0 < 1.0),
            floquet_multiplier_max: s.floquet.map(|m| m.0),
            floquet_multiplier_critical: s.floquet.map(|m| [m.1, m.2]),
            period_multiple: s.period_multiple,
            window_periods: Some(s.window_periods),
            outcome: s.outcome,
        }
    }
}

/// Linearised (k(0)) steady state of the cabin at phase 0: `Y = (K0 − Ω²M + iΩC)⁻¹ A Ω² M e_j`,
/// `y = Im(Y e^{iΩt})`.
fn linear_start_6dof(cabin: &Cabin6, base_dof: usize, a: f64, w: f64) -> Option<[f64; 12]> {
    type C6 = nalgebra::SMatrix<Complex<f64>, 6, 6>;
    let k0 = cabin.stiffness_at_zero();
    let dyn_k = C6::from_fn(|i, j| {
        Complex::new(
            k0[(i, j)] - w * w * cabin.mass[(i, j)],
            w * cabin.damping[(i, j)],
        )
    });
    let rhs = nalgebra::SVector::<Complex<f64>, 6>::from_fn(|i, _| {
        Complex::new(a * w * w * cabin.mass[(i, base_dof)], 0.0)
    });
    let y = dyn_k.lu().solve(&rhs)?;
    let mut x = [0.0; 12];
    for i in 0..6 {
        x[i] = y[i].im;
        x[6 + i] = w * y[i].re;
    }
    // Start from rest instead when the linear guess would already be past a stroke limit.
    let ok = cabin.vertical_elements.iter().all(|e| {
        let d: f64 = (0..6).map(|i| e.t_z[i] * x[i]).sum();
        d.abs() < 0.9 * e.stroke_limit_m && x.iter().all(|v| v.is_finite())
    });
    ok.then_some(x)
}
