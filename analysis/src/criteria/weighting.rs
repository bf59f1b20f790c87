//! Frequency weightings of ISO 2631-1 (Wk vertical, Wd horizontal; seated and standing crew)
//! and ISO 2631-2 / ISO 6954:2000 (Wm, buildings and ships), as the standards define them:
//! products of analogue transfer functions in `s = jω`, `ωᵢ = 2π fᵢ` (parameters as tabulated
//! in ISO 8041, gain K = 1, Q₁ = Q₂ = 1/√2):
//!
//! - band-limiting high pass `Hh = s² / (s² + √2 ω₁ s + ω₁²)`
//! - band-limiting low pass  `Hl = ω₂² / (s² + √2 ω₂ s + ω₂²)`
//! - acceleration–velocity transition `Ht = (1 + s/ω₃) / (1 + s/(Q₄ ω₄) + s²/ω₄²)`
//! - upward step (Wk only) `Hs = (s² + s ω₅/Q₅ + ω₅²) / (s² + s ω₆/Q₆ + ω₆²)`
//!
//! They weight acceleration. Above Wm's transition (5.684 Hz) `|Wm| · 2πf → ω₄ = 35.7 s⁻¹`:
//! Wm weights acceleration like velocity there, which is why ISO 6954 can state its limits in
//! mm/s and mm/s² with the ratio 35.7 s⁻¹ (e.g. 214/6).

use nalgebra::Complex;
use std::f64::consts::{PI, SQRT_2};

/// A weighting of ISO 2631.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// ISO 2631-1 vertical (z), seated or standing.
    Wk,
    /// ISO 2631-1 horizontal (x, y), seated or standing.
    Wd,
    /// ISO 2631-2 / ISO 6954:2000, buildings and ships (all directions).
    Wm,
}

/// The parameters of one weighting [Hz] (ISO 8041 table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f4: f64,
    pub q4: f64,
    /// Upward step `(f5, Q5, f6, Q6)`, Wk only.
    pub step: Option<(f64, f64, f64, f64)>,
}

impl Weighting {
    pub fn parameters(self) -> Parameters {
        match self {
            Weighting::Wk => Parameters {
                f1: 0.4,
                f2: 100.0,
                f3: 12.5,
                f4: 12.5,
                q4: 0.63,
                step: Some((2.37, 0.91, 3.35, 0.91)),
            },
            Weighting::Wd => Parameters {
                f1: 0.4,
                f2: 100.0,
                f3: 2.0,
                f4: 2.0,
                q4: 0.63,
                step: None,
            },
            // f1 = 10^-0.1 Hz; f3 = f4 = 1/(0.028 · 2π) Hz (ISO 2631-2:2003).
            Weighting::Wm => Parameters {
                f1: 0.794_328_234_724_281_5,
                f2: 100.0,
                f3: 1.0 / (0.028 * 2.0 * PI),
                f4: 1.0 / (0.028 * 2.0 * PI),
                q4: 0.5,
                step: None,
            },
        }
    }

    /// The complex weighting `W(j 2π f) = Hh · Hl · Ht · Hs` of acceleration.
    pub fn response(self, f_hz: f64) -> Complex<f64> {
        let p = self.parameters();
        let s = Complex::new(0.0, 2.0 * PI * f_hz);
        let w = |f: f64| 2.0 * PI * f;
        let (w1, w2, w3, w4) = (w(p.f1), w(p.f2), w(p.f3), w(p.f4));
        let hh = s * s / (s * s + s * (SQRT_2 * w1) + w1 * w1);
        let hl = Complex::new(w2 * w2, 0.0) / (s * s + s * (SQRT_2 * w2) + w2 * w2);
        let ht = (s / w3 + 1.0) / (s / (p.q4 * w4) + s * s / (w4 * w4) + 1.0);
        let hs = match p.step {
            Some((f5, q5, f6, q6)) => {
                let (w5, w6) = (w(f5), w(f6));
                (s * s + s * (w5 / q5) + w5 * w5) / (s * s + s * (w6 / q6) + w6 * w6)
            }
            None => Complex::new(1.0, 0.0),
        };
        hh * hl * ht * hs
    }

    /// `|W(f)|`, the factor on an acceleration amplitude or rms at `f`.
    pub fn gain(self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }
}

