//! The periodic steady state of a base-excited model ([`BaseExcited`]): one frequency point
//! integrated period after period until successive periods agree (period-1), a waveform
//! repeats after n periods (subharmonic), or the budget runs out — see the module doc of
//! `time_domain` and [`steady_state`].

use std::collections::VecDeque;

use super::poincare::{floquet, mpe};
use super::scan::{scan_step, wave_diff};
use super::{Dense, Dopri5, StepFailure, TimeDomainOptions, TWO_PI};
use crate::nonlinear::model::PointOutcome;
use crate::Control;

/// What the steady-state driver needs to know of a model with `N` states, `D` displacements
/// (the first `D` states; the next `D` are their velocities).
pub(crate) trait BaseExcited<const N: usize> {
    /// `x' = f(t, x)` at base amplitude `a` and circular frequency `w`.
    fn rhs(&self, a: f64, w: f64, t: f64, x: &[f64; N]) -> Option<[f64; N]>;
    /// Index of the element whose relative stroke is at or past its limit, if any.
    fn stroke_exceeded(&self, x: &[f64; N]) -> Option<usize>;
    /// Base displacement (per displacement DOF) for `a sin(phase)` = `a sin(w t)`; the relative
    /// state plus this gives the absolute motion.
    fn base_unit(&self) -> [f64; N];
    /// Linear system's mean decay rate of transients, σ = ζω [1/s] (a floor for ρ), and the
    /// lowest linearised natural frequency [rad/s] (sets the envelope window).
    fn decay_rate_and_omega(&self) -> (f64, f64);
    /// Absolute tolerance per state at base amplitude `a` and frequency `w`.
    fn atol(&self, a: f64, w: f64, rtol: f64) -> [f64; N];
    /// Number of displacement DOFs (the first `dofs` states).
    fn dofs(&self) -> usize;
    /// Order k of the Poincaré-map extrapolation (number of multipliers fitted).
    fn extrapolation_order(&self) -> usize;
    /// The signals whose extrema over a period are located on the dense output: first the
    /// `dofs()` absolute displacements, then the `elements()` relative strokes, then any
    /// further outputs of the model (the cabin's named points).
    fn signals(&self) -> &[Signal<N>];
    /// Number of nonlinear elements.
    fn elements(&self) -> usize;
    /// |stroke| of element `e` at which the point ends `stroke_exceeded` (the stroke limit;
    /// with end stops the mechanism's own domain limit).
    fn stroke_cutoff_m(&self, e: usize) -> f64;
    /// The stroke limit element `e`'s closeness is judged against (the critical element is
    /// the one with the largest stroke / limit).
    fn stroke_limit_m(&self, e: usize) -> f64;
    /// `M⁻¹ K_t(x)` row-major `dofs × dofs`: the tangent stiffness of all restoring forces at
    /// the relative state `x` (linear parts included), for the variational equation.
    fn tangent_minv_k(&self, x: &[f64; N], out: &mut [f64]) -> Option<()>;
    /// `M⁻¹ C` row-major `dofs × dofs`.
    fn minv_c(&self) -> &[f64];
}

/// A linear output of the state, `s = w·y + b·A sin Ωt` (its rate `w·ẏ + b·AΩ cos Ωt`), with
/// `w` on the displacement states: an absolute displacement (b = the base's share), an
/// element's relative stroke (b = 0) or a named point's absolute translation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Signal<const N: usize> {
    pub w: [f64; N],
    pub base: f64,
}

impl<const N: usize> Signal<N> {
    /// `s` at the state `x`, with the base displacement `zb = A sin Ωt` of that time.
    #[inline]
    pub(super) fn value(&self, x: &[f64; N], dofs: usize, zb: f64) -> f64 {
        let lin: f64 = self.w[..dofs]
            .iter()
            .zip(&x[..dofs])
            .map(|(c, v)| c * v)
            .sum();
        self.base * zb + lin
    }
    /// `ṡ` at the state `x`, with the base velocity `vb = AΩ cos Ωt` of that time.
    #[inline]
    pub(super) fn rate(&self, x: &[f64; N], dofs: usize, vb: f64) -> f64 {
        let lin: f64 = self.w[..dofs]
            .iter()
            .zip(&x[dofs..2 * dofs])
            .map(|(c, v)| c * v)
            .sum();
        self.base * vb + lin
    }
}

