//! NSM sizing (thesis §4.1.3; docs/design.md) and the evaluation of a mechanism over its
//! stroke: F(z), k(z), linear range, stiffening, free-length travel, payload sensitivity.

use serde::{Deserialize, Serialize};

use super::{ConstantPreloadNsm, Mechanism, SpringPreloadedNsm};
use crate::cabin::NsmParams;
use crate::restoring::Restoring;
use crate::STANDARD_GRAVITY_M_PER_S2;

const TWO_PI: f64 = 2.0 * std::f64::consts::PI;

/// Band of the linear range: k(z) within ±10 % of k(0) (docs/design.md, NSM sizing).
pub const LINEAR_RANGE_TOLERANCE: f64 = 0.10;
/// Payload factors of the sensitivity study: ±10 % of the mass moves a 1 Hz NSM's
/// equilibrium tens of mm into the nonlinear range (docs/design.md, Negative stiffness
/// mechanism).
pub const PAYLOAD_FACTORS: [f64; 2] = [0.9, 1.1];
/// Default limit of |z|/L over the stroke when the bar length is derived (30°: sin 30° = 0.5;
/// the thesis gives no number, it asks for "the minimum required for the stroke" while
/// limiting the non-linearity — an engineer's choice, echoed in the result).
pub const DEFAULT_MAX_DEFLECTION_RATIO: f64 = 0.5;
/// Stroke/L above which the report warns that the travel approaches the singularity at
/// |z| = L (the same 0.95 L the nonlinear analysis uses as its default stroke limit).
pub const SINGULAR_STROKE_RATIO: f64 = 0.95;
/// Samples of the F(z), k(z) curves over ±stroke (odd: z = 0 is a sample).
pub const CURVE_SAMPLES: usize = 101;
/// Resolution of the scans for the linear range, stiffness doubling and equilibria: steps
/// uniform in the bar angle θ = asin(z/L) up to (not including) 90°, then bisection.
const SCAN_STEPS: usize = 4096;

/// Preload variant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Variant {
    /// Preload from a secondary spring k2 per bar, compressed by Ls (thesis §4.1.2; default).
    #[default]
    SpringPreloaded,
    /// Constant preload force P (thesis §4.1.1).
    ConstantPreload,
}

/// How the main spring is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MainSpring {
    /// k1 given [N/m].
    Stiffness(f64),
    /// k1 = m g / δ from the allowable static deflection δ [m] (thesis §2.1.3, eq. 43).
    AllowableStaticDeflection(f64),
}

/// How the bar length is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BarLength {
    /// L given [m].
    Given(f64),
    /// The shortest L keeping |z|/L ≤ ratio over the stroke: `L = stroke / ratio`
    /// (thesis §4.1.4: "the bar length should be the minimum required for the stroke").
    MaxDeflectionRatio(f64),
}

/// A sizing request for one isolator (already validated by the `nsm_sizing` kind's parser).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizingRequest {
    pub mass_kg: f64,
    pub target_frequency_hz: f64,
    pub main_spring: MainSpring,
    pub bar_length: BarLength,
    pub variant: Variant,
    /// k2 [N/m]; required for the spring-preloaded variant.
    pub secondary_stiffness_n_per_m: Option<f64>,
    /// Available travel ± from the loaded position [m].
    pub stroke_m: f64,
}

/// Sizing rule that cannot be met (`nsm_sizing` turns it into an `InputError` at `field`).
#[derive(Debug, Clone, PartialEq)]
pub struct SizingError {
    pub field: &'static str,
    pub detail: String,
}