/// The ISO 6954:2000 weighting of a *velocity* component: `|Wm(f)| · 2πf / ω₄`, which tends
/// to 1 above the transition, so the weighted value is in the unit of the velocity and
/// compares with the standard's mm/s limits.
pub fn wm_velocity_gain(f_hz: f64) -> f64 {
    let p = Weighting::Wm.parameters();
    Weighting::Wm.gain(f_hz) * f_hz / p.f4
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same magnitude from the definition in real arithmetic, factor by factor:
    /// `|a + jb|` of each numerator and denominator polynomial at `ω`.
    fn by_definition(wt: Weighting, f: f64) -> f64 {
        let p = wt.parameters();
        let om = 2.0 * PI * f;
        let w = |f: f64| 2.0 * PI * f;
        let quad = |wn: f64, q: f64| ((wn * wn - om * om).powi(2) + (om * wn / q).powi(2)).sqrt();
        let hh = om * om / quad(w(p.f1), 1.0 / SQRT_2);
        let hl = w(p.f2).powi(2) / quad(w(p.f2), 1.0 / SQRT_2);
        let w4 = w(p.f4);
        let ht = (1.0 + (om / w(p.f3)).powi(2)).sqrt() / (quad(w4, p.q4) / (w4 * w4));
        let hs = p
            .step
            .map_or(1.0, |(f5, q5, f6, q6)| quad(w(f5), q5) / quad(w(f6), q6));
        hh * hl * ht * hs
    }

    fn third_octave_centres() -> impl Iterator<Item = f64> {
        // Exact centres 10^(n/10) Hz, n = −3 (0.5 Hz) … 19 (80 Hz).
        (-3..=19).map(|n| 10f64.powf(n as f64 / 10.0))
    }

    /// The complex product equals the definition's magnitude at every third-octave centre
    /// 0.5–80 Hz to 1e-12 (rounding only).
    #[test]
    fn each_weighting_matches_its_definition_at_the_third_octave_centres() {
        for wt in [Weighting::Wk, Weighting::Wd, Weighting::Wm] {
            for f in third_octave_centres() {
                let (a, b) = (wt.gain(f), by_definition(wt, f));
                assert!((a - b).abs() < 1e-12 * b, "{wt:?} at {f} Hz: {a} vs {b}");
            }
        }
    }

    /// ISO 2631-1 table values (three decimals) at the nominal band frequencies: Wk 0.5 →
    /// 0.418, 1 → 0.482, 4 → 0.967, 6.3 → 1.054, 80 → 0.132; Wd 1 → 1.011, 8 → 0.253.
    /// Tolerance ±0.0006 (the tables round to three decimals). At the exact centre 10^0.6 Hz
    /// Wk is 0.965, not 0.967: the table values are those of the nominal frequencies.
    #[test]
    fn iso_2631_1_table_values() {
        for (wt, f, want) in [
            (Weighting::Wk, 0.5, 0.418),
            (Weighting::Wk, 1.0, 0.482),
            (Weighting::Wk, 4.0, 0.967),
            (Weighting::Wk, 6.3, 1.054),
            (Weighting::Wk, 80.0, 0.132),
            (Weighting::Wd, 1.0, 1.011),
            (Weighting::Wd, 8.0, 0.253),
        ] {
            let got = wt.gain(f);
            assert!(
                (got - want).abs() < 6e-4,
                "{wt:?} at {f} Hz: {got} vs {want}"
            );
        }
    }

    /// Wm's Q₄ = 0.5 and f₄ = 5.684 Hz: above the transition Wm weights acceleration like
    /// velocity, `|Wm| · 2πf → ω₄ = 1/0.028 = 35.71 s⁻¹` — the ratio of ISO 6954's
    /// acceleration and velocity limits (214 mm/s² / 6 mm/s = 35.7 s⁻¹). At 31.5 Hz the
    /// band limiting still shows (34.97 s⁻¹); at 1 Hz Wm is 0.833.
    #[test]
    fn wm_weights_acceleration_like_velocity_above_the_transition() {
        let ratio = |f: f64| Weighting::Wm.gain(f) * 2.0 * PI * f;
        assert!((ratio(31.5) - 34.975).abs() < 1e-3, "{}", ratio(31.5));
        assert!((214.0f64 / 6.0 * 0.028 - 1.0).abs() < 2e-3); // the table rounds to 3 digits
        assert!((Weighting::Wm.gain(1.0) - 0.833).abs() < 1e-3);
        // The transition alone: |Ht| · ω → ω₄ as f → ∞ (0.1 % at 1 kHz, where Q₄'s term
        // s/(Q₄ω₄) has faded against s²/ω₄²), rising monotonically from the transition on.
        let p = Weighting::Wm.parameters();
        let ht_om = |f: f64| {
            let s = Complex::new(0.0, 2.0 * PI * f);
            let (w3, w4) = (2.0 * PI * p.f3, 2.0 * PI * p.f4);
            ((s / w3 + 1.0) / (s / (p.q4 * w4) + s * s / (w4 * w4) + 1.0)).norm() * s.im
        };
        assert!((ht_om(1000.0) / (1.0 / 0.028) - 1.0).abs() < 1e-3);
        assert!(
            ht_om(10.0) < ht_om(20.0) && ht_om(20.0) < ht_om(40.0) && ht_om(40.0) < ht_om(1000.0)
        );
        // Q4 is what sets the transition's shape: at f4 the velocity gain is
        // |1 + j| / (1/Q4) · (Hh·Hl ≈ 1) = √2 · Q4 = 0.707.
        let at_f4 = wm_velocity_gain(Weighting::Wm.parameters().f4);
        assert!((at_f4 - SQRT_2 * 0.5).abs() < 5e-3, "{at_f4}");
    }

    /// Wk's upward step alone has low-frequency gain (f5/f6)² = 0.5 and high-frequency gain 1.
    #[test]
    fn upward_step_gains() {
        let (f5, q5, f6, q6) = Weighting::Wk.parameters().step.unwrap();
        let hs = |f: f64| {
            let om = 2.0 * PI * f;
            let quad =
                |wn: f64, q: f64| ((wn * wn - om * om).powi(2) + (om * wn / q).powi(2)).sqrt();
            quad(2.0 * PI * f5, q5) / quad(2.0 * PI * f6, q6)
        };
        assert!((hs(1e-4) - (f5 / f6).powi(2)).abs() < 1e-6);
        assert!(((f5 / f6).powi(2) - 0.5).abs() < 1e-3);
        assert!((hs(1e4) - 1.0).abs() < 1e-6);
    }
}
