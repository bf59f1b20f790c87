//! Pseudo-arclength continuation of the harmonic-balance solution branch in the log
//! frequency (Keller 1977; Seydel, *Practical Bifurcation and Stability Analysis*, 2010,
//! §4.4–4.6), with events located on the branch by Illinois regula falsi.
//!
//! Predictor: the unit tangent `τ` (`[∂R/∂x̂, ∂R/∂p; τ_prevᵀ] τ = e_last`, solved with the
//! corrector's last factors — no extra factorisation). Corrector: Newton on
//! `[R(u); τᵀ(u − u_pred)] = 0`, with the step halved whenever an AFT sample would leave the
//! elements' domain (|y| ≥ L). Step control: grow ×1.5 after ≤ 3 Newton iterations, halve
//! after ≥ 6 or on failure, reject turns sharper than `min_tangent_cos` (no branch jumping),
//! and cap the frequency advance per step so the isolation tail is still sampled.
//! Events between two accepted points: a fold where the frequency component of the tangent
//! changes sign (`τ_p = 0`), and the stroke limit (peak |y_e| / stroke = 1).

use rayon::prelude::*;

use super::dense::Lu;
use super::floquet::Floquet;
use super::hb::{HbSystem, Workspace};
use super::ContinuationOptions;

/// One accepted solution.
#[derive(Debug, Clone)]
pub(crate) struct RawPoint {
    pub u: Vec<f64>,
    pub stable: Option<bool>,
    /// Floquet multiplier of largest modulus `(re, |im|)`.
    pub max_multiplier: Option<(f64, f64)>,
    pub newton_iterations: usize,
    pub arclength: f64,
    /// Peak |deflection| of every element [m] on the fine grid.
    pub element_peaks_m: Vec<f64>,
    pub stroke_exceeded: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum RawOutcome {
    Completed,
    StrokeExceeded { p: f64, element: usize },
    MaxPoints { p: f64 },
    NoConvergence { p: f64 },
    LeftRange { p: f64 },
    DomainLimit { p: f64 },
    ClosedLoop { p: f64 },
}

#[derive(Debug, Clone)]
pub(crate) struct RawCurve {
    pub points: Vec<RawPoint>,
    pub folds: Vec<Vec<f64>>,
    /// For each fold, the index of the accepted point it follows.
    pub fold_after: Vec<usize>,
    pub outcome: RawOutcome,
}

pub(crate) struct Tracker<'a> {
    sys: &'a HbSystem,
    opts: &'a ContinuationOptions,
    floquet: Option<Floquet>,
    ws: Workspace,
    lu: Lu,
    rhs: Vec<f64>,
    nx: usize,
}

/// A converged solution whose fine-grid peak reaches `DOMAIN_MARGIN · L` is rejected: at
/// 0.999 L the NSM's tangent stiffness is already (1 − 0.999²)^{−3/2} ≈ 11 000 times its
/// far-field value and the sampled peak cannot prove the true peak stays below L. Matters only
/// with end stops (otherwise the stroke limit, default 0.95 L, ends the branch first).
const DOMAIN_MARGIN: f64 = 0.999;

/// Why a correction failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fail {
    /// An iterate left the elements' domain (|y| ≥ L) even after cutting the step back.
    Domain,
    /// Newton did not converge (iterations, singular matrix, non-finite step).
    Newton,
}

/// An event bracket on the arc from an accepted point: `g(0) = g_lo`, `g(s_hi) = g_hi` of
/// opposite signs; refine until |g| ≤ tol.
#[derive(Debug, Clone, Copy)]
struct Bracket {
    s_hi: f64,
    g_lo: f64,
    g_hi: f64,
    tol: f64,
}

/// Result of checking a converged candidate against the stroke and domain limits.
enum Check {
    Ok(Vec<f64>),
    /// A fine-grid sample left the domain (|y| ≥ L) — reject the step.
    Domain,
    /// Stroke limit reached by this element (ratio ≥ 1).
    Stroke(usize),
}

impl<'a> Tracker<'a> {
    pub(crate) fn new(
        sys: &'a HbSystem,
        opts: &'a ContinuationOptions,
        floquet: Option<Floquet>,
    ) -> Self {
        let nx = sys.nx();
        Self {
            sys,
            opts,
            floquet,
            ws: sys.workspace(),
            lu: Lu::new(nx + 1),
            rhs: vec![0.0; nx + 1],
            nx,
        }
    }

