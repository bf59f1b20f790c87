//! The robustness rule of `approval_check`: Monte Carlo samples of the payload and of the
//! mount stiffnesses (SplitMix64, fixed seed), each re-checked against the resonance,
//! isolation and static rules. At each sampled payload every NSM mount is re-evaluated: its
//! new equilibrium under the changed load (within the stroke, else the sample fails the
//! static rule) and its tangent stiffness there, so a design whose payload sensitivity
//! breaks the window fails robustness.

use super::rules::{isolation, modes, resonance, statics, CheckBand};
use super::{Robustness, RuleFailures, Rules, Severity};
use crate::cabin::Cabin;
use crate::frf::LinearSystem;
use crate::nsm::{equilibrium_under_load, Mechanism};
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

    /// Uniform in `[1 − v, 1 + v)`.
    fn factor(&mut self, v: f64) -> f64 {
        1.0 + v * (2.0 * self.next_f64() - 1.0)
    }
}

/// The rules a sample re-checks, in the order they are reported.
const RULES: [&str; 3] = ["resonance_margin", "isolation", "static"];

/// Which of [`RULES`] one sample fails (every rule evaluated, so the counts are per rule).
fn sample_fails(cabin: &Cabin, bands: &[CheckBand], r: &Rules) -> ([bool; 3], Vec<f64>) {
    let Ok((f, dofs)) = modes(cabin) else {
        return ([false, false, true], vec![]);
    };
    let res = !resonance(&f, &dofs, bands, r.resonance_margin).is_empty();
    let iso = LinearSystem::new(cabin).map_or(true, |sys| {
        isolation(cabin, &sys, &f, bands, r)
            .0
            .iter()
            .any(|x| x.severity == Severity::Error)
    });
    let st =
        statics(cabin, r, false).map_or(true, |s| s.iter().any(|x| x.severity == Severity::Error));
    ([res, iso, st], f)
}

/// An NSM mount's mechanism, its static load [N] and its stroke [m].
type NsmMount = (Mechanism, f64, f64);

/// Each mount's NSM with its static load and stroke; `None` for a linear mount.
fn nsm_mounts(cabin: &Cabin, r: &Rules) -> Result<Vec<Option<NsmMount>>, AnalysisError> {
    let ms = crate::modal::statics(cabin)?;
    Ok(cabin
        .mounts()
        .iter()
        .zip(&ms)
        .map(|(m, s)| {
            m.nsm.map(|n| {
                let mech = Mechanism::from(&n);
                (
                    mech,
                    s.static_load_n[2],
                    r.nsm_stroke_ratio * n.bar_length_m,
                )
            })
        })
        .collect())
}

/// The vertical stiffness change of every mount at payload `factor` (an NSM's tangent at its
/// new equilibrium less its k(0)); `None` if an NSM has no equilibrium within its stroke.
fn nsm_at_payload(nsm: &[Option<NsmMount>], factor: f64) -> Option<Vec<f64>> {
    nsm.iter()
        .map(|m| match m {
            None => Some(0.0),
            Some((mech, load_n, stroke_m)) => {
                let (z, k) = equilibrium_under_load(mech, (factor - 1.0) * load_n)?;
                (z.abs() <= *stroke_m).then(|| k - mech.stiffness_at_zero_n_per_m())
            }
        })
        .collect()
}

/// Wilson score interval at 95 % (z = 1.96) of a pass fraction `k / n`.
pub(super) fn wilson_95(k: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (z, n, p) = (1.96f64, n as f64, k as f64 / n as f64);
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / d;
    [(c - h).max(0.0), (c + h).min(1.0)]
}

pub(super) fn robustness(
    cabin: &Cabin,
    bands: &[CheckBand],
    r: &Rules,
    ctl: &dyn Control,
) -> Result<Robustness, AnalysisError> {
    let mut rng = SplitMix64(r.seed);
    let n = cabin.mounts().len();
    let nsm = nsm_mounts(cabin, r)?;
    let (v, pv) = (r.stiffness_variation, r.payload_variation);
    let mut failed = 0;
    let mut counts = [0usize; 3];
    let mut first = None;
    let mut range = vec![[f64::INFINITY, f64::NEG_INFINITY]; 6];
    for s in 0..r.robustness_samples {
        if ctl.is_cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        let payload = rng.factor(pv);
        let factors: Vec<[f64; 3]> = (0..n)
            .map(|_| std::array::from_fn(|_| rng.factor(v)))
            .collect();
        let fails = match nsm_at_payload(&nsm, payload) {
            None => [false, false, true],
            Some(dkz) => {
                let c = cabin
                    .with_payload(payload, &dkz)
                    .with_stiffness_factors(&factors);
                let (fails, f) = sample_fails(&c, bands, r);
                for (rg, fi) in range.iter_mut().zip(&f) {
                    rg[0] = rg[0].min(*fi);
                    rg[1] = rg[1].max(*fi);
                }
                fails
            }
        };
        for (c, x) in counts.iter_mut().zip(fails) {
            *c += usize::from(x);
        }
        if let Some(i) = fails.iter().position(|x| *x) {
            failed += 1;
            first.get_or_insert((RULES[i].to_string(), s + 1));
        }
        if s % 50 == 0 {
            ctl.progress(0.2 + 0.8 * s as f64 / r.robustness_samples as f64);
        }
    }
    let samples = r.robustness_samples;
    // The most failed rule; a tie goes to the one reported first.
    let most = (0..3)
        .filter(|i| counts[*i] > 0)
        .max_by_key(|i| (counts[*i], std::cmp::Reverse(*i)));
    Ok(Robustness {
        samples,
        failed_samples: failed,
        pass_fraction: if samples > 0 {
            (samples - failed) as f64 / samples as f64
        } else {
            1.0
        },
        pass_fraction_ci95: wilson_95(samples - failed, samples),
        failures_by_rule: RULES
            .iter()
            .zip(counts)
            .map(|(rule, samples)| RuleFailures {
                rule: rule.to_string(),
                samples,
            })
            .collect(),
        most_failed_rule: most.map(|i| RULES[i].to_string()),
        first_failure: first,
        frequency_range_hz: range,
    })
}

#[cfg(test)]
mod tests {
    use super::wilson_95;

    /// Wilson (1927) interval, checked against the closed form for 950 of 1,000.
    #[test]
    fn wilson_interval_of_950_in_1000() {
        let [lo, hi] = wilson_95(950, 1000);
        assert!(
            (lo - 0.934_69).abs() < 1e-5 && (hi - 0.961_87).abs() < 1e-5,
            "{lo} {hi}"
        );
        assert_eq!(wilson_95(0, 0), [0.0, 1.0]);
        let [lo, hi] = wilson_95(1000, 1000);
        assert!(hi == 1.0 && (lo - 0.996_17).abs() < 1e-5, "{lo}");
    }
}