/// Designs the mechanism (thesis §4.1.3): `k_req = (2π f_is)² m` (eq. 73),
/// `k_NSM = k_req − k1` (eq. 74), `P = (k1 − k_req) L / 2` (eq. 75), `Ls = P / k2` (eq. 76).
pub fn design(req: &SizingRequest) -> Result<Mechanism, SizingError> {
    let k_req = (TWO_PI * req.target_frequency_hz).powi(2) * req.mass_kg;
    let (k1, k1_field) = match req.main_spring {
        MainSpring::Stiffness(k) => (k, "main_stiffness_n_per_m"),
        MainSpring::AllowableStaticDeflection(d) => (
            req.mass_kg * STANDARD_GRAVITY_M_PER_S2 / d,
            "allowable_static_deflection_m",
        ),
    };
    if k1 <= k_req {
        let f1 = (k1 / req.mass_kg).sqrt() / TWO_PI;
        return Err(SizingError {
            field: "target_frequency_hz",
            detail: format!(
                "the target {:.4} Hz needs k_req = {k_req:.6e} N/m, but the main spring alone (k1 = {k1:.6e} N/m from {k1_field}) already gives {f1:.4} Hz: an NSM only lowers the stiffness, so the target must be below {f1:.4} Hz (or the main spring softer)",
                req.target_frequency_hz
            ),
        });
    }
    let l = match req.bar_length {
        BarLength::Given(l) => l,
        BarLength::MaxDeflectionRatio(r) => req.stroke_m / r,
    };
    let p = (k1 - k_req) * l / 2.0;
    Ok(match req.variant {
        Variant::SpringPreloaded => {
            let k2 = req.secondary_stiffness_n_per_m.ok_or_else(|| SizingError {
                field: "secondary_stiffness_n_per_m",
                detail: "required for the spring-preloaded variant: the preload spring rate k2 of each bar".into(),
            })?;
            Mechanism::SpringPreloaded(SpringPreloadedNsm {
                main_stiffness_n_per_m: k1,
                secondary_stiffness_n_per_m: k2,
                bar_length_m: l,
                preload_compression_m: p / k2,
            })
        }
        Variant::ConstantPreload => Mechanism::ConstantPreload(ConstantPreloadNsm {
            main_stiffness_n_per_m: k1,
            preload_n: p,
            bar_length_m: l,
        }),
    })
}

/// One sample of the force and stiffness curves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct CurveSample {
    /// Deflection z from the loaded position, positive up [m].
    pub deflection_m: f64,
    /// Total restoring force k1 z + F_NSM [N] (thesis eq. 69).
    pub force_n: f64,
    /// The mechanism's part F_NSM [N].
    pub nsm_force_n: f64,
    /// Total tangent stiffness dF/dz [N/m] (thesis eq. 71).
    pub stiffness_n_per_m: f64,
}

/// What bounds the linear range.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum LinearRangeLimit {
    /// k(z) leaves the ±10 % band at `linear_range_m`.
    Stiffness,
    /// k(z) stays within the band up to the singularity at |z| = L (e.g. Ls = L).
    BarLength,
}

/// The isolator at a changed payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct PayloadCase {
    /// Payload relative to the design payload (0.9, 1.1).
    pub payload_factor: f64,
    pub mass_kg: f64,
    /// Extra weight carried, positive = heavier [N].
    pub load_change_n: f64,
    /// New static equilibrium relative to the design position, positive up [m]; `null` when
    /// there is none inside |z| < L (the mechanism snaps through).
    pub equilibrium_shift_m: Option<f64>,
    /// Tangent stiffness at the new equilibrium [N/m].
    pub stiffness_n_per_m: Option<f64>,
    /// Linearised natural frequency about the new equilibrium [Hz].
    pub isolation_frequency_hz: Option<f64>,
    /// Whether the new equilibrium lies inside the linear range.
    pub within_linear_range: bool,
    /// Whether the new equilibrium lies inside the stroke.
    pub within_stroke: bool,
}