    /// Newton corrector from `u_pred` with the hyperplane constraint `τᵀ(u − u_pred) = 0`.
    /// Returns the solution, its unit tangent (oriented so `τᵀ t > 0`) and the iterations.
    fn correct(
        &mut self,
        u_pred: &[f64],
        tau: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>, usize), Fail> {
        let nx = self.nx;
        let n1 = nx + 1;
        let mut u = u_pred.to_vec();
        let mut trial = vec![0.0; n1];
        for it in 1..=self.opts.max_newton_iterations {
            if !self.sys.eval(&u, &mut self.ws, true) {
                return Err(Fail::Domain);
            }
            {
                let a = self.lu.matrix_mut();
                for row in 0..nx {
                    a[row * n1..row * n1 + nx]
                        .copy_from_slice(&self.ws.jac[row * nx..(row + 1) * nx]);
                    a[row * n1 + nx] = self.ws.jp[row];
                }
                a[nx * n1..].copy_from_slice(tau);
            }
            let mut c = 0.0;
            for i in 0..n1 {
                c += tau[i] * (u[i] - u_pred[i]);
            }
            for i in 0..nx {
                self.rhs[i] = -self.ws.r[i];
            }
            self.rhs[nx] = -c;
            if !self.lu.factor() {
                return Err(Fail::Newton);
            }
            self.lu.solve(&mut self.rhs);
            // Domain guard: cut the step back until every AFT sample is inside |y| < L.
            let mut lam = 1.0;
            loop {
                for i in 0..n1 {
                    trial[i] = u[i] + lam * self.rhs[i];
                }
                if self.sys.in_domain(&trial, &mut self.ws) {
                    break;
                }
                lam *= 0.5;
                if lam < 1.0 / 1024.0 {
                    return Err(Fail::Domain);
                }
            }
            let step = self.rhs.iter().fold(0.0_f64, |m, d| m.max((lam * d).abs()));
            std::mem::swap(&mut u, &mut trial);
            let size = u.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            if !step.is_finite() {
                return Err(Fail::Newton);
            }
            if lam == 1.0 && step <= self.opts.newton_tolerance * (1.0 + size) {
                let mut t = vec![0.0; n1];
                t[nx] = 1.0;
                self.lu.solve(&mut t);
                let norm = t.iter().map(|v| v * v).sum::<f64>().sqrt();
                if !(norm.is_finite() && norm > 0.0) {
                    return Err(Fail::Newton);
                }
                for v in t.iter_mut() {
                    *v /= norm;
                }
                return Ok((u, t, it));
            }
        }
        Err(Fail::Newton)
    }

    fn check(&self, u: &[f64]) -> Check {
        let peaks = self.sys.element_peaks(u, self.opts.peak_samples);
        let mut worst: Option<(usize, f64)> = None;
        for (e, (el, &pk)) in self.sys.elements.iter().zip(&peaks).enumerate() {
            // NaN-safe: a NaN peak fails the `<` and is rejected too.
            let inside = pk < DOMAIN_MARGIN * el.law.domain_limit_m();
            if !inside {
                return Check::Domain;
            }
            if el.end_stop.is_none() {
                let ratio = pk / el.stroke_limit_m;
                if ratio >= 1.0 && worst.is_none_or(|(_, r)| ratio > r) {
                    worst = Some((e, ratio));
                }
            }
        }
        match worst {
            Some((e, _)) => Check::Stroke(e),
            None => Check::Ok(peaks),
        }
    }

    /// Largest `peak / stroke_limit` over the elements without end stops (0 if none).
    fn stroke_ratio(&self, u: &[f64]) -> f64 {
        let peaks = self.sys.element_peaks(u, self.opts.peak_samples);
        self.sys
            .elements
            .iter()
            .zip(&peaks)
            .filter(|(el, _)| el.end_stop.is_none())
            .fold(0.0_f64, |m, (el, pk)| m.max(pk / el.stroke_limit_m))
    }

    /// Locates `g = 0` on the arc `σ ∈ (0, s_hi)` from `(u0, τ0)` by Illinois regula falsi
    /// (see [`Bracket`]).
    fn refine(
        &mut self,
        u0: &[f64],
        tau0: &[f64],
        bracket: Bracket,
        g: fn(&Self, &[f64], &[f64]) -> f64,
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let Bracket {
            s_hi,
            g_lo,
            g_hi,
            tol,
        } = bracket;
        let (mut a, mut fa, mut b, mut fb) = (0.0, g_lo, s_hi, g_hi);
        let mut best = None;
        for _ in 0..40 {
            let mut sig = (a * fb - b * fa) / (fb - fa);
            if !sig.is_finite() || sig <= a.min(b) || sig >= a.max(b) {
                sig = 0.5 * (a + b);
            }
            let pred: Vec<f64> = u0.iter().zip(tau0).map(|(u, t)| u + sig * t).collect();
            let (us, ts, _) = self.correct(&pred, tau0).ok()?;
            let fs = g(self, &us, &ts);
            best = Some((us, ts));
            if fs.abs() <= tol || (b - a).abs() <= 1e-13 * s_hi {
                break;
            }
            if fs * fb < 0.0 {
                a = b;
                fa = fb;
            } else {
                fa *= 0.5;
            }
            b = sig;
            fb = fs;
        }
        best
    }