/// One converged (or not) response at one frequency.
#[derive(Debug, Clone)]
pub(crate) struct Steady<const N: usize> {
    /// Relative state at phase 0 at the end (start of the next point).
    pub x_end: [f64; N],
    /// Peak |absolute displacement| per displacement DOF over the reporting window.
    pub peak_abs: [f64; N],
    /// Peak |relative stroke| over the window and the element index (the element with the
    /// largest stroke / limit); for `stroke_exceeded` the located crossing of the cut-off.
    pub peak_stroke: (f64, usize),
    /// Peak |s| of every [`BaseExcited::signals`] over the window.
    pub signal_peaks: Vec<f64>,
    /// Samples of the relative state over the last period.
    pub samples: Vec<[f64; N]>,
    pub outcome: PointOutcome,
    pub steps: u64,
    pub periods: usize,
    /// `d_n` per period since the last extrapolation: largest change of the displacement
    /// waveform from the period before.
    pub period_changes: Vec<f64>,
    /// 1 (period-1), n (subharmonic) or `None`.
    pub period_multiple: Option<u32>,
    /// Forcing periods the peaks are taken over.
    pub window_periods: u32,
    /// Largest Floquet multiplier `(|μ|, re, |im|)` of the periodic orbit (`None` when there
    /// is no periodic orbit or the monodromy could not be integrated).
    pub floquet: Option<(f64, f64, f64)>,
}

/// Time constants 1/σ of the linear transient after which an unsteady point is given up.
pub(super) const BUDGET_TIME_CONSTANTS: f64 = 40.0;
/// Two extrapolations from overlapping windows must agree to this fraction of the jump: true
/// only once the transient is in its linear (asymptotic) regime. Without it a jump taken
/// from a far, nonlinear transient can cross into the other branch's basin of attraction
/// near a fold (seen in the cross-method test before this guard).
const EXTRAPOLATION_CONSISTENCY: f64 = 0.01;
/// The waveform may change by at most this fraction of the response amplitude from one
/// period to the next before an extrapolation is tried (the motion is near a period-1 orbit).
const NEAR_ORBIT: f64 = 0.05;
/// Extrapolations per frequency point.
const MAX_EXTRAPOLATIONS: usize = 8;
/// Longest period (in forcing periods) of a subharmonic that is detected as such.
pub const MAX_PERIOD_MULTIPLE: usize = 8;
/// Forcing periods over which a non-periodic (or still unsteady) motion's maxima are taken.
pub const NON_PERIODIC_WINDOW_PERIODS: usize = 32;
/// A period-n orbit is told from a period-1 one by consecutive periods differing by more
/// than this many steady tolerances (× amplitude) throughout the last n periods.
const NOT_PERIOD_ONE: f64 = 100.0;

