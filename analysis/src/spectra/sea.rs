//! Sea-state spectra: JONSWAP and Pierson–Moskowitz (DNV-RP-C205 §3.5.5; thesis §3.2 names
//! waves below 0.3 Hz as the vessel's lowest excitation).
//!
//! `S_PM(ω) = 5/16 · Hs² ωp⁴ ω⁻⁵ · exp(−5/4 (ω/ωp)⁻⁴)`  [m² s/rad]
//! `S_J(ω)  = A · S_PM(ω) · γ^exp(−(ω − ωp)² / (2 σ² ωp²))`, σ = σa for ω ≤ ωp, σb above.
//!
//! `A` is DNV's `A_γ = 1 − 0.287 ln γ` (an approximation: ∫S dω misses Hs²/16 by +0.24 % at
//! γ = 3.3 and −1.75 % at γ = 7), or, with [`Normalisation::Integral`], the exact factor that
//! makes `m0 = Hs²/16`. The PM spectrum integrates to Hs²/16 in closed form, so only the
//! peak-enhancement term `∫ S_PM (γ^r − 1) dω` is integrated numerically, over the narrow band
//! where it is not negligible.

use std::f64::consts::PI;

/// How the JONSWAP spectrum is scaled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Normalisation {
    /// DNV-RP-C205's `A_γ = 1 − 0.287 ln γ`.
    #[default]
    Dnv,
    /// Scaled so that `m0 = Hs²/16` exactly.
    Integral,
}

/// Why a sea state cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeaStateError {
    #[error("significant wave height must be a finite number > 0 m")]
    WaveHeight,
    #[error("peak period must be a finite number > 0 s")]
    PeakPeriod,
    #[error("peak-enhancement factor γ must be a finite number ≥ 1")]
    Gamma,
    #[error("spectral width σ must be a finite number > 0")]
    Sigma,
}

/// DNV-RP-C205 (3.5.5.5): γ from `φ = Tp/√Hs` — 5 for φ ≤ 3.6, `exp(5.75 − 1.15 φ)` for
/// 3.6 < φ < 5, 1 for φ ≥ 5 (Tp in s, Hs in m).
pub fn dnv_gamma(hs_m: f64, tp_s: f64) -> f64 {
    let phi = tp_s / hs_m.sqrt();
    if phi <= 3.6 {
        5.0
    } else if phi < 5.0 {
        (5.75 - 1.15 * phi).exp()
    } else {
        1.0
    }
}

/// A validated JONSWAP sea state (γ = 1 is Pierson–Moskowitz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaState {
    hs_m: f64,
    tp_s: f64,
    gamma: f64,
    sigma_a: f64,
    sigma_b: f64,
    normalisation: Normalisation,
    /// The factor `A` in front of `S_PM · γ^r`.
    scale: f64,
}

impl SeaState {
    /// Default spectral widths of DNV-RP-C205.
    pub const SIGMA_A: f64 = 0.07;
    pub const SIGMA_B: f64 = 0.09;

    /// A JONSWAP sea state; `gamma: None` takes [`dnv_gamma`].
    pub fn jonswap(
        hs_m: f64,
        tp_s: f64,
        gamma: Option<f64>,
        sigma_a: f64,
        sigma_b: f64,
        normalisation: Normalisation,
    ) -> Result<SeaState, SeaStateError> {
        if !(hs_m.is_finite() && hs_m > 0.0) {
            return Err(SeaStateError::WaveHeight);
        }
        if !(tp_s.is_finite() && tp_s > 0.0) {
            return Err(SeaStateError::PeakPeriod);
        }
        let gamma = gamma.unwrap_or_else(|| dnv_gamma(hs_m, tp_s));
        if !(gamma.is_finite() && gamma >= 1.0) {
            return Err(SeaStateError::Gamma);
        }
        if !(sigma_a.is_finite() && sigma_a > 0.0 && sigma_b.is_finite() && sigma_b > 0.0) {
            return Err(SeaStateError::Sigma);
        }
        let mut s = SeaState {
            hs_m,
            tp_s,
            gamma,
            sigma_a,
            sigma_b,
            normalisation,
            scale: 1.0,
        };
        s.scale = match normalisation {
            Normalisation::Dnv => 1.0 - 0.287 * gamma.ln(),
            // m0 = A (Hs²/16 + E) with E the peak-enhancement integral: A = (Hs²/16)/(Hs²/16 + E).
            Normalisation::Integral => {
                let m0_pm = hs_m * hs_m / 16.0;
                m0_pm / (m0_pm + s.enhancement_integral())
            }
        };
        Ok(s)
    }

    /// Pierson–Moskowitz: JONSWAP with γ = 1 (both normalisations give A = 1).
    pub fn pierson_moskowitz(hs_m: f64, tp_s: f64) -> Result<SeaState, SeaStateError> {
        SeaState::jonswap(
            hs_m,
            tp_s,
            Some(1.0),
            Self::SIGMA_A,
            Self::SIGMA_B,
            Normalisation::Dnv,
        )
    }