/// Results of one NSM sizing (or evaluation) — the `nsm_sizing` kind's numbers for one isolator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct NsmSizing {
    pub variant: Variant,
    /// Mass carried by this isolator [kg].
    pub mass_kg: f64,
    /// Target isolation frequency [Hz]; `null` when an existing mechanism was evaluated.
    pub target_frequency_hz: Option<f64>,
    /// `k_req = (2π f_is)² m` (eq. 73) [N/m]; when evaluating, the mechanism's k(0).
    pub required_stiffness_n_per_m: f64,
    /// Main spring k1 [N/m].
    pub main_stiffness_n_per_m: f64,
    /// Natural frequency on the main spring alone, without preload [Hz].
    pub main_spring_frequency_hz: f64,
    /// `k_NSM = k(0) − k1 = −2P/L` (eq. 74–75) [N/m].
    pub nsm_stiffness_n_per_m: f64,
    /// Bar length L [m].
    pub bar_length_m: f64,
    /// Secondary spring k2 [N/m] (spring-preloaded variant).
    pub secondary_stiffness_n_per_m: Option<f64>,
    /// Preload P at z = 0 [N] (eq. 75–76).
    pub preload_n: f64,
    /// Preload compression Ls = P/k2 [m] (spring-preloaded variant).
    pub preload_compression_m: Option<f64>,
    /// Total stiffness at the loaded position, k(0) = k1 − 2P/L (eq. 72) [N/m].
    pub stiffness_at_zero_n_per_m: f64,
    /// Linearised isolation frequency from k(0) [Hz]; `null` when k(0) ≤ 0 (unstable).
    pub isolation_frequency_hz: Option<f64>,
    /// Static deflection of the main spring under the payload, δ = m g / k1 (eq. 43) [m]: the
    /// mechanism is set to zero force at the loaded position, so k1 carries the weight.
    pub static_deflection_m: f64,
    /// Static deflection a *linear* spring of the same frequency would need, g/ω² [m]
    /// (248 mm at 1 Hz) — what the NSM saves.
    pub linear_spring_static_deflection_m: Option<f64>,
    /// Travel ± from the loaded position that the design must allow [m].
    pub stroke_m: f64,
    /// stroke / L.
    pub stroke_to_bar_ratio: f64,
    /// `k3` of `F ≈ k(0) z + k3 z³` [N/m³]: > 0 hardening, < 0 softening.
    pub cubic_stiffness_n_per_m3: f64,
    /// Half-width of the range where k(z) stays within ±10 % of k(0) [m].
    pub linear_range_m: f64,
    pub linear_range_limited_by: LinearRangeLimit,
    /// |z| at which the total stiffness has doubled, k(z) = 2 k(0) [m]; `null` if it never
    /// does inside |z| < L (softening) or k(0) ≤ 0.
    pub doubled_stiffness_deflection_m: Option<f64>,
    /// When k(0) ≤ 0: |z| at which k(z) becomes positive again [m].
    pub positive_stiffness_deflection_m: Option<f64>,
    /// |z| at which a preload spring reaches its free length and the NSM force reverses [m]
    /// (spring-preloaded variant; `null` when Ls ≥ L).
    pub free_length_deflection_m: Option<f64>,
    /// How the model treats the preload: the spring-preloaded variant's spring beyond its
    /// free length, or the constant-preload variant's force (no spring).
    pub preload_spring_model: String,
    /// Smallest k2 for which the NSM force reverses within the stroke (thesis §4.1.4) [N/m].
    pub min_secondary_stiffness_for_reversal_n_per_m: Option<f64>,
    /// Equilibrium and frequency at ±10 % payload.
    pub payload_sensitivity: Vec<PayloadCase>,
    /// The mount element to paste into a cabin spec (`"nsm": {...}`), spring-preloaded variant.
    pub nsm: Option<NsmParams>,
    /// F(z), k(z) over ±stroke (clipped to ±0.99 L when the stroke reaches the bar length).
    pub curve: Vec<CurveSample>,
}

/// First z in (0, L) at which `pred(z)` holds, to bisection accuracy (~1e-15 L); `None` if it
/// holds nowhere on the scan. Scans in the bar angle so steps shrink towards the singularity.
fn first_where(l: f64, mut pred: impl FnMut(f64) -> Option<bool>) -> Option<f64> {
    let theta_max = std::f64::consts::FRAC_PI_2;
    let mut prev = 0.0;
    for i in 1..SCAN_STEPS {
        let z = l * (theta_max * i as f64 / SCAN_STEPS as f64).sin();
        if pred(z)? {
            let (mut a, mut b) = (prev, z);
            for _ in 0..80 {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if pred(m).unwrap_or(true) {
                    b = m;
                } else {
                    a = m;
                }
            }
            return Some(b);
        }
        prev = z;
    }
    None
}

