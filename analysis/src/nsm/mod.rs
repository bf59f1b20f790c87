//! Negative stiffness mechanism (thesis §4.1): the rigid-bar mechanism beside the
//! load-bearing main spring k1, its force and stiffness laws and its sizing (§4.1.3). The
//! `nsm_sizing` kind is `kinds::nsm_sizing`.
//!
//! Geometry (thesis fig. 4-4, 4-8): two rigid bars of length L meet at a central hinge on the
//! payload; each outer end is pushed inward by a horizontal preload. At a vertical deflection z
//! each bar is inclined by θ = asin(z/L), so each preload P contributes a vertical force
//! `P tan θ` pushing the payload *away* from centre — the negative stiffness. The factor 2 in
//! every law is the two bars.
//!
//! The laws are singular at |z| = L (θ = 90°) and undefined beyond: every evaluation returns
//! `None` outside |z| < L, never NaN.

pub mod sizing;

use crate::restoring::Restoring;

/// `√(1 − (z/L)²) = cos θ`, computed as `√((1 − u)(1 + u))` so it stays accurate near |u| → 1.
/// `None` outside the open domain |z| < L (or if it rounds to 0, where the laws are infinite).
fn cos_angle(z_m: f64, bar_length_m: f64) -> Option<f64> {
    let u = z_m / bar_length_m;
    if !u.is_finite() || u.abs() >= 1.0 {
        return None;
    }
    let s = ((1.0 - u) * (1.0 + u)).sqrt();
    (s > 0.0).then_some(s)
}

/// Spring-preloaded rigid-bar NSM with its main spring (thesis §4.1.2–4.1.3): the preload is
/// given by a secondary spring of rate k2 per bar, compressed by Ls at z = 0, so the preload
/// falls as the bars tilt (`P(z) = k2 (Ls − ΔL)`, eq. 65–67).
///
/// Model assumption (stated in every report): the secondary springs are *attached* to the bar
/// ends, so beyond the travel at which a spring reaches its free length (ΔL = Ls) it goes
/// into tension and pulls, and eq. 69 holds unchanged on the whole domain |z| < L.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringPreloadedNsm {
    /// Load-bearing main spring k1 [N/m].
    pub main_stiffness_n_per_m: f64,
    /// Secondary (preload) spring k2 of each bar [N/m].
    pub secondary_stiffness_n_per_m: f64,
    /// Bar length L [m].
    pub bar_length_m: f64,
    /// Preload compression Ls of the secondary springs at z = 0 [m].
    pub preload_compression_m: f64,
}

impl SpringPreloadedNsm {
    /// Preload at z = 0: `P = k2 Ls` [N] (thesis eq. 76).
    pub fn preload_n(&self) -> f64 {
        self.secondary_stiffness_n_per_m * self.preload_compression_m
    }

    /// Shortening of the preload spring's travel, `ΔL = L (1 − √(1 − z²/L²))` [m] (thesis
    /// eq. 66–67); `None` outside |z| < L.
    pub fn spring_extension_m(&self, z_m: f64) -> Option<f64> {
        let s = cos_angle(z_m, self.bar_length_m)?;
        Some(self.bar_length_m * (1.0 - s))
    }

    /// Preload at deflection z: `P(z) = k2 (Ls − ΔL)` [N] (thesis eq. 65); negative beyond the
    /// free-length travel (the attached spring pulls).
    pub fn preload_at_n(&self, z_m: f64) -> Option<f64> {
        Some(
            self.secondary_stiffness_n_per_m
                * (self.preload_compression_m - self.spring_extension_m(z_m)?),
        )
    }

    /// Small-deflection stiffness `k(0) = k1 − 2 k2 Ls / L = k1 − 2P/L` [N/m] (thesis eq. 72).
    pub fn stiffness_at_zero_n_per_m(&self) -> f64 {
        self.main_stiffness_n_per_m - 2.0 * self.preload_n() / self.bar_length_m
    }