/// Runs one frequency point from the relative state `x0` at phase 0 to its steady state.
///
/// Period-1 convergence: successive periods agree (the remaining-error estimate of the module
/// doc). Period-n (2 ≤ n ≤ [`MAX_PERIOD_MULTIPLE`]): the waveform repeats after n periods to
/// the same estimate (contraction measured over n periods) while consecutive periods still
/// differ ([`NOT_PERIOD_ONE`]); reported `subharmonic` with the maxima over the n periods. A
/// point that reaches its budget is `not_converged` when its period-to-period changes are
/// still falling, `non_periodic` when they are not; both report the maxima over the last
/// [`NON_PERIODIC_WINDOW_PERIODS`] periods. Extrema are located on the dense output (zeros
/// of the rate), and the stroke cut-off is checked there, not only at the samples; a
/// crossing is located in time and reported at the cut-off. A periodic orbit gets its
/// Floquet multipliers ([`floquet`]).
///
/// Acceleration (when `opts.extrapolate`): the states at the period ends are iterates of the
/// period map P; every k + 1 periods the fixed point of P is extrapolated from them ([`mpe`])
/// and the integration restarts there — only when the fitted multipliers show an attracting
/// orbit. The extrapolation only chooses a better starting state: convergence is still
/// decided by successive periods of the integration agreeing, with the waveform history
/// cleared after every jump.
///
/// The steps, in their order within a period: [`PointRun::integrate_period`],
/// [`PointRun::record_period`], [`PointRun::period_one_converged`],
/// [`PointRun::period_n_candidate`] and [`smallest_period`], [`PointRun::try_extrapolate`];
/// at the end of the budget [`PointRun::finish_budget`].
pub(crate) fn steady_state<const N: usize, S: BaseExcited<N>>(
    sys: &S,
    a: f64,
    w: f64,
    x0: [f64; N],
    opts: &TimeDomainOptions,
    with_stroke_limit: bool,
    ctl: &dyn Control,
) -> Steady<N> {
    let plan = Plan::new(sys, w, opts);
    let f = |t: f64, x: &[f64; N]| sys.rhs(a, w, t, x);
    let atol = sys.atol(a, w, opts.rtol);
    let mut out = Steady::unfinished(x0, sys.signals().len());
    let Some(rk) = Dopri5::new(&f, 0.0, x0, plan.period / 40.0, opts.rtol, atol) else {
        out.outcome = PointOutcome::StrokeExceeded;
        return out;
    };
    let mut run = PointRun {
        sys,
        a,
        w,
        opts,
        with_stroke_limit,
        dofs: sys.dofs(),
        atol,
        rk,
        hist: Histories::new(plan.ns),
        poincare: vec![x0],
        jumps: 0,
        steps_before: 0,
        plan,
        ctl,
        cancelled: false,
    };
    let mut finished = false;
    for n in 0..run.plan.max_periods {
        let t1 = (n + 1) as f64 * run.plan.period;
        let pmax = match run.integrate_period(n) {
            Ok(pmax) => pmax,
            // Stopped (cancel, budget): the caller sees `ctl` and discards the point.
            Err(_) if run.cancelled => {
                out.periods = n;
                return out;
            }
            Err(exceeded) => {
                out.outcome = PointOutcome::StrokeExceeded;
                if let Some(stroke) = exceeded {
                    out.peak_stroke = stroke;
                }
                out.steps = run.steps_before + run.rk.accepted;
                out.periods = n;
                return out;
            }
        };
        out.periods = n + 1;
        let (rel, scale) = run.record_period(pmax);
        let m = run.hist.diffs.len();
        run.hist.since_reset += 1;
        let noise = 50.0 * opts.rtol * rel;
        if run.period_one_converged(m, noise, scale) {
            run.finish_period_one(&mut out, t1);
            finished = true;
            break;
        }
        let found = run.period_n_candidate(m, noise, scale);
        if let Some(nn) = found.map(|nn| smallest_period(&run.hist.dn_hist, nn, noise)) {
            run.finish_subharmonic(&mut out, nn, t1);
            finished = true;
            break;
        }
        run.poincare.push(run.rk.x);
        run.try_extrapolate(n, scale);
    }
    if !finished {
        run.finish_budget(&mut out);
    }
    out.x_end = run.rk.x;
    out.samples = run.hist.prev;
    out.steps = run.steps_before + run.rk.accepted;
    out.period_changes = run.hist.diffs;
    out
}

impl<const N: usize> Steady<N> {
    /// The result before any period is integrated: no peaks, `not_converged`.
    fn unfinished(x0: [f64; N], n_sig: usize) -> Steady<N> {
        Steady {
            x_end: x0,
            peak_abs: [0.0; N],
            peak_stroke: (0.0, 0),
            signal_peaks: vec![0.0; n_sig],
            samples: Vec::new(),
            outcome: PointOutcome::NotConverged,
            steps: 0,
            periods: 0,
            period_changes: Vec::new(),
            period_multiple: None,
            window_periods: 1,
            floquet: None,
        }
    }
}

