//! Frequency-dependent mounts: the validated table `k'(f)`, `η(f)`, interpolated linearly in
//! `ln f`, and its validation.

use super::parse::check_nonneg3;
use super::DynamicStiffnessSpec;
use crate::error::Errors;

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

pub(super) fn validate_table(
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
        let kp = format!("{pointer}/stiffness_n_per_m/{i}");
        check_nonneg3(errs, &kp, k, "stiffness");
        for (j, x) in k.iter().enumerate() {
            if x.is_finite() {
                super::bounds::at_most(
                    errs,
                    &format!("{kp}/{j}"),
                    *x,
                    super::bounds::STIFFNESS_N_PER_M,
                    "N/m",
                    "stiffness",
                );
            }
        }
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
