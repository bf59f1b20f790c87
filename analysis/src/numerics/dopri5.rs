//! Dormand–Prince 5(4) with error-per-step control, FSAL and its 4th-order dense output
//! (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5, the DOPRI5 code), for a forced system
//! `x' = f(t, x)` whose state is a fixed-size array.
//!
//! Hand-written on purpose: no crate we could use does this correctly for a *time-dependent*
//! right-hand side — `ode_solvers`' Dop853 evaluates the stages at wrong node times (its open
//! PR #42), and that bug is invisible on autonomous test problems. Here every stage `i` is
//! evaluated at `t + cᵢ h`, and the tests check the integrator on a forced system with a
//! closed-form solution.

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// 5th-order weights (= row 7 of A: FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error weights: 5th minus 4th order.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's DOPRI5 `contd5`).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// A forced first-order system `x' = f(t, x)`; `None` where the model is undefined (an NSM at
/// |y| ≥ L), which makes the integrator retry with a smaller step.
pub trait ForcedSystem<const N: usize> {
    fn rhs(&self, t: f64, x: &[f64; N]) -> Option<[f64; N]>;
}

impl<const N: usize, F: Fn(f64, &[f64; N]) -> Option<[f64; N]>> ForcedSystem<N> for F {
    fn rhs(&self, t: f64, x: &[f64; N]) -> Option<[f64; N]> {
        self(t, x)
    }
}

#[inline]
fn lin<const N: usize>(x: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *x;
    for (c, k) in terms {
        let ch = c * h;
        for i in 0..N {
            out[i] += ch * k[i];
        }
    }
    out
}

/// Dense output of the last accepted step: `x(t_old + θ h)` for θ ∈ [0, 1].
#[derive(Debug, Clone, Copy)]
pub struct Dense<const N: usize> {
    pub t_old: f64,
    pub h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    pub fn at(&self, t: f64) -> [f64; N] {
        let th = ((t - self.t_old) / self.h).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        let mut out = [0.0; N];
        for (i, o) in out.iter_mut().enumerate() {
            let r = &self.r;
            *o = r[0][i] + th * (r[1][i] + th1 * (r[2][i] + th * (r[3][i] + th1 * r[4][i])));
        }
        out
    }
}

/// Adaptive Dormand–Prince 5(4) integrator state.
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    pub t: f64,
    pub x: [f64; N],
    /// `f(t, x)` (first-same-as-last).
    k1: [f64; N],
    pub h: f64,
    pub rtol: f64,
    pub atol: [f64; N],
    err_old: f64,
    /// Accepted and rejected steps so far (for the benchmarks' figures).
    pub accepted: u64,
    pub rejected: u64,
}

/// Why a step could not be taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepFailure {
    /// The state left the model's domain and no step down to the minimum size stays inside.
    OutOfDomain,
}

impl<const N: usize> Dopri5<N> {
    /// Starts at `(t, x)`; `h` is the first trial step. `None` if `f(t, x)` is undefined.
    pub fn new(
        sys: &impl ForcedSystem<N>,
        t: f64,
        x: [f64; N],
        h: f64,
        rtol: f64,
        atol: [f64; N],
    ) -> Option<Self> {
        let k1 = sys.rhs(t, &x)?;
        Some(Dopri5 {
            t,
            x,
            k1,
            h,
            rtol,
            atol,
            err_old: 1e-4,
            accepted: 0,
            rejected: 0,
        })
    }

