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
//!   frequency and at its centre. The worst frequency is located, not sampled: [`BAND_SAMPLES`]
//!   log-spaced frequencies plus the natural frequencies inside the band, each local maximum
//!   refined by golden section (`numerics::peak`), so a resonance inside a band is read to
//!   1e-6, not to the sample spacing;
//! - broadband (PSD): `S_X,a(f) = |[T_p H e]_a|² S(f)`, rms by the trapezoid rule on a grid
//!   that resolves the cabin's own peaks (`broadband.rs`): the user's grid inside the input's
//!   range, the input's own samples, and points every tenth of a half-power width around
//!   each natural frequency; then every interval halved until the rms changes by ≤ 0.5 %
//!   ([`BroadbandGrid`] states the check);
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
use crate::criteria::Weighting;
use crate::dof::{point_transform, AXIS_NAMES};
use crate::frf::{CMat3x6, LinearSystem};
use crate::spectra::{Band, Direction, Quantity, RaoTable, SeaState};
use crate::{AnalysisError, Control};

mod broadband;
mod coverage;
mod tonal;

pub use broadband::{analysis_grid, BroadbandGrid, CONVERGENCE_TOLERANCE};
pub use coverage::{Assessment, ComfortCoverage, Coverage, InputCoverage};

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;
/// Frequencies sampled across a tonal band (log-spaced, edges included) before each local
/// maximum is refined: a 20–40 rpm band is sampled every 1.1 %, so neighbouring peaks of
/// modes ≥ 2 % apart fall into separate brackets.
pub const BAND_SAMPLES: usize = 64;
/// ISO 6954:2000 evaluation range [Hz].
pub const ISO6954_RANGE_HZ: (f64, f64) = (1.0, 80.0);
/// ISO 2631-1 evaluation range [Hz] (comfort; the weightings are defined 0.5–80 Hz).
pub const ISO2631_RANGE_HZ: (f64, f64) = (0.5, 80.0);

/// A broadband input, evaluated at any frequency of the analysis grid: its PSD of
/// displacement per unit of the scalar and its base motion `e(f)` at the CoG.
#[derive(Debug, Clone)]
pub enum BroadbandSource {
    /// A measured PSD converted to displacement at its samples [m²/Hz], interpolated
    /// log-log between positive samples (linear otherwise: `spectra::psd_between`), in a
    /// fixed direction `shape`.
    Psd {
        f_hz: Vec<f64>,
        psd_displacement: Vec<f64>,
        shape: [f64; 6],
    },
    /// A sea state's wave elevation through the vessel's RAOs, moved from the RAO reference
    /// point by `lever_m` to the cabin's CoG (coherently: `spectra::rao::move_to`).
    Waves {
        sea: SeaState,
        rao: Box<RaoTable>,
        heading_deg: f64,
        lever_m: [f64; 3],
    },
}