    fn raw_point(&self, u: Vec<f64>, peaks: Vec<f64>, it: usize, arclength: f64) -> RawPoint {
        RawPoint {
            u,
            stable: None,
            max_multiplier: None,
            newton_iterations: it,
            arclength,
            element_peaks_m: peaks,
            stroke_exceeded: false,
        }
    }

    fn stroke_point(&self, u: Vec<f64>, arclength: f64) -> RawPoint {
        let peaks = self.sys.element_peaks(&u, self.opts.peak_samples);
        RawPoint {
            u,
            stable: None,
            max_multiplier: None,
            newton_iterations: 0,
            arclength,
            element_peaks_m: peaks,
            stroke_exceeded: true,
        }
    }

    /// Follows the branch from the solution at `p_start` until `p_end` (either direction) or
    /// an explicit stop, then adds every point's Floquet stability.
    pub(crate) fn run(&mut self, p_start: f64, p_end: f64) -> RawCurve {
        let mut curve = self.track(p_start, p_end);
        if let Some(fl) = &self.floquet {
            // Points are independent: evaluate them in parallel, each with its own
            // workspace. Same arithmetic per point whatever the thread, so the result is
            // bit-for-bit deterministic.
            let sys = self.sys;
            curve
                .points
                .par_iter_mut()
                .filter(|p| !p.stroke_exceeded)
                .for_each_init(
                    || sys.workspace(),
                    |ws, p| {
                        if let Some(mu) = fl.max_multiplier(sys, &p.u, ws) {
                            p.stable = Some(mu.0.hypot(mu.1) < 1.0);
                            p.max_multiplier = Some(mu);
                        }
                    },
                );
        }
        curve
    }

