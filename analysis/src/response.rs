//! Response of the cabin to the vessel's excitation: each deck input moved to the cabin's
//! base by the rigid-body transform, through the transmissibility, to the named points,
//! with the comfort measures of ISO 6954:2000 and ISO 2631-1 (thesis §3.1.2 and §3.2, Figs.
//! 3-3 to 3-5: the cabin's velocity next to the deck's).
//!
//! Model. An input is a scalar excitation `s` (a tonal deck level, a measured PSD, or wave
//! elevation) with a complex 6-vector `e(f)`: the base motion at the cabin's CoG per unit
//! `s`. A deck motion `q_P` (translations and rotations at deck point P) reaches the CoG at
//! `r` as `q_B = [u_P + θ × (r − P); θ]` (rigid deck between P and the cabin). At a point p
//! of the cabin, axis a: `X_a(f) = [T_p H(f) e(f)]_a s(f)`, with `H` the transmissibility
//! (`crate::frf`, thesis eq. 26 in 6 DOF) and `T_p = [I₃, −skew(p − cog)]`.
//!
//! - tonal band `[f_lo, f_hi]` (a machine over its speed range): `|X_a|` at the band's worst
//!   frequency and at its centre, sampled on [`BAND_SAMPLES`] log-spaced frequencies;
//! - broadband (PSD): `S_X,a(f) = |[T_p H e]_a|² S(f)`, rms by the trapezoid rule;
//! - different inputs are taken as uncorrelated: their mean squares add. Tonal bands add at
//!   their worst frequencies (every machine at its worst speed at once: conservative).
//!
//! Comfort (per point and axis): ISO 6954:2000 overall weighted rms velocity over 1–80 Hz
//! with Wm as a velocity weighting ([`wm_velocity_gain`]); ISO 2631-1 weighted rms
//! acceleration over 0.5–80 Hz, Wk vertically and Wd horizontally (seated crew, comfort,
//! k = 1), and their vector sum. A band whose deck level is not known contributes its
//! transmissibility only, and every value says which bands it lacks.

use nalgebra::{Complex, Vector3};
use serde::{Deserialize, Serialize};

use crate::cabin::Cabin;
use crate::criteria::{wm_velocity_gain, Weighting};
use crate::dof::{point_transform, AXIS_NAMES};
use crate::frf::{CMat3x6, CMat6, LinearSystem};
use crate::spectra::{Band, Direction, Quantity};
use crate::{AnalysisError, Control};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Frequencies sampled across a tonal band (log-spaced, edges included): a 20–40 rpm band
/// is then sampled every 1.1 %, finer than the half-power width of a 1 %-damped peak (2 %).
pub const BAND_SAMPLES: usize = 64;
/// ISO 6954:2000 evaluation range [Hz].
pub const ISO6954_RANGE_HZ: (f64, f64) = (1.0, 80.0);
/// ISO 2631-1 evaluation range [Hz] (comfort; the weightings are defined 0.5–80 Hz).
pub const ISO2631_RANGE_HZ: (f64, f64) = (0.5, 80.0);

/// Base motion at the CoG per unit input, real (a fixed direction) or per frequency (RAOs).
#[derive(Debug, Clone)]
pub enum Shape {
    Fixed([f64; 6]),
    /// `e(f)` on the input's frequency grid; `None` where undefined (outside an RAO table).
    Sampled(Vec<Option<[Complex<f64>; 6]>>),
}

/// A deck level of a tonal band: a peak amplitude in SI of `quantity`, constant over the band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToneLevel {
    pub amplitude_si: f64,
    pub quantity: Quantity,
}

/// One deck input at the cabin's base.
#[derive(Debug, Clone)]
pub enum DeckInput {
    /// A tonal band of a rotating source (or a line of a measured line spectrum).
    Tonal {
        label: String,
        band: Band,
        /// Direction of the deck level; `None` with `level` `None`.
        direction: Option<Direction>,
        level: Option<ToneLevel>,
        /// Base motion per unit deck level (a unit vector moved to the CoG).
        shape: [f64; 6],
    },
    /// A PSD of displacement (m²/Hz per unit of the scalar, e.g. wave elevation) on `f_hz`.
    Broadband {
        label: String,
        f_hz: Vec<f64>,
        psd_displacement: Vec<f64>,
        shape: Shape,
    },
}