/// The fixed parameters of one frequency point, set before its integration starts.
struct Plan {
    /// Forcing period 2π/Ω [s].
    period: f64,
    /// Samples per period.
    ns: usize,
    /// Floor of the measured contraction per period: the linear system's `e^{−σT}`.
    rho_floor: f64,
    /// Envelope window [periods].
    win: usize,
    /// Periods since the last extrapolation before convergence is judged.
    min_periods: usize,
    /// The point's budget [periods].
    max_periods: usize,
}

impl Plan {
    /// Sampling, envelope window and budget of the point at `w` (the module doc's ρ and
    /// budget rules).
    fn new<const N: usize, S: BaseExcited<N>>(sys: &S, w: f64, opts: &TimeDomainOptions) -> Plan {
        let period = TWO_PI / w;
        let ns = opts.samples_per_period.max(8);
        let (sigma, w_ref) = sys.decay_rate_and_omega();
        let rho_floor = (-sigma * period).exp();
        // Envelope window: at least one transient oscillation (2π/ω_ref) and 2 periods.
        let win = ((w / w_ref.max(1e-300)).ceil() as usize + 1).clamp(2, 64);
        let min_periods = opts.min_periods.max(2 * win + 1);
        // Budget: a period-1 transient of the linearised system has decayed by e^-40 after 40
        // time constants 1/σ; a point not steady by then is not approaching a periodic orbit
        // (quasi-periodic or chaotic motion, or a multiplier ≈ 1 at a fold).
        let budget = if sigma > 0.0 {
            ((BUDGET_TIME_CONSTANTS / sigma / period).ceil() as usize).max(min_periods + 1)
        } else {
            opts.max_periods
        };
        let max_periods = opts.max_periods.min(budget);
        Plan {
            period,
            ns,
            rho_floor,
            win,
            min_periods,
            max_periods,
        }
    }
}

/// What a point remembers of its periods since the last extrapolation: the sampled waveforms
/// (the period before, and 2·n_max periods), dense segments (n_max periods), per-period signal
/// maxima (the non-periodic window), the changes `d_n` and the period-n differences D_n.
struct Histories<const N: usize> {
    prev: Vec<[f64; N]>,
    cur: Vec<[f64; N]>,
    diffs: Vec<f64>,
    waves: VecDeque<Vec<[f64; N]>>,
    seg_hist: VecDeque<Vec<Dense<N>>>,
    cur_segs: Vec<Dense<N>>,
    pmax_hist: VecDeque<Vec<f64>>,
    dn_hist: Vec<Vec<f64>>,
    en_hist: Vec<Vec<f64>>,
    since_reset: usize,
}

impl<const N: usize> Histories<N> {
    fn new(ns: usize) -> Histories<N> {
        Histories {
            prev: Vec::new(),
            cur: Vec::with_capacity(ns),
            diffs: Vec::new(),
            waves: VecDeque::new(),
            seg_hist: VecDeque::new(),
            cur_segs: Vec::new(),
            pmax_hist: VecDeque::new(),
            dn_hist: vec![Vec::new(); MAX_PERIOD_MULTIPLE + 1],
            en_hist: vec![Vec::new(); MAX_PERIOD_MULTIPLE + 1],
            since_reset: 0,
        }
    }

    /// Forgets the waveform history after a jump (convergence is judged afresh).
    fn reset(&mut self) {
        self.prev.clear();
        self.diffs.clear();
        self.waves.clear();
        self.seg_hist.clear();
        self.pmax_hist.clear();
        self.dn_hist.iter_mut().for_each(Vec::clear);
        self.en_hist.iter_mut().for_each(Vec::clear);
        self.since_reset = 0;
    }
}

