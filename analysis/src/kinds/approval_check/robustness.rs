//! The robustness rule of `approval_check`: Monte Carlo samples of the mount stiffnesses
//! (SplitMix64, fixed seed), each re-checked against the resonance, isolation and static rules.

use super::rules::{isolation, modes, resonance, statics};
use super::{Robustness, Rules, Severity};
use crate::cabin::Cabin;
use crate::frf::LinearSystem;
use crate::spectra::Band;
use crate::{AnalysisError, Control};

/// SplitMix64 (Steele, Lea & Flood 2014): a documented generator whose stream never changes
/// with a crate version, so a robustness study repeats bit for bit from its seed.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// The rules a robustness sample re-checks, first failure first.
fn sample_fails(cabin: &Cabin, bands: &[Band], r: &Rules) -> (Option<&'static str>, Vec<f64>) {
    let Ok((f, dofs)) = modes(cabin) else {
        return (Some("static"), vec![]);
    };
    if !resonance(&f, &dofs, bands, r.resonance_margin).is_empty() {
        return (Some("resonance_margin"), f);
    }
    let f_max = f.iter().copied().fold(0.0, f64::max);
    let iso_fail = LinearSystem::new(cabin).map_or(true, |sys| {
        isolation(cabin, &sys, f_max, bands, r)
            .iter()
            .any(|x| x.severity == Severity::Error)
    });
    if iso_fail {
        return (Some("isolation"), f);
    }
    if statics(cabin, r, false).map_or(true, |s| s.iter().any(|x| x.severity == Severity::Error)) {
        return (Some("static"), f);
    }
    (None, f)
}

pub(super) fn robustness(
    cabin: &Cabin,
    bands: &[Band],
    r: &Rules,
    ctl: &dyn Control,
) -> Result<Robustness, AnalysisError> {
    let mut rng = SplitMix64(r.seed);
    let n = cabin.mounts().len();
    let v = r.stiffness_variation;
    let mut failed = 0;
    let mut first = None;
    let mut range = vec![[f64::INFINITY, f64::NEG_INFINITY]; 6];
    for s in 0..r.robustness_samples {
        if ctl.is_cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        let factors: Vec<[f64; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| 1.0 + v * (2.0 * rng.next_f64() - 1.0)))
            .collect();
        let c = cabin.with_stiffness_factors(&factors);
        let (fail, f) = sample_fails(&c, bands, r);
        for (rg, fi) in range.iter_mut().zip(&f) {
            rg[0] = rg[0].min(*fi);
            rg[1] = rg[1].max(*fi);
        }
        if let Some(rule) = fail {
            failed += 1;
            first.get_or_insert((rule.to_string(), s + 1));
        }
        if s % 50 == 0 {
            ctl.progress(0.2 + 0.8 * s as f64 / r.robustness_samples as f64);
        }
    }
    Ok(Robustness {
        samples: r.robustness_samples,
        failed_samples: failed,
        first_failure: first,
        frequency_range_hz: range,
    })
}