    pub fn hs_m(&self) -> f64 {
        self.hs_m
    }
    pub fn tp_s(&self) -> f64 {
        self.tp_s
    }
    pub fn gamma(&self) -> f64 {
        self.gamma
    }
    pub fn sigma_a(&self) -> f64 {
        self.sigma_a
    }
    pub fn sigma_b(&self) -> f64 {
        self.sigma_b
    }
    pub fn normalisation(&self) -> Normalisation {
        self.normalisation
    }
    /// The normalising factor `A` actually used.
    pub fn scale(&self) -> f64 {
        self.scale
    }
    /// Peak angular frequency ωp = 2π/Tp [rad/s].
    pub fn omega_p(&self) -> f64 {
        2.0 * PI / self.tp_s
    }

    /// Pierson–Moskowitz part `S_PM(ω)` [m² s/rad]; 0 for ω ≤ 0.
    fn pm(&self, omega: f64) -> f64 {
        if omega <= 0.0 {
            return 0.0;
        }
        let wp = self.omega_p();
        let x = wp / omega;
        let x4 = x * x * x * x;
        // 5/16 Hs² ωp⁴ ω⁻⁵ = 5/16 Hs² x⁴ / ω. exp(−1.25 x⁴) is exactly 0 in f64 beyond
        // 1.25 x⁴ ≈ 745, and far below the peak (ω ≲ 1e-77 ωp) x⁴ itself overflows, where the
        // product would be ∞·0 = NaN: the spectrum is 0 there.
        if 1.25 * x4 > 745.2 {
            return 0.0;
        }
        5.0 / 16.0 * self.hs_m * self.hs_m * x4 / omega * (-1.25 * x4).exp()
    }

    /// Peak-enhancement exponent `r = exp(−(ω − ωp)²/(2σ²ωp²))`.
    fn r(&self, omega: f64) -> f64 {
        let wp = self.omega_p();
        let sigma = if omega <= wp {
            self.sigma_a
        } else {
            self.sigma_b
        };
        let d = (omega - wp) / (sigma * wp);
        (-0.5 * d * d).exp()
    }

    /// Wave-elevation spectrum `S(ω)` [m² s/rad] (DNV-RP-C205 eq. 3.5.5.4).
    pub fn s_omega(&self, omega: f64) -> f64 {
        let pm = self.pm(omega);
        if pm == 0.0 || self.gamma == 1.0 {
            return self.scale * pm;
        }
        self.scale * pm * self.gamma.powf(self.r(omega))
    }

    /// Wave-elevation spectrum per Hz `S(f) = 2π S(ω = 2πf)` [m²/Hz].
    pub fn s_hz(&self, f_hz: f64) -> f64 {
        2.0 * PI * self.s_omega(2.0 * PI * f_hz)
    }

    /// `E = ∫ S_PM (γ^r − 1) dω`: the part of ∫S_J that the closed form of PM lacks. The
    /// integrand is below 1e-16 of its peak beyond 9σ from ωp, so composite Simpson over
    /// ωp(1 ± 9σ) with 4,000 panels is exact to rounding.
    fn enhancement_integral(&self) -> f64 {
        if self.gamma == 1.0 {
            return 0.0;
        }
        let wp = self.omega_p();
        let a = (wp * (1.0 - 9.0 * self.sigma_a)).max(0.0);
        let b = wp * (1.0 + 9.0 * self.sigma_b);
        let g = |w: f64| self.pm(w) * (self.gamma.powf(self.r(w)) - 1.0);
        // Split at ωp: σ changes there, so the integrand has a kink.
        simpson(g, a, wp, 2000) + simpson(g, wp, b, 2000)
    }

    /// `m0 = ∫ S(ω) dω` [m²], from the closed form of PM plus the enhancement integral.
    pub fn m0_m2(&self) -> f64 {
        self.scale * (self.hs_m * self.hs_m / 16.0 + self.enhancement_integral())
    }
}