    /// Force of the mechanism alone (without k1):
    /// `F_NSM = −2 k2 (Ls − L(1 − √(1 − z²/L²))) (z/L)/√(1 − z²/L²)` [N] (thesis eq. 68 with
    /// the `tan θ` of eq. 60–61 that eq. 68 drops; eq. 69 has it).
    pub fn nsm_force_n(&self, z_m: f64) -> Option<f64> {
        let l = self.bar_length_m;
        let s = cos_angle(z_m, l)?;
        let p = self.secondary_stiffness_n_per_m * (self.preload_compression_m - l * (1.0 - s));
        Some(-2.0 * p * (z_m / l) / s)
    }

    /// Total restoring force `F = k1 z + F_NSM(z)` [N] (thesis eq. 69).
    pub fn total_force_n(&self, z_m: f64) -> Option<f64> {
        Some(self.main_stiffness_n_per_m * z_m + self.nsm_force_n(z_m)?)
    }

    /// Total tangent stiffness `dF/dz` [N/m] (thesis eq. 70/71). Written with `u = z/L`,
    /// `s = √(1 − u²)`: `k = k1 − 2 k2 [ (Ls + L(s − 1)) / (L s³) − u²/s² ]`, which is eq. 70
    /// after dividing numerator and denominator by `L²` (`L² − z² = L² s²`); the form avoids
    /// the cancellation of eq. 71's numerator near z = 0.
    pub fn total_stiffness_n_per_m(&self, z_m: f64) -> Option<f64> {
        let l = self.bar_length_m;
        let s = cos_angle(z_m, l)?;
        let u = z_m / l;
        let bracket =
            (self.preload_compression_m + l * (s - 1.0)) / (l * s * s * s) - u * u / (s * s);
        Some(self.main_stiffness_n_per_m - 2.0 * self.secondary_stiffness_n_per_m * bracket)
    }

    /// Deflection at which a preload spring reaches its free length (ΔL = Ls), where the NSM
    /// force reverses (thesis §4.1.4: k2 should make the load reverse within the stroke):
    /// `z = L √(1 − (1 − Ls/L)²)` [m]. `None` when Ls ≥ L: the spring never gets there
    /// inside the domain.
    pub fn free_length_deflection_m(&self) -> Option<f64> {
        let l = self.bar_length_m;
        let r = 1.0 - self.preload_compression_m / l;
        (r > 0.0).then(|| l * ((1.0 - r) * (1.0 + r)).sqrt())
    }

    /// Cubic coefficient of the expansion `F ≈ k(0) z + k3 z³`: `k3 = k2 (L − Ls) / L³`
    /// [N/m³] (series of eq. 69 to third order). Hardening iff Ls < L; Ls = L makes the
    /// mechanism exactly linear (`F = (k1 − 2 k2) z`).
    pub fn cubic_stiffness_n_per_m3(&self) -> f64 {
        let l = self.bar_length_m;
        self.secondary_stiffness_n_per_m * (l - self.preload_compression_m) / (l * l * l)
    }
}

impl Restoring for SpringPreloadedNsm {
    fn force_n(&self, y_m: f64) -> Option<f64> {
        self.total_force_n(y_m)
    }
    fn stiffness_n_per_m(&self, y_m: f64) -> Option<f64> {
        self.total_stiffness_n_per_m(y_m)
    }
    fn domain_limit_m(&self) -> f64 {
        self.bar_length_m
    }
}

impl From<&crate::cabin::NsmParams> for SpringPreloadedNsm {
    fn from(p: &crate::cabin::NsmParams) -> Self {
        SpringPreloadedNsm {
            main_stiffness_n_per_m: p.main_stiffness_n_per_m,
            secondary_stiffness_n_per_m: p.secondary_stiffness_n_per_m,
            bar_length_m: p.bar_length_m,
            preload_compression_m: p.preload_compression_m,
        }
    }
}

impl From<&SpringPreloadedNsm> for crate::cabin::NsmParams {
    fn from(n: &SpringPreloadedNsm) -> Self {
        crate::cabin::NsmParams {
            main_stiffness_n_per_m: n.main_stiffness_n_per_m,
            secondary_stiffness_n_per_m: n.secondary_stiffness_n_per_m,
            bar_length_m: n.bar_length_m,
            preload_compression_m: n.preload_compression_m,
        }
    }
}