/// One frequency point being integrated: the model at `(a, w)`, its integrator, the
/// histories and the period-map iterates for the extrapolation.
struct PointRun<'s, const N: usize, S: BaseExcited<N>> {
    sys: &'s S,
    a: f64,
    w: f64,
    opts: &'s TimeDomainOptions,
    with_stroke_limit: bool,
    plan: Plan,
    atol: [f64; N],
    dofs: usize,
    rk: Dopri5<N>,
    hist: Histories<N>,
    /// The states at the period ends since the last jump (iterates of the period map).
    poincare: Vec<[f64; N]>,
    jumps: usize,
    /// Steps accepted by the integrators replaced at a jump.
    steps_before: u64,
    /// Polled every [`STEPS_PER_CHECKPOINT`] steps: a stop request ends the point there.
    ctl: &'s dyn Control,
    cancelled: bool,
}

/// Integration steps between two polls of the stop flag (a power of two): ~0.1 ms of a 6-DOF step each, so a
/// cancel or a budget stops a point within milliseconds, and the poll (an atomic load) costs
/// nothing measurable.
const STEPS_PER_CHECKPOINT: u64 = 256;

impl<const N: usize, S: BaseExcited<N>> PointRun<'_, N, S> {
    /// Integrates period `n` step by step: every accepted step's extrema into the period's
    /// signal maxima ([`scan_step`]), its dense segment and the samples inside it into the
    /// current period. `Err` ends the point `stroke_exceeded`: `None` when a step left the
    /// model's domain, `Some((|stroke|, element))` at a located crossing of the cut-off.
    fn integrate_period(&mut self, n: usize) -> Result<Vec<f64>, Option<(f64, usize)>> {
        let (sys, a, w) = (self.sys, self.a, self.w);
        let f = |t: f64, x: &[f64; N]| sys.rhs(a, w, t, x);
        let (period, ns) = (self.plan.period, self.plan.ns);
        let t0 = n as f64 * period;
        let t1 = (n + 1) as f64 * period;
        let h = &mut self.hist;
        h.cur.clear();
        h.cur_segs.clear();
        let mut pmax = vec![0.0f64; sys.signals().len()];
        let mut k = 1;
        let sample_t = |k: usize| {
            if k == ns {
                t1
            } else {
                t0 + period * k as f64 / ns as f64
            }
        };
        while k <= ns {
            if self.rk.accepted & (STEPS_PER_CHECKPOINT - 1) == 0 && self.ctl.is_cancelled() {
                self.cancelled = true;
                return Err(None);
            }
            let x_start = self.rk.x;
            let dense = match self.rk.step(&f, t1) {
                Ok(d) => d,
                Err(StepFailure::OutOfDomain) => return Err(None),
            };
            if let Some((e, _t, v)) = scan_step(
                sys,
                &dense,
                &x_start,
                self.rk.t,
                &self.rk.x,
                a,
                w,
                self.with_stroke_limit,
                &mut pmax,
            ) {
                return Err(Some((v, e)));
            }
            h.cur_segs.push(dense);
            // Samples inside this step (the step ends exactly on t1, the last sample).
            while k <= ns && sample_t(k) <= self.rk.t {
                let xs = if k == ns {
                    self.rk.x
                } else {
                    dense.at(sample_t(k))
                };
                h.cur.push(xs);
                k += 1;
            }
        }
        Ok(pmax)
    }

    /// Files the period just integrated: its change from the period before (`d_n`), its
    /// waveform, dense segments and signal maxima `pmax` into the histories. Returns the
    /// largest relative displacement sampled (`rel`, which sets the noise level) and the
    /// response amplitude `scale` the tolerances are relative to.
    fn record_period(&mut self, pmax: Vec<f64>) -> (f64, f64) {
        let dofs = self.dofs;
        let ns = self.plan.ns;
        let h = &mut self.hist;
        if !h.prev.is_empty() {
            h.diffs.push(wave_diff(&h.prev, &h.cur, dofs));
        }
        std::mem::swap(&mut h.prev, &mut h.cur);
        // Histories of this period.
        let mut buf = if h.waves.len() == 2 * MAX_PERIOD_MULTIPLE {
            h.waves.pop_front().unwrap_or_default()
        } else {
            Vec::with_capacity(ns)
        };
        buf.clear();
        buf.extend_from_slice(&h.prev);
        h.waves.push_back(buf);
        let reuse = if h.seg_hist.len() == MAX_PERIOD_MULTIPLE {
            h.seg_hist.pop_front()
        } else {
            None
        };
        h.seg_hist.push_back(std::mem::replace(
            &mut h.cur_segs,
            reuse.unwrap_or_default(),
        ));
        if h.pmax_hist.len() == NON_PERIODIC_WINDOW_PERIODS {
            h.pmax_hist.pop_front();
        }
        let rel = h
            .prev
            .iter()
            .flat_map(|x| x[..dofs].iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        let scale = pmax[..dofs].iter().fold(1e-3 * rel, |m, v| m.max(*v));
        h.pmax_hist.push_back(pmax);
        (rel, scale)
    }

    /// Period-1 convergence: with `m` changes `d_n` on record, the envelope's contraction ρ
    /// per period (floored at the linear system's), and the estimated remaining distance
    /// `env ρ/(1 − ρ)` at or below `steady_tolerance × scale` (or the changes at the noise).
    fn period_one_converged(&self, m: usize, noise: f64, scale: f64) -> bool {
        let (h, win, rho_floor) = (&self.hist, self.plan.win, self.plan.rho_floor);
        if !(h.since_reset >= self.plan.min_periods && m >= 2 * win) {
            return false;
        }
        let env_now = h.diffs[m - win..].iter().cloned().fold(0.0, f64::max);
        let env_before = h.diffs[m - 2 * win..m - win]
            .iter()
            .cloned()
            .fold(0.0, f64::max);
        let rho = if env_before > 0.0 {
            (env_now / env_before).powf(1.0 / win as f64).max(rho_floor)
        } else {
            rho_floor
        };
        let remaining = if rho < 1.0 {
            env_now * rho / (1.0 - rho)
        } else {
            f64::INFINITY
        };
        env_now <= noise || remaining <= self.opts.steady_tolerance * scale
    }

    /// A converged period-1 orbit: the last period's peaks, and its Floquet multipliers.
    fn finish_period_one(&self, out: &mut Steady<N>, t1: f64) {
        let period = self.plan.period;
        out.outcome = PointOutcome::Converged;
        out.period_multiple = Some(1);
        out.window_periods = 1;
        let peaks = self.hist.pmax_hist.back().cloned().unwrap_or_default();
        fill_peaks(self.sys, out, peaks);
        out.floquet = self
            .hist
            .seg_hist
            .back()
            .filter(|_| self.opts.floquet)
            .and_then(|segs| floquet(self.sys, segs, t1 - period, period, 1));
    }

    /// Period n: D_n = largest change of the waveform over n periods, at every phase of the
    /// n-cycle (the last n periods against the n before them), kept for every n ≤
    /// [`MAX_PERIOD_MULTIPLE`]; the first n whose D_n contracts to the steady tolerance (as
    /// in [`PointRun::period_one_converged`], over n periods) while consecutive periods still
    /// differ ([`NOT_PERIOD_ONE`]). A candidate only: see [`smallest_period`].
    fn period_n_candidate(&mut self, m: usize, noise: f64, scale: f64) -> Option<usize> {
        let (min_periods, rho_floor) = (self.plan.min_periods, self.plan.rho_floor);
        let (dofs, opts) = (self.dofs, self.opts);
        let h = &mut self.hist;
        let mut found: Option<usize> = None;
        for nn in 2..=MAX_PERIOD_MULTIPLE {
            if h.waves.len() < nn + 1 {
                break;
            }
            // e_n(k) = change over n periods ending at period k; D_n = max of the last n.
            let l = h.waves.len();
            let e = wave_diff(&h.waves[l - 1], &h.waves[l - 1 - nn], dofs);
            let ring = &mut h.en_hist[nn];
            if ring.len() > 4 * MAX_PERIOD_MULTIPLE {
                ring.drain(..2 * MAX_PERIOD_MULTIPLE);
            }
            ring.push(e);
            if ring.len() < nn {
                continue;
            }
            let d = ring[ring.len() - nn..].iter().cloned().fold(0.0, f64::max);
            let hist = &mut h.dn_hist[nn];
            if hist.len() > 4 * MAX_PERIOD_MULTIPLE {
                hist.drain(..2 * MAX_PERIOD_MULTIPLE);
            }
            hist.push(d);
            if found.is_some() || h.since_reset < min_periods || m < nn {
                continue;
            }
            let scale_n = h
                .pmax_hist
                .iter()
                .rev()
                .take(nn)
                .flat_map(|p| p[..dofs].iter())
                .fold(scale, |s, v| s.max(*v));
            let not_period_one = h.diffs[m - nn..]
                .iter()
                .all(|d1| *d1 > NOT_PERIOD_ONE * opts.steady_tolerance * scale_n);
            if !not_period_one {
                continue;
            }
            let hl = hist.len();
            let rho = if hl > nn && hist[hl - 1 - nn] > 0.0 {
                (d / hist[hl - 1 - nn]).max(rho_floor.powi(nn as i32))
            } else {
                continue;
            };
            let remaining = if rho < 1.0 {
                d * rho / (1.0 - rho)
            } else {
                f64::INFINITY
            };
            if d <= noise || remaining <= opts.steady_tolerance * scale_n {
                found = Some(nn);
            }
        }
        found
    }

    /// A subharmonic of period `nn`: the maxima over its `nn` periods, and the Floquet
    /// multipliers of the orbit over them.
    fn finish_subharmonic(&self, out: &mut Steady<N>, nn: usize, t1: f64) {
        let (h, period) = (&self.hist, self.plan.period);
        out.outcome = PointOutcome::Subharmonic;
        out.period_multiple = Some(nn as u32);
        out.window_periods = nn as u32;
        let mut peaks = vec![0.0f64; self.sys.signals().len()];
        for p in h.pmax_hist.iter().rev().take(nn) {
            for (q, v) in peaks.iter_mut().zip(p) {
                *q = q.max(*v);
            }
        }
        fill_peaks(self.sys, out, peaks);
        let segs: Vec<Dense<N>> = h
            .seg_hist
            .iter()
            .skip(h.seg_hist.len() - nn)
            .flat_map(|s| s.iter().copied())
            .collect();
        let span = nn as f64 * period;
        out.floquet = self
            .opts
            .floquet
            .then(|| floquet(self.sys, &segs, t1 - span, span, nn))
            .flatten();
    }

    /// After period `n`: jumps to the extrapolated fixed point of the period map ([`mpe`])
    /// when two extrapolations from overlapping windows agree, and restarts the integration
    /// and the histories there; otherwise keeps the last k + 2 iterates for the next try.
    fn try_extrapolate(&mut self, n: usize, scale: f64) {
        let (sys, a, w) = (self.sys, self.a, self.w);
        let f = |t: f64, x: &[f64; N]| sys.rhs(a, w, t, x);
        let (opts, atol) = (self.opts, self.atol);
        let k_ext = sys.extrapolation_order();
        // No jump that would leave too few periods to confirm the result, and none before
        // the motion itself is already close to a period-1 orbit: the extrapolation may only
        // speed up the approach the dynamics is making, never pick an attractor for it (from
        // rest, the prototype NSM at 4 Hz heads for a 3T subharmonic; a jump taken early
        // would have landed on the coexisting period-1 orbit instead).
        let room = n + 1 + self.plan.min_periods < self.plan.max_periods;
        let near_orbit = self
            .hist
            .diffs
            .last()
            .is_some_and(|d| *d <= NEAR_ORBIT * scale);
        if !(opts.extrapolate
            && room
            && near_orbit
            && self.jumps < MAX_EXTRAPOLATIONS
            && self.poincare.len() >= k_ext + 3)
        {
            return;
        }
        let len = self.poincare.len();
        let s1 = mpe(&self.poincare[len - k_ext - 3..len - 1], &atol);
        let s2 = mpe(&self.poincare[len - k_ext - 2..], &atol);
        let dist = |a: &[f64; N], b: &[f64; N]| {
            (0..N)
                .map(|r| ((a[r] - b[r]) / atol[r]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let jump = match (s1, s2) {
            (Some(s1), Some(s2))
                if dist(&s1, &s2) <= EXTRAPOLATION_CONSISTENCY * dist(&s2, &self.rk.x) =>
            {
                Some(s2)
            }
            _ => None,
        }
        .filter(|s| sys.stroke_exceeded(s).is_none());
        let (t, h) = (self.rk.t, self.rk.h);
        if let Some(rk_new) = jump.and_then(|s| Dopri5::new(&f, t, s, h, opts.rtol, atol)) {
            self.steps_before += self.rk.accepted;
            self.rk = rk_new;
            self.poincare = vec![self.rk.x];
            self.hist.reset();
            self.jumps += 1;
        } else {
            // Keep the last k + 2 states for the next attempt.
            self.poincare.drain(..self.poincare.len() - (k_ext + 2));
        }
    }

    /// Budget reached: still decaying (the changes fell by half over the last 8 periods
    /// against the 8 before) or not periodic at all. Either way the maxima over the window,
    /// never one period's numbers.
    fn finish_budget(&self, out: &mut Steady<N>) {
        let h = &self.hist;
        let m = h.diffs.len();
        let decaying = m >= 16 && {
            let recent = h.diffs[m - 8..].iter().cloned().fold(0.0, f64::max);
            let before = h.diffs[m - 16..m - 8].iter().cloned().fold(0.0, f64::max);
            recent < 0.5 * before
        };
        out.outcome = if decaying || m < 16 {
            PointOutcome::NotConverged
        } else {
            PointOutcome::NonPeriodic
        };
        let mut peaks = vec![0.0f64; self.sys.signals().len()];
        for p in &h.pmax_hist {
            for (q, v) in peaks.iter_mut().zip(p) {
                *q = q.max(*v);
            }
        }
        out.window_periods = h.pmax_hist.len().max(1) as u32;
        fill_peaks(self.sys, out, peaks);
    }
}

/// The estimate over n periods contracts like ρⁿ, so a multiple of the true period passes
/// first: of the candidate `nn`, take the smallest divisor p of n whose own D_p is as small
/// (within 10×, or at the noise level) — for a true period-n orbit every D_p, p | n, p < n,
/// is of the order of the amplitude.
fn smallest_period(dn_hist: &[Vec<f64>], nn: usize, noise: f64) -> usize {
    let d_n = dn_hist[nn].last().copied().unwrap_or(0.0);
    (2..nn)
        .filter(|p| nn.is_multiple_of(*p))
        .find(|p| dn_hist[*p].last().is_some_and(|d| *d <= 10.0 * d_n + noise))
        .unwrap_or(nn)
}

/// Peaks of the signals → the report's peaks: the displacements, the critical element (the
/// largest stroke / limit) with its stroke, and every signal's peak.
fn fill_peaks<const N: usize, S: BaseExcited<N>>(sys: &S, out: &mut Steady<N>, peaks: Vec<f64>) {
    let (dofs, n_el) = (sys.dofs(), sys.elements());
    out.peak_abs[..dofs].copy_from_slice(&peaks[..dofs]);
    let mut best = (0.0, 0, -1.0);
    for e in 0..n_el {
        let d = peaks[dofs + e];
        let r = d / sys.stroke_limit_m(e);
        if r > best.2 {
            best = (d, e, r);
        }
    }
    out.peak_stroke = (best.0, best.1);
    out.signal_peaks = peaks;
}