/// Base motion at the CoG `cog` per unit deck motion in `d` at deck point `p` (deck axes).
pub fn unit_shape(d: Direction, p: [f64; 3], cog: [f64; 3]) -> [f64; 6] {
    let mut q = [Complex::new(0.0, 0.0); 6];
    q[direction_index(d)] = Complex::new(1.0, 0.0);
    let r = Vector3::from(cog) - Vector3::from(p);
    crate::spectra::rao::move_to(&q, &r).map(|z| z.re)
}

/// DOF index of a direction: x, y, z, roll, pitch, yaw → 0…5.
pub fn direction_index(d: Direction) -> usize {
    match d {
        Direction::X => 0,
        Direction::Y => 1,
        Direction::Z => 2,
        Direction::Roll => 3,
        Direction::Pitch => 4,
        Direction::Yaw => 5,
    }
}

/// Peak amplitude of displacement, velocity and acceleration of one harmonic component.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Motion {
    pub frequency_hz: f64,
    pub displacement_mm: f64,
    pub velocity_mm_per_s: f64,
    pub acceleration_m_per_s2: f64,
    /// rms of the velocity (amplitude/√2), as handheld meters and ISO 6954 give it.
    pub velocity_rms_mm_per_s: f64,
}

impl Motion {
    /// From a peak amplitude `a` of `q` at `f`.
    fn of(a: f64, q: Quantity, f: f64) -> Motion {
        let w = TWO_PI * f;
        let x = match q {
            Quantity::Displacement => a,
            Quantity::Velocity => a / w,
            Quantity::Acceleration => a / (w * w),
        };
        Motion {
            frequency_hz: f,
            displacement_mm: 1e3 * x,
            velocity_mm_per_s: 1e3 * x * w,
            acceleration_m_per_s2: x * w * w,
            velocity_rms_mm_per_s: 1e3 * x * w / std::f64::consts::SQRT_2,
        }
    }
}

/// A tonal band at one point and axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct BandResponse {
    pub input: String,
    pub band: Band,
    /// |[T_p H e]_a|: response amplitude in this axis per unit deck level (the amplification
    /// where the deck level is in this axis), largest over the band, and where.
    pub transmissibility_max: f64,
    pub transmissibility_max_at_hz: f64,
    /// The same at the band's centre `(f_lo + f_hi)/2`.
    pub transmissibility_centre: f64,
    /// The deck level in this axis (null when the level is in another axis or unknown).
    pub deck: Option<Motion>,
    /// The response at the worst frequency and at the centre (null without a deck level).
    pub response_max: Option<Motion>,
    pub response_centre: Option<Motion>,
}

/// A broadband input at one point and axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct BroadbandResponse {
    pub input: String,
    /// rms over the input's frequency range.
    pub displacement_rms_mm: f64,
    pub velocity_rms_mm_per_s: f64,
    pub acceleration_rms_m_per_s2: f64,
    /// The same of the deck motion under the cabin in this axis (the base moved to the point).
    pub deck_velocity_rms_mm_per_s: f64,
}

/// A weighted comfort value and what it covers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct Weighted {
    pub value: f64,
    /// Tonal bands in the evaluation range whose deck level is unknown (not in `value`).
    pub bands_without_level: usize,
    /// Whether any input with a known level reached the value (false: `value` is 0 and means
    /// "not assessed", not "no vibration").
    pub assessed: bool,
}

/// One axis of one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct AxisResponse {
    /// `x`, `y` or `z`.
    pub axis: String,
    pub bands: Vec<BandResponse>,
    pub broadband: Vec<BroadbandResponse>,
    /// ISO 6954:2000 overall frequency-weighted rms velocity, 1–80 Hz (Wm) [mm/s].
    pub iso6954_velocity_mm_per_s: Weighted,
    /// ISO 2631-1 weighted rms acceleration, 0.5–80 Hz (Wk for z, Wd for x and y) [m/s²].
    pub iso2631_acceleration_m_per_s2: Weighted,
}