/// Constant-preload variant (thesis §4.1.1): the preload P does not change with deflection.
/// Unlike the spring-preloaded mechanism it *softens* (its stiffness falls as |z| grows).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantPreloadNsm {
    /// Load-bearing main spring k1 [N/m].
    pub main_stiffness_n_per_m: f64,
    /// Constant horizontal preload P on each bar [N].
    pub preload_n: f64,
    /// Bar length L [m].
    pub bar_length_m: f64,
}

impl ConstantPreloadNsm {
    /// `k(0) = k1 − 2P/L` [N/m] (thesis eq. 63, 72).
    pub fn stiffness_at_zero_n_per_m(&self) -> f64 {
        self.main_stiffness_n_per_m - 2.0 * self.preload_n / self.bar_length_m
    }

    /// Force of the mechanism alone: `F_NSM = −2P (z/L)/√(1 − z²/L²)` [N] (thesis eq. 61).
    pub fn nsm_force_n(&self, z_m: f64) -> Option<f64> {
        let s = cos_angle(z_m, self.bar_length_m)?;
        Some(-2.0 * self.preload_n * (z_m / self.bar_length_m) / s)
    }

    /// Total force `F = k1 z + F_NSM` [N] (thesis eq. 58, 59, 61).
    pub fn total_force_n(&self, z_m: f64) -> Option<f64> {
        Some(self.main_stiffness_n_per_m * z_m + self.nsm_force_n(z_m)?)
    }

    /// Total stiffness `k1 − 2PL/((L² − z²)√(1 − z²/L²)) = k1 − 2P/(L s³)` [N/m] (thesis eq. 62).
    pub fn total_stiffness_n_per_m(&self, z_m: f64) -> Option<f64> {
        let s = cos_angle(z_m, self.bar_length_m)?;
        Some(self.main_stiffness_n_per_m - 2.0 * self.preload_n / (self.bar_length_m * s * s * s))
    }
}

impl Restoring for ConstantPreloadNsm {
    fn force_n(&self, y_m: f64) -> Option<f64> {
        self.total_force_n(y_m)
    }
    fn stiffness_n_per_m(&self, y_m: f64) -> Option<f64> {
        self.total_stiffness_n_per_m(y_m)
    }
    fn domain_limit_m(&self) -> f64 {
        self.bar_length_m
    }
}

/// Either mechanism, for the code that evaluates curves of both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mechanism {
    SpringPreloaded(SpringPreloadedNsm),
    ConstantPreload(ConstantPreloadNsm),
}

impl Mechanism {
    pub fn main_stiffness_n_per_m(&self) -> f64 {
        match self {
            Mechanism::SpringPreloaded(m) => m.main_stiffness_n_per_m,
            Mechanism::ConstantPreload(m) => m.main_stiffness_n_per_m,
        }
    }
    pub fn bar_length_m(&self) -> f64 {
        match self {
            Mechanism::SpringPreloaded(m) => m.bar_length_m,
            Mechanism::ConstantPreload(m) => m.bar_length_m,
        }
    }
    /// Preload at z = 0 [N].
    pub fn preload_n(&self) -> f64 {
        match self {
            Mechanism::SpringPreloaded(m) => m.preload_n(),
            Mechanism::ConstantPreload(m) => m.preload_n,
        }
    }
    pub fn stiffness_at_zero_n_per_m(&self) -> f64 {
        match self {
            Mechanism::SpringPreloaded(m) => m.stiffness_at_zero_n_per_m(),
            Mechanism::ConstantPreload(m) => m.stiffness_at_zero_n_per_m(),
        }
    }
    pub fn nsm_force_n(&self, z_m: f64) -> Option<f64> {
        match self {
            Mechanism::SpringPreloaded(m) => m.nsm_force_n(z_m),
            Mechanism::ConstantPreload(m) => m.nsm_force_n(z_m),
        }
    }
}

impl Restoring for Mechanism {
    fn force_n(&self, y_m: f64) -> Option<f64> {
        match self {
            Mechanism::SpringPreloaded(m) => m.total_force_n(y_m),
            Mechanism::ConstantPreload(m) => m.total_force_n(y_m),
        }
    }
    fn stiffness_n_per_m(&self, y_m: f64) -> Option<f64> {
        match self {
            Mechanism::SpringPreloaded(m) => m.total_stiffness_n_per_m(y_m),
            Mechanism::ConstantPreload(m) => m.total_stiffness_n_per_m(y_m),
        }
    }
    fn domain_limit_m(&self) -> f64 {
        self.bar_length_m()
    }
}