    /// Takes one accepted step, not past `t_end` (ends exactly on it when it reaches it).
    /// Returns the dense output of the step.
    pub fn step(
        &mut self,
        sys: &impl ForcedSystem<N>,
        t_end: f64,
    ) -> Result<Dense<N>, StepFailure> {
        let min_h = 1e-14 * (self.t.abs() + (t_end - self.t).abs()).max(1e-300);
        loop {
            let mut h = self.h.min(t_end - self.t);
            let hits_end = h >= t_end - self.t;
            if h < min_h {
                h = t_end - self.t;
            }
            let t = self.t;
            let x = &self.x;
            let k1 = &self.k1;
            let stages = (|| {
                let k2 = sys.rhs(t + C2 * h, &lin(x, h, &[(A21, k1)]))?;
                let k3 = sys.rhs(t + C3 * h, &lin(x, h, &[(A31, k1), (A32, &k2)]))?;
                let k4 = sys.rhs(t + C4 * h, &lin(x, h, &[(A41, k1), (A42, &k2), (A43, &k3)]))?;
                let k5 = sys.rhs(
                    t + C5 * h,
                    &lin(x, h, &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
                )?;
                let k6 = sys.rhs(
                    t + h,
                    &lin(
                        x,
                        h,
                        &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
                    ),
                )?;
                let xn = lin(
                    x,
                    h,
                    &[(B1, k1), (B3, &k3), (B4, &k4), (B5, &k5), (B6, &k6)],
                );
                let t_new = if hits_end { t_end } else { t + h };
                let k7 = sys.rhs(t_new, &xn)?;
                Some((k2, k3, k4, k5, k6, k7, xn, t_new))
            })();
            let Some((_k2, k3, k4, k5, k6, k7, xn, t_new)) = stages else {
                // Undefined somewhere inside the step: retry smaller.
                self.rejected += 1;
                if h <= min_h * 2.0 {
                    return Err(StepFailure::OutOfDomain);
                }
                self.h = 0.25 * h;
                continue;
            };
            let mut err2 = 0.0;
            for i in 0..N {
                let e = h
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let sc = self.atol[i] + self.rtol * x[i].abs().max(xn[i].abs());
                err2 += (e / sc) * (e / sc);
            }
            let err = (err2 / N as f64).sqrt();
            // PI step-size control (Gustafsson; DOPRI5's β = 0.04), safety 0.9, factor in [0.2, 10].
            let fac = if err == 0.0 {
                10.0
            } else {
                (0.9 * err.powf(-0.7 / 5.0) * self.err_old.powf(0.04)).clamp(0.2, 10.0)
            };
            if err <= 1.0 || h <= min_h * 2.0 {
                let mut r = [[0.0; N]; 5];
                for i in 0..N {
                    let dx = xn[i] - x[i];
                    let bspl = h * k1[i] - dx;
                    r[0][i] = x[i];
                    r[1][i] = dx;
                    r[2][i] = bspl;
                    r[3][i] = dx - h * k7[i] - bspl;
                    r[4][i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
                let dense = Dense {
                    t_old: t,
                    h: t_new - t,
                    r,
                };
                self.t = t_new;
                self.x = xn;
                self.k1 = k7;
                self.err_old = err.max(1e-4);
                // Do not let a short step that was clipped to t_end shrink the next one.
                if !(hits_end && h < self.h) {
                    self.h = h * fac;
                }
                self.accepted += 1;
                return Ok(dense);
            }
            self.rejected += 1;
            self.h = h * fac.min(1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    /// DP5 on a forced linear oscillator with a closed-form solution: x'' + 2ζω x' + ω² x =
    /// sin(Ω t), x(0) = x'(0) = 0, integrated to t = 20 with rtol 1e-10. A wrong node time
    /// c_i in a stage (the ode_solvers bug) breaks the order conditions: evaluating stage 3
    /// at c2 instead of c3 gave 1.2e-5 (checked by hand), correct stages give ~1e-11.
    /// Tolerance 1e-7 (absolute, solution of order 1).
    #[test]
    fn dopri5_forced_linear_oscillator_closed_form() {
        let (z, om, big) = (0.05f64, 2.0f64, 3.0f64);
        let f = |t: f64, x: &[f64; 2]| {
            Some([x[1], (big * t).sin() - 2.0 * z * om * x[1] - om * om * x[0]])
        };
        // Closed form: particular X sin(Ωt − φ) + homogeneous fitted to the initial state.
        let den = Complex::new(om * om - big * big, 2.0 * z * om * big);
        let xp = Complex::new(1.0, 0.0) / den; // x_p = Im(xp e^{iΩt})
        let wd = om * (1.0 - z * z).sqrt();
        let (x0p, v0p) = (xp.im, big * xp.re);
        let (c1, c2) = (-x0p, (-v0p + z * om * (-x0p)) / wd);
        let exact = |t: f64| {
            let e = (-z * om * t).exp();
            (xp * Complex::new(0.0, big * t).exp()).im
                + e * (c1 * (wd * t).cos() + c2 * (wd * t).sin())
        };
        let mut rk = Dopri5::new(&f, 0.0, [0.0, 0.0], 0.01, 1e-10, [1e-12, 1e-12]).unwrap();
        let mut worst = 0.0f64;
        let mut dense_worst = 0.0f64;
        while rk.t < 20.0 {
            let d = rk.step(&f, 20.0).unwrap();
            worst = worst.max((rk.x[0] - exact(rk.t)).abs());
            let tm = d.t_old + 0.37 * d.h;
            dense_worst = dense_worst.max((d.at(tm)[0] - exact(tm)).abs());
        }
        println!("VALIDATION dopri5 forced oscillator: step-end error {worst:.2e}, dense-output error {dense_worst:.2e}");
        assert!(worst < 1e-7, "step-end error {worst}");
        // The 4th-order dense output of DOPRI5 is accurate to the step tolerance too.
        assert!(dense_worst < 1e-7, "dense-output error {dense_worst}");
    }
}