/// How the preload spring is modelled beyond its free length (stated in every report).
pub const PRELOAD_SPRING_MODEL: &str = "attached: beyond its free length a preload spring goes into tension and pulls on the bar, so eq. 69 holds unchanged on the whole domain |z| < L (a spring that merely rests against the bar would lift off there and the NSM force would stay zero)";

/// The constant-preload variant's model, stated instead of [`PRELOAD_SPRING_MODEL`]: it has
/// no preload spring.
pub const CONSTANT_PRELOAD_MODEL: &str = "constant preload: the bars are pressed by a force P that does not change with z (eq. 65–67), so the NSM force is P·tan θ on the whole domain |z| < L";

/// Evaluates a mechanism carrying `mass_kg` over ±`stroke_m` (thesis §4.1.3; docs/design.md).
/// `target_frequency_hz` is echoed; `None` means an existing mechanism is being checked.
/// Returns the numbers and the warnings (without any mount prefix).
pub fn evaluate(
    mech: &Mechanism,
    mass_kg: f64,
    stroke_m: f64,
    target_frequency_hz: Option<f64>,
) -> (NsmSizing, Vec<String>) {
    let mut warnings = Vec::new();
    let l = mech.bar_length_m();
    let k1 = mech.main_stiffness_n_per_m();
    let k0 = mech.stiffness_at_zero_n_per_m();
    let g = STANDARD_GRAVITY_M_PER_S2;

    let k_req = target_frequency_hz.map_or(k0, |f_is| (TWO_PI * f_is).powi(2) * mass_kg);
    let iso = omega(k0, mass_kg).map(|w| w / TWO_PI);
    if k0 <= 0.0 {
        warnings.push(format!(
            "k(0) = k1 − 2P/L = {k0:.6e} N/m ≤ 0: the loaded position is unstable and the mechanism snaps through to one side — reduce the preload or lengthen the bars"
        ));
    }

    let ranges = stiffness_ranges(mech, l, k0);
    let ratio = stroke_m / l;
    warnings.extend(stroke_warning(stroke_m, l, ratio));
    let spring = match mech {
        Mechanism::SpringPreloaded(n) => preload_spring(n, l, stroke_m, &mut warnings),
        Mechanism::ConstantPreload(_) => PreloadSpring::default(),
    };
    let cubic = cubic_stiffness(mech, l);
    if cubic < 0.0 && k0 > 0.0 {
        warnings.push(
            "the mechanism softens with deflection (k3 < 0): a large enough disturbance or payload change makes it snap through".into(),
        );
    }
    let payload = payload_sensitivity(
        mech,
        mass_kg,
        stroke_m,
        ranges.linear_range_m,
        &mut warnings,
    );
    let curve = curve_samples(mech, stroke_m, l);

    let sizing = NsmSizing {
        variant: match mech {
            Mechanism::SpringPreloaded(_) => Variant::SpringPreloaded,
            Mechanism::ConstantPreload(_) => Variant::ConstantPreload,
        },
        mass_kg,
        target_frequency_hz,
        required_stiffness_n_per_m: k_req,
        main_stiffness_n_per_m: k1,
        main_spring_frequency_hz: (k1 / mass_kg).sqrt() / TWO_PI,
        nsm_stiffness_n_per_m: k0 - k1,
        bar_length_m: l,
        secondary_stiffness_n_per_m: spring.k2,
        preload_n: mech.preload_n(),
        preload_compression_m: spring.ls,
        stiffness_at_zero_n_per_m: k0,
        isolation_frequency_hz: iso,
        static_deflection_m: mass_kg * g / k1,
        linear_spring_static_deflection_m: (k0 > 0.0).then(|| mass_kg * g / k0),
        stroke_m,
        stroke_to_bar_ratio: ratio,
        cubic_stiffness_n_per_m3: cubic,
        linear_range_m: ranges.linear_range_m,
        linear_range_limited_by: ranges.linear_range_limited_by,
        doubled_stiffness_deflection_m: ranges.doubled,
        positive_stiffness_deflection_m: ranges.positive_again,
        free_length_deflection_m: spring.free_length,
        preload_spring_model: match mech {
            Mechanism::SpringPreloaded(_) => PRELOAD_SPRING_MODEL,
            Mechanism::ConstantPreload(_) => CONSTANT_PRELOAD_MODEL,
        }
        .into(),
        min_secondary_stiffness_for_reversal_n_per_m: spring.min_k2,
        payload_sensitivity: payload,
        nsm: spring.nsm_params,
        curve,
    };
    (sizing, warnings)
}