/// Composite Simpson rule with `n` (even) panels.
pub(crate) fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let n = n + n % 2;
    let h = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        let w = if i % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(a + i as f64 * h);
    }
    sum * h / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dnv(hs: f64, tp: f64, g: f64) -> SeaState {
        SeaState::jonswap(hs, tp, Some(g), 0.07, 0.09, Normalisation::Dnv).unwrap()
    }

    /// Published check vector (Hs = 2 m, Tp = 10 s, γ = 3.3, DNV normalisation, σ 0.07/0.09)
    /// at ω = linspace(0.1, π, 10) rad/s, to 1e-6 absolute (the vector has 8 decimals).
    #[test]
    fn jonswap_matches_the_published_vector() {
        let want = [
            0.0, 0.03985516, 0.27677771, 0.06581066, 0.01900272, 0.00684205, 0.0029088, 0.00139781,
            0.00073696, 0.00041764,
        ];
        let s = dnv(2.0, 10.0, 3.3);
        for (i, w) in want.iter().enumerate() {
            let omega = 0.1 + i as f64 * (PI - 0.1) / 9.0;
            let got = s.s_omega(omega);
            assert!((got - w).abs() < 1e-6, "ω = {omega}: {got} vs {w}");
        }
    }

    /// ∫S dω against Hs²/16: the A_γ form is off by a known amount (+0.24 % at γ = 3.3,
    /// −1.75 % at γ = 7; checked against a 200,000-panel midpoint rule over 0.01–60 rad/s),
    /// asserted to ±0.01 percentage points; the integral normalisation within 0.1 % (it is
    /// exact to the quadrature: 1e-9 asserted) for γ from 1 to 7.
    #[test]
    fn zeroth_moment_against_hs_squared_over_16() {
        let hs = 2.0;
        let target = hs * hs / 16.0;
        let err = |s: &SeaState| s.m0_m2() / target - 1.0;
        assert!((err(&dnv(hs, 10.0, 3.3)) - 0.00242).abs() < 1e-4);
        assert!((err(&dnv(hs, 10.0, 7.0)) + 0.01753).abs() < 1e-4);
        for g in [1.0, 1.5, 2.0, 3.3, 5.0, 7.0] {
            let s =
                SeaState::jonswap(hs, 10.0, Some(g), 0.07, 0.09, Normalisation::Integral).unwrap();
            assert!(err(&s).abs() < 1e-9, "γ = {g}: {}", err(&s));
            // Independent quadrature of the whole spectrum (not the closed form + E).
            let whole = simpson(|w| s.s_omega(w), 1e-3, 40.0, 400_000);
            assert!((whole / target - 1.0).abs() < 1e-3, "γ = {g}: {whole}");
        }
    }

    /// The JONSWAP peak sits at ωp (dS/dω changes sign there); PM's maximum of S_PM is at ωp too.
    #[test]
    fn peak_at_omega_p() {
        for g in [1.0, 3.3, 7.0] {
            let s = dnv(3.0, 8.0, g);
            let wp = s.omega_p();
            let h = 1e-4 * wp;
            assert!(s.s_omega(wp) > s.s_omega(wp - h) && s.s_omega(wp) > s.s_omega(wp + h));
        }
    }

    /// γ = 1 is Pierson–Moskowitz exactly, and S(f) = 2π S(ω).
    #[test]
    fn pierson_moskowitz_limit() {
        let pm = SeaState::pierson_moskowitz(2.0, 10.0).unwrap();
        let j1 =
            SeaState::jonswap(2.0, 10.0, Some(1.0), 0.07, 0.09, Normalisation::Integral).unwrap();
        for w in [0.3, 0.628, 1.0, 2.0] {
            assert_eq!(pm.s_omega(w), j1.s_omega(w));
            let by_hand = 5.0 / 16.0
                * 4.0
                * (0.2 * PI).powi(4)
                * w.powi(-5)
                * (-1.25 * (w / (0.2 * PI)).powi(-4)).exp();
            assert!((pm.s_omega(w) - by_hand).abs() < 1e-15 * by_hand.max(1.0));
            let f = w / (2.0 * PI);
            assert!((pm.s_hz(f) - 2.0 * PI * pm.s_omega(w)).abs() < 1e-15);
        }
        assert_eq!(pm.scale(), 1.0);
        assert!((pm.m0_m2() - 0.25).abs() < 1e-15);
    }

    #[test]
    fn dnv_gamma_rule() {
        assert_eq!(dnv_gamma(4.0, 7.0), 5.0); // φ = 3.5
        assert_eq!(dnv_gamma(1.0, 6.0), 1.0); // φ = 6
        let g = dnv_gamma(4.0, 8.4); // φ = 4.2
        assert!((g - (5.75f64 - 1.15 * 4.2).exp()).abs() < 1e-12);
    }

    #[test]
    fn rejects_what_is_not_a_sea_state() {
        let j = |hs, tp, g| SeaState::jonswap(hs, tp, g, 0.07, 0.09, Normalisation::Dnv);
        assert_eq!(j(0.0, 10.0, None), Err(SeaStateError::WaveHeight));
        assert_eq!(j(2.0, f64::NAN, None), Err(SeaStateError::PeakPeriod));
        assert_eq!(j(2.0, 10.0, Some(0.5)), Err(SeaStateError::Gamma));
    }

    /// Far below the peak the spectrum is 0, not ∞·0 = NaN (schemathesis asked for the
    /// statistics of the band 0–1e-280 Hz).
    #[test]
    fn far_below_the_peak_the_spectrum_is_zero_not_nan() {
        let sea = SeaState::jonswap(2.5, 8.0, Some(3.3), 0.07, 0.09, Normalisation::Dnv).unwrap();
        for f in [1e-280, 1e-100, 1e-20, 1e-3] {
            let s = sea.s_hz(f);
            assert!(s == 0.0, "S({f} Hz) = {s}");
        }
        assert!(sea.s_hz(0.125) > 0.0);
    }
}