    /// Pseudo-arclength continuation from `p_start` to `p_end`.
    ///
    /// Long on purpose: predictor, corrector, step control, fold bookkeeping and the stop
    /// tests of one step share the tangent, the step length and the last two converged
    /// points; the loop reads as the algorithm of docs/design.md in one place.
    fn track(&mut self, p_start: f64, p_end: f64) -> RawCurve {
        let nx = self.nx;
        let opts = self.opts;
        let mut e_p = vec![0.0; nx + 1];
        e_p[nx] = 1.0;
        let mut u0 = vec![0.0; nx + 1];
        u0[nx] = p_start;
        let mut points = Vec::new();
        let mut folds = Vec::new();
        let mut fold_after = Vec::new();
        // First point: Newton at fixed frequency from rest (its first step is the linearised
        // solution about y = 0).
        // Direction of travel: up in frequency unless p_end lies below p_start.
        let dir = if p_end >= p_start { 1.0 } else { -1.0 };
        let (mut u, mut tau, it) = match self.correct(&u0, &e_p) {
            Ok((u, t, it)) => (u, t.iter().map(|v| dir * v).collect::<Vec<f64>>(), it),
            Err(Fail::Domain) => {
                return RawCurve {
                    points,
                    folds,
                    fold_after,
                    outcome: RawOutcome::DomainLimit { p: p_start },
                }
            }
            Err(Fail::Newton) => {
                return RawCurve {
                    points,
                    folds,
                    fold_after,
                    outcome: RawOutcome::NoConvergence { p: p_start },
                }
            }
        };
        match self.check(&u) {
            Check::Ok(peaks) => points.push(self.raw_point(u.clone(), peaks, it, 0.0)),
            Check::Domain => {
                return RawCurve {
                    points,
                    folds,
                    fold_after,
                    outcome: RawOutcome::DomainLimit { p: p_start },
                }
            }
            Check::Stroke(e) => {
                points.push(self.stroke_point(u, 0.0));
                return RawCurve {
                    points,
                    folds,
                    fold_after,
                    outcome: RawOutcome::StrokeExceeded {
                        p: p_start,
                        element: e,
                    },
                };
            }
        }
        let mut s = opts.initial_step;
        let mut arclength = 0.0;
        let outcome = loop {
            if points.len() >= opts.max_points {
                break RawOutcome::MaxPoints { p: u[nx] };
            }
            let tp = tau[nx];
            let mut s_eff = s.min(opts.max_log_frequency_step / tp.abs().max(1e-300));
            let mut finishing = false;
            if dir * tp > 0.0 && dir * (u[nx] + s_eff * tp - p_end) >= 0.0 {
                s_eff = (p_end - u[nx]) / tp;
                finishing = true;
            }
            let pred: Vec<f64> = u.iter().zip(&tau).map(|(a, t)| a + s_eff * t).collect();
            let cand = self.correct(&pred, &tau.clone());
            let (mut un, mut tn, it) = match cand {
                Ok(v) => v,
                Err(why) => {
                    s = 0.5 * s_eff;
                    if s < opts.min_step {
                        break match why {
                            Fail::Domain => RawOutcome::DomainLimit { p: u[nx] },
                            Fail::Newton => RawOutcome::NoConvergence { p: u[nx] },
                        };
                    }
                    continue;
                }
            };
            // Sharp turn: reject unless the step is already so small that the corrector cannot
            // reach another branch (a kink of the discrete AFT residual, e.g. first end-stop
            // contact at one sample, turns the tangent at any step size).
            let dot: f64 = tau.iter().zip(&tn).map(|(a, b)| a * b).sum();
            if dot < opts.min_tangent_cos && s_eff > 1e3 * opts.min_step {
                s = 0.5 * s_eff;
                continue;
            }
            let peaks = match self.check(&un) {
                Check::Ok(peaks) => peaks,
                Check::Domain => {
                    s = 0.5 * s_eff;
                    if s < opts.min_step {
                        break RawOutcome::DomainLimit { p: u[nx] };
                    }
                    continue;
                }
                Check::Stroke(e) => {
                    // Locate the crossing peak/stroke = 1 between the two points.
                    let g_lo = self.stroke_ratio(&u) - 1.0;
                    let g_hi = self.stroke_ratio(&un) - 1.0;
                    let (us, _) = self
                        .refine(
                            &u,
                            &tau.clone(),
                            Bracket {
                                s_hi: s_eff,
                                g_lo,
                                g_hi,
                                tol: 1e-9,
                            },
                            |t, u, _| t.stroke_ratio(u) - 1.0,
                        )
                        .unwrap_or((un, tn));
                    let p = us[nx];
                    points.push(self.stroke_point(us, arclength + s_eff));
                    break RawOutcome::StrokeExceeded { p, element: e };
                }
            };
            if tn[nx] * tp < 0.0 {
                let (uf, _) = self
                    .refine(
                        &u,
                        &tau.clone(),
                        Bracket {
                            s_hi: s_eff,
                            g_lo: tp,
                            g_hi: tn[nx],
                            tol: 1e-10,
                        },
                        |_, _, t| t[t.len() - 1],
                    )
                    .unwrap_or((un.clone(), tn.clone()));
                // A fold met a second time means the branch closed on itself: a forced
                // response curve from rest cannot do that, the discrete problem can (e.g. stiff
                // end stops under-resolved by the AFT grid). Stop instead of circling.
                let seen = folds.iter().any(|f: &Vec<f64>| {
                    f.iter()
                        .zip(&uf)
                        .all(|(a, b)| (a - b).abs() <= 1e-6 * (1.0 + b.abs()))
                });
                if seen {
                    break RawOutcome::ClosedLoop { p: uf[nx] };
                }
                folds.push(uf);
                fold_after.push(points.len() - 1);
            }
            arclength += s_eff;
            let mut peaks = peaks;
            let mut it_used = it;
            let done = dir * (un[nx] - p_end) >= -1e-12
                || (finishing && (un[nx] - p_end).abs() < 0.25 * s_eff * tp.abs());
            if done {
                // Land exactly on f_stop with a fixed-frequency correction from the arc point.
                let mut pf = un.clone();
                pf[nx] = p_end;
                match self.correct(&pf, &e_p) {
                    Ok((uf, tf, itf)) => match self.check(&uf) {
                        Check::Ok(pk) => {
                            un = uf;
                            tn = tf;
                            peaks = pk;
                            it_used = itf;
                        }
                        Check::Domain => break RawOutcome::DomainLimit { p: un[nx] },
                        Check::Stroke(e) => {
                            points.push(self.stroke_point(uf, arclength));
                            break RawOutcome::StrokeExceeded {
                                p: p_end,
                                element: e,
                            };
                        }
                    },
                    Err(Fail::Domain) => break RawOutcome::DomainLimit { p: un[nx] },
                    Err(Fail::Newton) => break RawOutcome::NoConvergence { p: un[nx] },
                }
            }
            let p_new = un[nx];
            points.push(self.raw_point(un.clone(), peaks, it_used, arclength));
            if done {
                break RawOutcome::Completed;
            }
            if dir * (p_new - p_start) < -1e-9 {
                break RawOutcome::LeftRange { p: p_new };
            }
            s = if it <= 3 {
                (1.5 * s).min(opts.max_step)
            } else if it >= 6 {
                0.5 * s_eff
            } else {
                s
            }
            .max(opts.min_step);
            u = un;
            tau = tn;
        };
        RawCurve {
            points,
            folds,
            fold_after,
            outcome,
        }
    }
}