/// Linearised angular frequency √(k/m) [rad/s]; `None` when k ≤ 0 (nothing to oscillate about).
fn omega(stiff: f64, m: f64) -> Option<f64> {
    (stiff > 0.0).then(|| (stiff / m).sqrt())
}

/// Deflections at which k(z) changes character, from [`stiffness_ranges`].
struct StiffnessRanges {
    linear_range_m: f64,
    linear_range_limited_by: LinearRangeLimit,
    doubled: Option<f64>,
    positive_again: Option<f64>,
}

/// Scans k(z) over (0, L) for the linear range, the doubling of k(0) (stable k(0)) and the
/// return to k > 0 (unstable k(0)).
fn stiffness_ranges(mech: &Mechanism, l: f64, k0: f64) -> StiffnessRanges {
    let k = |z: f64| mech.stiffness_n_per_m(z);
    // Linear range: |k(z) − k(0)| ≤ 10 % |k(0)|.
    let band = LINEAR_RANGE_TOLERANCE * k0.abs();
    let (linear_range_m, linear_range_limited_by) =
        match first_where(l, |z| k(z).map(|kz| (kz - k0).abs() > band)) {
            Some(z) => (z, LinearRangeLimit::Stiffness),
            None => (l, LinearRangeLimit::BarLength),
        };
    let doubled = (k0 > 0.0)
        .then(|| first_where(l, |z| k(z).map(|kz| kz >= 2.0 * k0)))
        .flatten();
    let positive_again = (k0 <= 0.0)
        .then(|| first_where(l, |z| k(z).map(|kz| kz > 0.0)))
        .flatten();
    StiffnessRanges {
        linear_range_m,
        linear_range_limited_by,
        doubled,
        positive_again,
    }
}

/// The warning when the stroke reaches, or comes close to, the singularity at |z| = L.
fn stroke_warning(stroke_m: f64, l: f64, ratio: f64) -> Option<String> {
    if ratio >= 1.0 {
        Some(format!(
            "the stroke ±{:.1} mm reaches the bar length L = {:.1} mm: the mechanism is singular at |z| = L and undefined beyond; the curves stop at ±0.99 L",
            stroke_m * 1e3,
            l * 1e3
        ))
    } else if ratio >= SINGULAR_STROKE_RATIO {
        Some(format!(
            "the stroke ±{:.1} mm is {:.0} % of the bar length L = {:.1} mm: |z| → L within the stroke, where the force law is singular — lengthen the bars",
            stroke_m * 1e3,
            ratio * 100.0,
            l * 1e3
        ))
    } else {
        None
    }
}

/// The preload spring's numbers; all `None` for the constant-preload variant, which has none.
#[derive(Default)]
struct PreloadSpring {
    free_length: Option<f64>,
    min_k2: Option<f64>,
    k2: Option<f64>,
    ls: Option<f64>,
    nsm_params: Option<NsmParams>,
}

