//! Spectral moments and band rms of a one-sided PSD per Hz.
//!
//! `m_n = ∫ fⁿ S(f) df` over a stated band (moments in Hz: `Tz = √(m0/m2)`, `Tm01 = m0/m1`,
//! `Hs = 4√m0` for wave elevation). A band is always stated: m4 of a sea-state spectrum
//! diverges (its tail falls as f⁻⁵), so a moment without its band means nothing.

/// Moments of a PSD over `[min_hz, max_hz]`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Moments {
    pub min_hz: f64,
    pub max_hz: f64,
    /// `∫ S df` [unit²] — the variance.
    pub m0: f64,
    pub m1: f64,
    pub m2: f64,
    pub m4: f64,
    /// `√m0`: the rms over the band.
    pub rms: f64,
    /// `4√m0` (meaningful for wave elevation) [m].
    pub hs_m: f64,
    /// Zero-upcrossing period `√(m0/m2)` [s]; `None` where m2 = 0.
    pub tz_s: Option<f64>,
    /// Mean period `m0/m1` [s]; `None` where m1 = 0.
    pub tm01_s: Option<f64>,
    /// Period of the largest sample `1/f_peak` [s]; `None` for a spectrum that is 0.
    pub tp_s: Option<f64>,
}

/// Moments of samples `(f, S)` (ascending f) by the trapezoid rule in f, clipped to the band
/// with linear interpolation at its edges.
pub fn moments(f_hz: &[f64], psd: &[f64], min_hz: f64, max_hz: f64) -> Moments {
    let mut m = [0.0; 5];
    let (mut peak, mut f_peak) = (0.0, None);
    for_each_segment(f_hz, psd, min_hz, max_hz, |f0, s0, f1, s1| {
        let h = f1 - f0;
        for (n, mn) in m.iter_mut().enumerate() {
            *mn += 0.5 * h * (f0.powi(n as i32) * s0 + f1.powi(n as i32) * s1);
        }
    });
    for (f, s) in f_hz.iter().zip(psd) {
        if *f >= min_hz && *f <= max_hz && *s > peak && *f > 0.0 {
            peak = *s;
            f_peak = Some(*f);
        }
    }
    let positive = |x: f64| (x > 0.0).then_some(x);
    Moments {
        min_hz,
        max_hz,
        m0: m[0],
        m1: m[1],
        m2: m[2],
        m4: m[4],
        rms: m[0].sqrt(),
        hs_m: 4.0 * m[0].sqrt(),
        tz_s: positive(m[2]).map(|m2| (m[0] / m2).sqrt()),
        tm01_s: positive(m[1]).map(|m1| m[0] / m1),
        tp_s: f_peak.map(|f| 1.0 / f),
    }
}

/// rms over `[min_hz, max_hz]`: `√∫ S df` (trapezoid, band edges interpolated).
pub fn band_rms(f_hz: &[f64], psd: &[f64], min_hz: f64, max_hz: f64) -> f64 {
    band_integral(
        &f_hz[..f_hz.len().min(psd.len())],
        |i| psd[i],
        min_hz,
        max_hz,
    )
    .sqrt()
}

/// `∫ S df` over `[min_hz, max_hz]` of samples `s(i)` at `f_hz[i]` (trapezoid, band edges
/// interpolated): [`band_rms`] without the slice, so a caller can weight samples on the fly.
pub fn band_integral(f_hz: &[f64], s: impl Fn(usize) -> f64, min_hz: f64, max_hz: f64) -> f64 {
    let mut m0 = 0.0;
    let lerp = |f0: f64, s0: f64, f1: f64, s1: f64, x: f64| s0 + (s1 - s0) * (x - f0) / (f1 - f0);
    for i in 1..f_hz.len() {
        let (f0, f1) = (f_hz[i - 1], f_hz[i]);
        if f1 <= min_hz || f0 >= max_hz || f1 <= f0 {
            continue;
        }
        let (a, b) = (f0.max(min_hz), f1.min(max_hz));
        let (s0, s1) = (s(i - 1), s(i));
        m0 += 0.5 * (b - a) * (lerp(f0, s0, f1, s1, a) + lerp(f0, s0, f1, s1, b));
    }
    m0
}

/// Calls `seg(f0, s0, f1, s1)` for each trapezoid of the samples inside the band, the first
/// and last cut at the band edges by linear interpolation.
fn for_each_segment(
    f: &[f64],
    s: &[f64],
    lo: f64,
    hi: f64,
    mut seg: impl FnMut(f64, f64, f64, f64),
) {
    let lerp = |f0: f64, s0: f64, f1: f64, s1: f64, x: f64| s0 + (s1 - s0) * (x - f0) / (f1 - f0);
    for i in 1..f.len().min(s.len()) {
        let (f0, f1) = (f[i - 1], f[i]);
        if f1 <= lo || f0 >= hi || f1 <= f0 {
            continue;
        }
        let a = f0.max(lo);
        let b = f1.min(hi);
        seg(
            a,
            lerp(f0, s[i - 1], f1, s[i], a),
            b,
            lerp(f0, s[i - 1], f1, s[i], b),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat PSD S0 over 2–6 Hz has rms √(4 S0) over the whole band and √(1.5 S0) over
    /// 3.03–4.53 Hz, whatever the sampling (edges interpolated); m1 = S0 (6² − 2²)/2 exactly.
    #[test]
    fn flat_psd_by_hand() {
        let s0 = 2.5e-6;
        let f: Vec<f64> = (0..=40).map(|i| 2.0 + 0.1 * i as f64).collect();
        let s = vec![s0; f.len()];
        assert!((band_rms(&f, &s, 0.0, 100.0) - (4.0 * s0).sqrt()).abs() < 1e-15);
        assert!((band_rms(&f, &s, 3.03, 4.53) - (1.5 * s0).sqrt()).abs() < 1e-15);
        let m = moments(&f, &s, 0.0, 100.0);
        assert!((m.m1 - s0 * (36.0 - 4.0) / 2.0).abs() < 1e-15);
        // The trapezoid rule over-integrates f² by exactly (b − a) h²/6 (h = 0.1 Hz).
        let m2 = s0 * ((216.0 - 8.0) / 3.0 + 4.0 * 0.01 / 6.0);
        assert!((m.m2 - m2).abs() < 1e-12 * m2);
        assert_eq!(band_rms(&f, &s, 7.0, 9.0), 0.0);
    }

    /// Hs from m0 and Tz from m2 of a sampled sea state agree with the closed-form m0.
    #[test]
    fn sea_state_moments() {
        let sea = crate::spectra::SeaState::pierson_moskowitz(2.0, 10.0).unwrap();
        let f: Vec<f64> = (1..=60_000).map(|i| i as f64 * 1e-4 * 0.5).collect();
        let s: Vec<f64> = f.iter().map(|&x| sea.s_hz(x)).collect();
        let m = moments(&f, &s, 0.0, 3.0);
        // The tail above 3 Hz holds 5/64 Hs² (fp/3)⁴ ≈ 1.2e-6 of m0.
        assert!((m.hs_m - 2.0).abs() < 1e-5, "{}", m.hs_m);
        assert!((m.tp_s.unwrap() - 10.0).abs() < 0.01);
        // PM: Tz = Tp · (Γ(0.75)… ) ≈ 0.710 Tp (DNV-RP-C205 Table 3-1 for γ = 1: Tz/Tp = 0.7104).
        assert!(
            (m.tz_s.unwrap() / 10.0 - 0.7104).abs() < 2e-3,
            "{:?}",
            m.tz_s
        );
    }
}