/// One named point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PointResponse {
    pub name: String,
    pub position_m: [f64; 3],
    /// x, y, z.
    pub axes: Vec<AxisResponse>,
    /// ISO 2631-1 vector sum `√(a_wx² + a_wy² + a_wz²)` (comfort, seated, k = 1) [m/s²].
    pub iso2631_vector_sum_m_per_s2: f64,
    /// The largest ISO 6954 value over the three axes [mm/s].
    pub iso6954_max_mm_per_s: f64,
}

/// H at one frequency, or why there is none.
fn h_at(sys: &LinearSystem, f: f64) -> Option<CMat6> {
    sys.evaluate(f).map(|r| r.transmissibility)
}

fn log_samples(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi <= lo || lo <= 0.0 {
        return vec![lo.max(hi)];
    }
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// `T_p H` for every point at one frequency.
fn point_h(tp: &[CMat3x6], h: &CMat6) -> Vec<CMat3x6> {
    tp.iter().map(|t| t * h).collect()
}

fn apply(th: &CMat3x6, e: &[Complex<f64>; 6]) -> [Complex<f64>; 3] {
    std::array::from_fn(|a| (0..6).map(|j| th[(a, j)] * e[j]).sum())
}

/// The points the response is reported at: the cabin's named points, or its CoG.
pub fn report_points(cabin: &Cabin) -> Vec<(String, [f64; 3], CMat3x6)> {
    let c = |t: &crate::dof::Mat3x6| t.map(|x| Complex::new(x, 0.0));
    if cabin.points().is_empty() {
        let cog = cabin.cog_m();
        vec![(
            "cog".into(),
            [cog.x, cog.y, cog.z],
            c(&point_transform(&Vector3::zeros())),
        )]
    } else {
        cabin
            .points()
            .iter()
            .map(|p| {
                (
                    p.name.clone(),
                    [p.position_m.x, p.position_m.y, p.position_m.z],
                    c(&p.transform),
                )
            })
            .collect()
    }
}

/// Accumulates the two comfort sums of one axis.
#[derive(Default, Clone, Copy)]
struct ComfortSum {
    v6954_sq: f64,
    a2631_sq: f64,
    missing_6954: usize,
    missing_2631: usize,
    assessed_6954: bool,
    assessed_2631: bool,
}

fn in_range(b: &Band, r: (f64, f64)) -> bool {
    b.max_hz >= r.0 && b.min_hz <= r.1
}

fn weighting_for(axis: usize) -> Weighting {
    if axis == 2 {
        Weighting::Wk
    } else {
        Weighting::Wd
    }
}

/// The response at every point, and the frequencies where the dynamic stiffness was
/// singular (an undamped resonance hit exactly): those are left out, and the report says so.
#[derive(Debug, Clone, PartialEq)]
pub struct Responses {
    pub points: Vec<PointResponse>,
    pub singular_frequencies_hz: Vec<f64>,
}

/// The response of `cabin` to `inputs` at its named points (or its CoG).
///
/// Long on purpose: one pass over the inputs that fills the per-point band, broadband and
/// comfort accumulators together, so each frequency's `evaluate` is done once and shared by
/// all three (split, it would be repeated or its 6×6 results carried between functions).
pub fn respond(
    cabin: &Cabin,
    inputs: &[DeckInput],
    ctl: &dyn Control,
) -> Result<Responses, AnalysisError> {
    let mut singular = Vec::new();
    let sys = LinearSystem::new(cabin)?;
    let points = report_points(cabin);
    let tp: Vec<CMat3x6> = points.iter().map(|p| p.2).collect();
    let np = points.len();
    // [point][axis] → (bands, broadband, comfort sums)
    let mut bands: Vec<[Vec<BandResponse>; 3]> = vec![Default::default(); np];
    let mut broad: Vec<[Vec<BroadbandResponse>; 3]> = vec![Default::default(); np];
    let mut comfort = vec![[ComfortSum::default(); 3]; np];
    let n_inputs = inputs.len().max(1) as f64;
    for (k, input) in inputs.iter().enumerate() {
        if ctl.is_cancelled() {
            return Err(AnalysisError::Cancelled);
        }
        match input {
            DeckInput::Tonal {
                label,
                band,
                direction,
                level,
                shape,
            } => {
                let e = shape.map(|x| Complex::new(x, 0.0));
                let centre = 0.5 * (band.min_hz + band.max_hz);
                let mut freqs = log_samples(band.min_hz, band.max_hz, BAND_SAMPLES);
                freqs.push(centre);
                // [point][axis] → (max |X|, at, centre |X|, max 6954 weighted, max 2631 weighted)
                let mut best = vec![[(0.0f64, band.min_hz, 0.0f64, 0.0f64, 0.0f64); 3]; np];
                for (i, &f) in freqs.iter().enumerate() {
                    let Some(h) = h_at(&sys, f) else {
                        singular.push(f);
                        continue;
                    };
                    let is_centre = i == freqs.len() - 1;
                    for (p, th) in point_h(&tp, &h).iter().enumerate() {
                        let x = apply(th, &e);
                        for a in 0..3 {
                            let t = x[a].norm();
                            let b = &mut best[p][a];
                            if is_centre {
                                b.2 = t;
                                continue;
                            }
                            if t > b.0 {
                                b.0 = t;
                                b.1 = f;
                            }
                            if let Some(l) = level {
                                let m = Motion::of(t * l.amplitude_si, l.quantity, f);
                                if (ISO6954_RANGE_HZ.0..=ISO6954_RANGE_HZ.1).contains(&f) {
                                    b.3 = b.3.max(wm_velocity_gain(f) * m.velocity_rms_mm_per_s);
                                }
                                if (ISO2631_RANGE_HZ.0..=ISO2631_RANGE_HZ.1).contains(&f) {
                                    let a_rms = m.acceleration_m_per_s2 / std::f64::consts::SQRT_2;
                                    b.4 = b.4.max(weighting_for(a).gain(f) * a_rms);
                                }
                            }
                        }
                    }
                }
                for p in 0..np {
                    for a in 0..3 {
                        let (tmax, fmax, tc, w6954, w2631) = best[p][a];
                        let deck = match (level, direction) {
                            (Some(l), Some(d)) if direction_index(*d) == a => {
                                Some(Motion::of(l.amplitude_si, l.quantity, fmax))
                            }
                            _ => None,
                        };
                        let c = &mut comfort[p][a];
                        if level.is_some() {
                            c.v6954_sq += w6954 * w6954;
                            c.a2631_sq += w2631 * w2631;
                            c.assessed_6954 |= in_range(band, ISO6954_RANGE_HZ);
                            c.assessed_2631 |= in_range(band, ISO2631_RANGE_HZ);
                        } else {
                            c.missing_6954 += usize::from(in_range(band, ISO6954_RANGE_HZ));
                            c.missing_2631 += usize::from(in_range(band, ISO2631_RANGE_HZ));
                        }
                        bands[p][a].push(BandResponse {
                            input: label.clone(),
                            band: band.clone(),
                            transmissibility_max: tmax,
                            transmissibility_max_at_hz: fmax,
                            transmissibility_centre: tc,
                            deck,
                            response_max: level
                                .map(|l| Motion::of(tmax * l.amplitude_si, l.quantity, fmax)),
                            response_centre: level
                                .map(|l| Motion::of(tc * l.amplitude_si, l.quantity, centre)),
                        });
                    }
                }
            }
            DeckInput::Broadband {
                label,
                f_hz,
                psd_displacement,
                shape,
            } => {
                // Per point and axis: PSD of displacement of the cabin and of the deck under it.
                let n = f_hz.len();
                let mut cab: Vec<Vec<[f64; 3]>> = vec![vec![[0.0; 3]; n]; np];
                let mut dk: Vec<Vec<[f64; 3]>> = vec![vec![[0.0; 3]; n]; np];
                for (i, &f) in f_hz.iter().enumerate() {
                    let e = match shape {
                        Shape::Fixed(s) => Some(s.map(|x| Complex::new(x, 0.0))),
                        Shape::Sampled(v) => v[i],
                    };
                    let (Some(e), true) = (e, f > 0.0) else {
                        continue;
                    };
                    let Some(h) = h_at(&sys, f) else {
                        singular.push(f);
                        continue;
                    };
                    let s = psd_displacement[i];
                    for p in 0..np {
                        let x = apply(&(tp[p] * h), &e);
                        let u = apply(&tp[p], &e);
                        for a in 0..3 {
                            cab[p][i][a] = x[a].norm_sqr() * s;
                            dk[p][i][a] = u[a].norm_sqr() * s;
                        }
                    }
                }
                for p in 0..np {
                    for a in 0..3 {
                        let sx: Vec<f64> = cab[p].iter().map(|v| v[a]).collect();
                        let sd: Vec<f64> = dk[p].iter().map(|v| v[a]).collect();
                        let order = |k: i32| -> Vec<f64> {
                            f_hz.iter()
                                .zip(&sx)
                                .map(|(f, s)| s * (TWO_PI * f).powi(2 * k))
                                .collect()
                        };
                        let (sv, sa) = (order(1), order(2));
                        let (lo, hi) = (f_hz[0], f_hz[n - 1]);
                        let rms = |s: &[f64]| crate::spectra::moments::band_rms(f_hz, s, lo, hi);
                        let sdv: Vec<f64> = f_hz
                            .iter()
                            .zip(&sd)
                            .map(|(f, s)| s * (TWO_PI * f).powi(2))
                            .collect();
                        let c = &mut comfort[p][a];
                        let wv: Vec<f64> = f_hz
                            .iter()
                            .zip(&sv)
                            .map(|(f, s)| wm_velocity_gain(*f).powi(2) * s)
                            .collect();
                        let wa: Vec<f64> = f_hz
                            .iter()
                            .zip(&sa)
                            .map(|(f, s)| weighting_for(a).gain(*f).powi(2) * s)
                            .collect();
                        let (r6, r2) = (ISO6954_RANGE_HZ, ISO2631_RANGE_HZ);
                        if hi >= r6.0 && lo <= r6.1 {
                            let v = crate::spectra::moments::band_rms(f_hz, &wv, r6.0, r6.1);
                            c.v6954_sq += (1e3 * v).powi(2);
                            c.assessed_6954 = true;
                        }
                        if hi >= r2.0 && lo <= r2.1 {
                            let v = crate::spectra::moments::band_rms(f_hz, &wa, r2.0, r2.1);
                            c.a2631_sq += v * v;
                            c.assessed_2631 = true;
                        }
                        broad[p][a].push(BroadbandResponse {
                            input: label.clone(),
                            displacement_rms_mm: 1e3 * rms(&sx),
                            velocity_rms_mm_per_s: 1e3 * rms(&sv),
                            acceleration_rms_m_per_s2: rms(&sa),
                            deck_velocity_rms_mm_per_s: 1e3 * rms(&sdv),
                        });
                    }
                }
            }
        }
        ctl.progress((k + 1) as f64 / n_inputs);
    }
    let points = points
        .into_iter()
        .enumerate()
        .map(|(p, (name, position_m, _))| {
            let axes: Vec<AxisResponse> = (0..3)
                .map(|a| {
                    let c = comfort[p][a];
                    AxisResponse {
                        axis: AXIS_NAMES[a].to_string(),
                        bands: std::mem::take(&mut bands[p][a]),
                        broadband: std::mem::take(&mut broad[p][a]),
                        iso6954_velocity_mm_per_s: Weighted {
                            value: c.v6954_sq.sqrt(),
                            bands_without_level: c.missing_6954,
                            assessed: c.assessed_6954,
                        },
                        iso2631_acceleration_m_per_s2: Weighted {
                            value: c.a2631_sq.sqrt(),
                            bands_without_level: c.missing_2631,
                            assessed: c.assessed_2631,
                        },
                    }
                })
                .collect();
            let vsum = axes
                .iter()
                .map(|a| a.iso2631_acceleration_m_per_s2.value.powi(2))
                .sum::<f64>()
                .sqrt();
            let vmax = axes
                .iter()
                .map(|a| a.iso6954_velocity_mm_per_s.value)
                .fold(0.0, f64::max);
            PointResponse {
                name,
                position_m,
                axes,
                iso2631_vector_sum_m_per_s2: vsum,
                iso6954_max_mm_per_s: vmax,
            }
        })
        .collect();
    singular.sort_by(f64::total_cmp);
    singular.dedup();
    Ok(Responses {
        points,
        singular_frequencies_hz: singular,
    })
}