/// The mechanism of a mount's NSM as the cabin states it (always the spring-preloaded
/// variant: thesis eq. 69).
impl From<&crate::cabin::NsmParams> for Mechanism {
    fn from(n: &crate::cabin::NsmParams) -> Mechanism {
        Mechanism::SpringPreloaded(SpringPreloadedNsm {
            main_stiffness_n_per_m: n.main_stiffness_n_per_m,
            secondary_stiffness_n_per_m: n.secondary_stiffness_n_per_m,
            bar_length_m: n.bar_length_m,
            preload_compression_m: n.preload_compression_m,
        })
    }
}

/// Static equilibrium of `mech` under an extra vertical load `dw_n` [N] (positive: a heavier
/// payload, the mount moves down), on the stable branch that starts at z = 0, with the
/// tangent stiffness there: `F(z) = −ΔW`, `F` the total force (thesis eq. 69; k(0) eq. 72).
/// `None` where the loaded position is unstable (k(0) ≤ 0) or the force peaks below the load
/// before |z| reaches L (the mechanism snaps through). The same answer as the payload cases of
/// `sizing::evaluate` (which scan 4,096 steps); this one takes a safeguarded Newton iteration
/// so a robustness study can call it per sample.
pub fn equilibrium_under_load(mech: &Mechanism, dw_n: f64) -> Option<(f64, f64)> {
    let l = mech.bar_length_m();
    let k0 = mech.stiffness_n_per_m(0.0)?;
    if k0 <= 0.0 {
        return None;
    }
    let w = dw_n.abs();
    let sign = if dw_n > 0.0 { -1.0 } else { 1.0 };
    if w == 0.0 {
        return Some((0.0, k0));
    }
    // F is odd: solve F(t) = w for t ≥ 0. Bracket [lo, hi] with F(lo) < w ≤ F(hi).
    let (mut lo, mut hi) = (0.0, l * (1.0 - 1e-12));
    let mut t = (w / k0).min(0.5 * hi);
    let mut solved = false;
    for _ in 0..100 {
        let (ft, kt) = (mech.force_n(t)?, mech.stiffness_n_per_m(t)?);
        if ft >= w {
            hi = t;
        } else {
            lo = t;
        }
        if (ft - w).abs() <= 1e-12 * w || hi - lo <= 1e-15 * l {
            solved = true;
            break;
        }
        let next = t + (w - ft) / kt;
        t = if kt > 0.0 && next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
    }
    if !solved || mech.force_n(t)? < w * (1.0 - 1e-9) {
        return None;
    }
    // The branch from 0 must rise all the way to t: a k ≤ 0 on the way means the force
    // peaked below the load (snap-through), whatever lies beyond.
    let rising = (1..=64).all(|i| {
        mech.stiffness_n_per_m(t * i as f64 / 64.0)
            .is_some_and(|k| k > 0.0)
    });
    if !rising {
        return None;
    }
    Some((sign * t, mech.stiffness_n_per_m(t)?))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The robustness rule's Newton equilibrium equals the sizing's scan (4,096 steps and
    /// bisection) on the payload cases of both Shanti Sagar designs and a snapping one.
    #[test]
    fn equilibrium_under_load_matches_the_sizings_payload_cases() {
        for (l, ls) in [(0.1, 0.0431115), (0.2, 0.086223), (0.1, 0.049)] {
            let mech = Mechanism::SpringPreloaded(SpringPreloadedNsm {
                main_stiffness_n_per_m: 980_665.0,
                secondary_stiffness_n_per_m: 1.0e6,
                bar_length_m: l,
                preload_compression_m: ls,
            });
            let (s, _) = sizing::evaluate(&mech, 3000.0, 0.5 * l, None);
            for c in &s.payload_sensitivity {
                let got = equilibrium_under_load(&mech, c.load_change_n);
                match (got, c.equilibrium_shift_m, c.stiffness_n_per_m) {
                    (Some((z, k)), Some(z0), Some(k0)) => {
                        assert!((z - z0).abs() < 1e-9 * l, "L {l}: {z} vs {z0}");
                        assert!((k - k0).abs() < 1e-6 * k0.abs().max(1.0), "{k} vs {k0}");
                    }
                    (None, None, _) => {}
                    other => panic!("L {l}, Ls {ls}: {other:?}"),
                }
            }
        }
    }

    fn proto() -> SpringPreloadedNsm {
        SpringPreloadedNsm {
            main_stiffness_n_per_m: 450.0,
            secondary_stiffness_n_per_m: 2000.0,
            bar_length_m: 0.1,
            preload_compression_m: 0.006,
        }
    }

    /// Stiffness is the derivative of the force: central differences with h = 1e-6 L have a
    /// truncation error ~h² k''' and rounding ~ε F/h; 1e-6 relative covers both.
    #[test]
    fn stiffness_is_derivative_of_force() {
        let n = proto();
        let c = ConstantPreloadNsm {
            main_stiffness_n_per_m: 450.0,
            preload_n: 12.0,
            bar_length_m: 0.1,
        };
        for i in -9..=9 {
            let z = 0.01 * i as f64;
            let h = 1e-7;
            let fd =
                (n.total_force_n(z + h).unwrap() - n.total_force_n(z - h).unwrap()) / (2.0 * h);
            let k = n.total_stiffness_n_per_m(z).unwrap();
            assert!(
                (fd - k).abs() <= 1e-6 * k.abs().max(450.0),
                "z={z}: fd {fd} vs k {k}"
            );
            let fd =
                (c.total_force_n(z + h).unwrap() - c.total_force_n(z - h).unwrap()) / (2.0 * h);
            let k = c.total_stiffness_n_per_m(z).unwrap();
            assert!(
                (fd - k).abs() <= 1e-6 * k.abs().max(450.0),
                "z={z}: fd {fd} vs k {k}"
            );
        }
    }

    /// The simplified stiffness equals the thesis' eq. 71 as printed (to rounding, 1e-9).
    #[test]
    fn stiffness_matches_eq71_literally() {
        let n = proto();
        let (k1, k2, l, ls) = (450.0, 2000.0, 0.1, 0.006);
        for i in -9..=9 {
            let z: f64 = 0.0105 * i as f64;
            let r = (1.0 - z * z / (l * l)).sqrt();
            let eq71 = k1
                + k2 * (-2.0 * l * ls + 2.0 * z * z * r + l * l * (2.0 - 2.0 * r))
                    / ((l * l - z * z) * r);
            let k = n.total_stiffness_n_per_m(z).unwrap();
            assert!(
                (eq71 - k).abs() <= 1e-9 * eq71.abs().max(1.0),
                "z={z}: {eq71} vs {k}"
            );
        }
    }

    #[test]
    fn undefined_outside_the_bar_length_never_nan() {
        let n = proto();
        for z in [0.1, -0.1, 0.2, f64::NAN, f64::INFINITY] {
            assert_eq!(n.total_force_n(z), None);
            assert_eq!(n.total_stiffness_n_per_m(z), None);
        }
        let f = n.total_force_n(0.1 * (1.0 - 1e-15)).unwrap();
        assert!(f.is_finite());
    }

    #[test]
    fn free_length_and_cubic_term() {
        let n = proto();
        let z = n.free_length_deflection_m().unwrap();
        assert!(n.preload_at_n(z).unwrap().abs() < 1e-9);
        assert!(n.nsm_force_n(z).unwrap().abs() < 1e-9);
        // k(z) − k(0) ≈ 3 k3 z² for small z (relative 1e-3 at z = 1e-3 L: next term ~ u²).
        let dz = 1e-4;
        let dk = n.total_stiffness_n_per_m(dz).unwrap() - n.stiffness_at_zero_n_per_m();
        let pred = 3.0 * n.cubic_stiffness_n_per_m3() * dz * dz;
        assert!((dk - pred).abs() <= 1e-3 * pred.abs(), "{dk} vs {pred}");
        // Ls = L: exactly linear.
        let lin = SpringPreloadedNsm {
            preload_compression_m: 0.1,
            ..n
        };
        let k0 = lin.stiffness_at_zero_n_per_m();
        assert!((lin.total_stiffness_n_per_m(0.09).unwrap() - k0).abs() < 1e-6 * k0.abs());
    }
}