/// Free-length travel and the k2 needed for the NSM force to reverse within the stroke
/// (thesis §4.1.4), warning when it does not.
fn preload_spring(
    n: &SpringPreloadedNsm,
    l: f64,
    stroke_m: f64,
    warnings: &mut Vec<String>,
) -> PreloadSpring {
    let fl = n.free_length_deflection_m();
    let zs = stroke_m.min(l);
    // ΔL at the stroke end; the spring reaches its free length within the stroke iff
    // Ls ≤ ΔL(stroke), i.e. k2 ≥ P / ΔL(stroke).
    let dl = l * (1.0 - ((1.0 - zs / l) * (1.0 + zs / l)).max(0.0).sqrt());
    let min_k2 = (dl > 0.0 && n.preload_n() > 0.0).then(|| n.preload_n() / dl);
    if n.preload_compression_m >= l {
        warnings.push(format!(
            "the secondary spring k2 = {:.6e} N/m cannot give the preload P = {:.6e} N within the mechanism: it needs a compression Ls = {:.1} mm ≥ the bar length L = {:.1} mm, so the preload never reverses and the mechanism softens with deflection — use k2 ≥ {:.6e} N/m",
            n.secondary_stiffness_n_per_m,
            n.preload_n(),
            n.preload_compression_m * 1e3,
            l * 1e3,
            n.preload_n() / l
        ));
    } else if fl.is_some_and(|z| z > stroke_m) {
        warnings.push(format!(
            "the preload springs reach their free length only at ±{:.1} mm, beyond the stroke ±{:.1} mm: the NSM force does not reverse within the stroke (thesis §4.1.4 asks it to){}",
            fl.unwrap_or(l) * 1e3,
            stroke_m * 1e3,
            min_k2.map(|k| format!("; that needs k2 ≥ {k:.6e} N/m")).unwrap_or_default()
        ));
    }
    PreloadSpring {
        free_length: fl,
        min_k2,
        k2: Some(n.secondary_stiffness_n_per_m),
        ls: Some(n.preload_compression_m),
        nsm_params: Some(NsmParams::from(n)),
    }
}

/// `k3` of `F ≈ k(0) z + k3 z³` [N/m³].
fn cubic_stiffness(mech: &Mechanism, l: f64) -> f64 {
    match mech {
        Mechanism::SpringPreloaded(n) => n.cubic_stiffness_n_per_m3(),
        // F = k1 z − 2P (u + u³/2 + …): k3 = −P/L³.
        Mechanism::ConstantPreload(c) => -c.preload_n / (l * l * l),
    }
}

/// The isolator at each of [`PAYLOAD_FACTORS`], warning where it snaps through or leaves the
/// stroke.
fn payload_sensitivity(
    mech: &Mechanism,
    mass_kg: f64,
    stroke_m: f64,
    linear_range_m: f64,
    warnings: &mut Vec<String>,
) -> Vec<PayloadCase> {
    let mut payload = Vec::new();
    for factor in PAYLOAD_FACTORS {
        let dw = (factor - 1.0) * mass_kg * STANDARD_GRAVITY_M_PER_S2;
        let (z_eq, snapped) = payload_equilibrium(mech, dw);
        let k_eq = z_eq.and_then(|z| mech.stiffness_n_per_m(z));
        let m = factor * mass_kg;
        if z_eq.is_none() {
            warnings.push(format!(
                "at {:.0} % payload there is no stable equilibrium inside |z| < L{}: the mechanism snaps through",
                factor * 100.0,
                if snapped { " (the force peaks below the load)" } else { "" }
            ));
        } else if z_eq.is_some_and(|z| z.abs() > stroke_m) {
            warnings.push(format!(
                "at {:.0} % payload the equilibrium moves {:.1} mm, beyond the stroke ±{:.1} mm: re-level the preload for the actual payload",
                factor * 100.0,
                z_eq.unwrap_or(0.0).abs() * 1e3,
                stroke_m * 1e3
            ));
        }
        payload.push(PayloadCase {
            payload_factor: factor,
            mass_kg: m,
            load_change_n: dw,
            equilibrium_shift_m: z_eq,
            stiffness_n_per_m: k_eq,
            isolation_frequency_hz: k_eq.and_then(|kk| omega(kk, m)).map(|w| w / TWO_PI),
            within_linear_range: z_eq.is_some_and(|z| z.abs() <= linear_range_m),
            within_stroke: z_eq.is_some_and(|z| z.abs() <= stroke_m),
        });
    }
    payload
}