impl BroadbandSource {
    /// `(S(f), e(f))`, or `None` where the input is not defined (outside its samples or RAOs).
    pub fn at(&self, f_hz: f64) -> Option<(f64, [Complex<f64>; 6])> {
        match self {
            BroadbandSource::Psd {
                f_hz: fs,
                psd_displacement,
                shape,
            } => {
                let s = crate::spectra::psd_between(fs, psd_displacement, f_hz)?;
                Some((s, shape.map(|x| Complex::new(x, 0.0))))
            }
            BroadbandSource::Waves {
                sea,
                rao,
                heading_deg,
                lever_m,
            } => {
                let q = rao.at(f_hz, *heading_deg)?;
                let e = crate::spectra::rao::move_to(&q, &Vector3::from(*lever_m));
                Some((sea.s_hz(f_hz), e))
            }
        }
    }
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
    /// A PSD of displacement (m²/Hz per unit of the scalar, e.g. wave elevation).
    Broadband {
        label: String,
        /// Where the input is defined [Hz]: its samples' or its RAO table's range.
        range_hz: [f64; 2],
        /// The user's grid inside `range_hz` and the input's own sample frequencies: the
        /// analysis grid refines it around the natural frequencies.
        base_hz: Vec<f64>,
        source: BroadbandSource,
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
    /// `assessed` only where the inputs with a known level cover the whole evaluation range;
    /// `partially_assessed` where they cover part of it (`ResponseResult::comfort_coverage`
    /// says which part); `not_assessed` where none reaches it (`value` is then 0 and means
    /// "not assessed", not "no vibration").
    pub assessment: Assessment,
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

/// `T_p q`: the translation at a point of a CoG motion `q`.
fn apply(tp: &CMat3x6, q: &[Complex<f64>; 6]) -> [Complex<f64>; 3] {
    std::array::from_fn(|a| (0..6).map(|j| tp[(a, j)] * q[j]).sum())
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
    /// Whether an input with a known level reached the evaluation range.
    reached_6954: bool,
    reached_2631: bool,
}

/// What one point and axis collect over the inputs.
#[derive(Default, Clone)]
struct PerAxis {
    bands: Vec<BandResponse>,
    broadband: Vec<BroadbandResponse>,
    comfort: ComfortSum,
}

/// The shared state of one response: the system, the points' transforms, the modes.
struct Context<'a> {
    sys: &'a LinearSystem,
    tp: &'a [CMat3x6],
    /// Undamped natural frequency [Hz] and damping ratio of each mode.
    modes: &'a [(f64, Option<f64>)],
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
    /// The grid of each broadband input and its convergence check, in input order.
    pub broadband_grids: Vec<BroadbandGrid>,
    /// Which part of each comfort standard's range the inputs with a level cover.
    pub comfort_coverage: ComfortCoverage,
}

/// The response of `cabin` to `inputs` at its named points (or its CoG).
pub fn respond(
    cabin: &Cabin,
    inputs: &[DeckInput],
    ctl: &dyn Control,
) -> Result<Responses, AnalysisError> {
    let mut singular = Vec::new();
    let sys = LinearSystem::new(cabin)?;
    let modes: Vec<(f64, Option<f64>)> = crate::modal::analyse(cabin)?
        .modes
        .iter()
        .map(|m| (m.frequency_hz, m.damping_ratio))
        .collect();
    let points = report_points(cabin);
    let tp: Vec<CMat3x6> = points.iter().map(|p| p.2).collect();
    let cx = Context {
        sys: &sys,
        tp: &tp,
        modes: &modes,
    };
    let mut acc: Vec<[PerAxis; 3]> = vec![Default::default(); points.len()];
    let mut grids = Vec::new();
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
            } => tonal::add(
                &cx,
                tonal::Tone {
                    label,
                    band,
                    direction: *direction,
                    level: *level,
                    shape,
                },
                &mut acc,
                &mut singular,
            ),
            DeckInput::Broadband {
                label,
                range_hz,
                base_hz,
                source,
            } => grids.push(broadband::add(
                &cx,
                label,
                *range_hz,
                base_hz,
                source,
                &mut acc,
                &mut singular,
            )),
        }
        ctl.progress((k + 1) as f64 / n_inputs);
    }
    let coverage = coverage::of(inputs);
    let points = finish(points, acc, &coverage);
    singular.sort_by(f64::total_cmp);
    singular.dedup();
    Ok(Responses {
        points,
        singular_frequencies_hz: singular,
        broadband_grids: grids,
        comfort_coverage: coverage,
    })
}

/// The per-point results from the accumulators: comfort values with their assessment.
fn finish(
    points: Vec<(String, [f64; 3], CMat3x6)>,
    mut acc: Vec<[PerAxis; 3]>,
    coverage: &ComfortCoverage,
) -> Vec<PointResponse> {
    let status = |reached: bool, c: &Coverage| {
        if reached {
            c.assessment
        } else {
            Assessment::NotAssessed
        }
    };
    points
        .into_iter()
        .enumerate()
        .map(|(p, (name, position_m, _))| {
            let axes: Vec<AxisResponse> = (0..3)
                .map(|a| {
                    let x = std::mem::take(&mut acc[p][a]);
                    let c = x.comfort;
                    AxisResponse {
                        axis: AXIS_NAMES[a].to_string(),
                        bands: x.bands,
                        broadband: x.broadband,
                        iso6954_velocity_mm_per_s: Weighted {
                            value: c.v6954_sq.sqrt(),
                            bands_without_level: c.missing_6954,
                            assessment: status(c.reached_6954, &coverage.iso6954),
                        },
                        iso2631_acceleration_m_per_s2: Weighted {
                            value: c.a2631_sq.sqrt(),
                            bands_without_level: c.missing_2631,
                            assessment: status(c.reached_2631, &coverage.iso2631),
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
        .collect()
}