/// The static equilibrium under the extra weight `dw` [N], and whether the search found the
/// force peaking below the load (snap-through; also when k(0) ≤ 0).
fn payload_equilibrium(mech: &Mechanism, dw: f64) -> (Option<f64>, bool) {
    let l = mech.bar_length_m();
    let k0 = mech.stiffness_at_zero_n_per_m();
    // The extra weight ΔW moves the equilibrium to F(z) = −ΔW. F is odd, so |z| solves
    // F(|z|) = |ΔW| along the stable (k > 0) rising branch from z = 0.
    let mut snapped = k0 <= 0.0;
    let t = if k0 > 0.0 {
        first_where(l, |z| {
            let (fz, kz) = (mech.force_n(z)?, mech.stiffness_n_per_m(z)?);
            if fz >= dw.abs() {
                Some(true)
            } else if kz <= 0.0 {
                snapped = true;
                None // F has its maximum below the load: no equilibrium
            } else {
                Some(false)
            }
        })
    } else {
        None
    };
    (t.map(|t| if dw > 0.0 { -t } else { t }), snapped)
}

/// F(z), k(z) at [`CURVE_SAMPLES`] points over ±stroke, stopping at ±0.99 L short of the
/// singularity; z = 0 is exact.
fn curve_samples(mech: &Mechanism, stroke_m: f64, l: f64) -> Vec<CurveSample> {
    let z_end = stroke_m.min(0.99 * l);
    (0..CURVE_SAMPLES)
        .filter_map(|i| {
            let z = if i == CURVE_SAMPLES / 2 {
                0.0
            } else {
                z_end * (2.0 * i as f64 / (CURVE_SAMPLES - 1) as f64 - 1.0)
            };
            Some(CurveSample {
                deflection_m: z,
                force_n: mech.force_n(z)?,
                nsm_force_n: mech.nsm_force_n(z)?,
                stiffness_n_per_m: mech.stiffness_n_per_m(z)?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req() -> SizingRequest {
        SizingRequest {
            mass_kg: 5.0,
            target_frequency_hz: 1.0,
            main_spring: MainSpring::Stiffness(450.0),
            bar_length: BarLength::Given(0.1),
            variant: Variant::SpringPreloaded,
            secondary_stiffness_n_per_m: Some(2000.0),
            stroke_m: 0.03,
        }
    }

    #[test]
    fn design_round_trips_to_the_required_stiffness() {
        let m = design(&req()).unwrap();
        let k_req = (TWO_PI * 1.0f64).powi(2) * 5.0;
        // Round-off only: k1 − 2 k2 (P/k2) / L loses a few ulps of k1 (1e-12 relative).
        assert!((m.stiffness_at_zero_n_per_m() - k_req).abs() <= 1e-12 * 450.0);
    }

    #[test]
    fn target_above_main_spring_is_refused() {
        let e = design(&SizingRequest {
            target_frequency_hz: 2.0,
            ..req()
        })
        .unwrap_err();
        assert_eq!(e.field, "target_frequency_hz");
    }

    #[test]
    fn linear_range_bounds_the_band() {
        let m = design(&req()).unwrap();
        let (s, _) = evaluate(&m, 5.0, 0.03, Some(1.0));
        let k0 = s.stiffness_at_zero_n_per_m;
        let inside = m.stiffness_n_per_m(0.999 * s.linear_range_m).unwrap();
        let outside = m.stiffness_n_per_m(1.001 * s.linear_range_m).unwrap();
        assert!((inside - k0).abs() <= 0.1 * k0 && (outside - k0).abs() > 0.1 * k0);
        let d = s.doubled_stiffness_deflection_m.unwrap();
        assert!((m.stiffness_n_per_m(d).unwrap() - 2.0 * k0).abs() < 1e-9 * k0);
    }
}
