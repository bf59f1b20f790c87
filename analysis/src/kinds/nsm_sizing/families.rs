//! The parameter studies of thesis §4.1.3 around a sizing (Figs. 4-10 to 4-12): the design
//! families the report plots and the printable page draws.

use super::{MountSizing, NsmSizingResult};
use crate::nsm::sizing::{self, NsmSizing};
use crate::nsm::{ConstantPreloadNsm, Mechanism, SpringPreloadedNsm};

/// One parameter study of thesis §4.1.3 around a design (Figs. 4-10 to 4-12): the design and
/// variants of it, each evaluated by `nsm::sizing::evaluate` over the design's stroke with
/// the mechanism's own laws (eq. 69/71, or eq. 61/62 for a constant preload).
#[derive(Debug, Clone, PartialEq)]
pub struct DesignFamily {
    /// The plot's name: `nsm_bar_length`, `nsm_secondary_stiffness` or `nsm_preload`.
    pub name: &'static str,
    /// What is varied and what is held, with the thesis figure.
    pub title: &'static str,
    /// In ascending order of the varied parameter; the design is one of them.
    pub variants: Vec<DesignVariant>,
}

/// One curve of a [`DesignFamily`].
#[derive(Debug, Clone, PartialEq)]
pub struct DesignVariant {
    /// Legend label, e.g. `L = 150.0 mm (design)`.
    pub label: String,
    /// The design itself (the main F(z), k(z) curves), not a variant of it.
    pub is_design: bool,
    pub mechanism: Mechanism,
    /// The evaluation over the design's stroke: `curve`, `stiffness_at_zero_n_per_m`,
    /// `linear_range_m`, … of this variant.
    pub evaluation: NsmSizing,
}

/// Factors on the bar length L of Fig. 4-10. The preload scales with L (`P/L` held), so
/// `k(0) = k1 − 2P/L` stays the required stiffness: "since the stiffness is known the preload
/// and the length are dependent on each other" (thesis §4.1.3). With k2 held the compression
/// scales too (`Ls = P/k2`).
pub const BAR_LENGTH_FACTORS: [f64; 4] = [0.75, 1.0, 1.5, 2.0];
/// Factors on k2 of Fig. 4-11, at the same preload (`Ls = P/k2`, so Ls is divided by them).
pub const SECONDARY_STIFFNESS_FACTORS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];
/// Factors on the preload P of Fig. 4-12, at the same L and k2 (Ls scales with P). A variant
/// whose k(0) would not be positive (a mechanism that snaps through) is left out.
pub const PRELOAD_FACTORS: [f64; 4] = [0.5, 0.75, 1.0, 1.25];

/// The mechanism a sizing result describes (its k1, L and preload, k2 and Ls).
pub fn mechanism_of(s: &NsmSizing) -> Mechanism {
    match (s.secondary_stiffness_n_per_m, s.preload_compression_m) {
        (Some(k2), Some(ls)) => Mechanism::SpringPreloaded(SpringPreloadedNsm {
            main_stiffness_n_per_m: s.main_stiffness_n_per_m,
            secondary_stiffness_n_per_m: k2,
            bar_length_m: s.bar_length_m,
            preload_compression_m: ls,
        }),
        _ => Mechanism::ConstantPreload(ConstantPreloadNsm {
            main_stiffness_n_per_m: s.main_stiffness_n_per_m,
            preload_n: s.preload_n,
            bar_length_m: s.bar_length_m,
        }),
    }
}

/// The three studies of thesis Figs. 4-10 to 4-12 around the design `s`: other bar lengths
/// at the same k(0), other secondary springs at the same preload (spring-preloaded variant
/// only: a constant preload has no k2), other preloads at the same bar length. A factor of 1
/// is the design itself, evaluated exactly as the main curves were.
pub fn design_families(s: &NsmSizing) -> Vec<DesignFamily> {
    let design = mechanism_of(s);
    let evaluate =
        |m: &Mechanism| sizing::evaluate(m, s.mass_kg, s.stroke_m, s.target_frequency_hz).0;
    let variant = |m: Mechanism, label: String, is_design: bool| DesignVariant {
        label: if is_design {
            format!("{label} (design)")
        } else {
            label
        },
        is_design,
        mechanism: m,
        evaluation: evaluate(&m),
    };
    let mut out = Vec::new();

    let bar = BAR_LENGTH_FACTORS
        .iter()
        // A bar shorter than the stroke needs (|z| → L) would draw only the singularity.
        .filter(|&&f| f == 1.0 || s.stroke_m < sizing::SINGULAR_STROKE_RATIO * f * s.bar_length_m)
        .map(|&f| {
            let m = match design {
                Mechanism::SpringPreloaded(n) => Mechanism::SpringPreloaded(SpringPreloadedNsm {
                    bar_length_m: n.bar_length_m * f,
                    preload_compression_m: n.preload_compression_m * f,
                    ..n
                }),
                Mechanism::ConstantPreload(c) => Mechanism::ConstantPreload(ConstantPreloadNsm {
                    bar_length_m: c.bar_length_m * f,
                    preload_n: c.preload_n * f,
                    ..c
                }),
            };
            variant(m, format!("L = {:.1} mm", m.bar_length_m() * 1e3), f == 1.0)
        })
        .collect();
    out.push(DesignFamily {
        name: "nsm_bar_length",
        title: "NSM: bar length L at the same k(0), the preload P ∝ L (thesis Fig. 4-10)",
        variants: bar,
    });

    if let Mechanism::SpringPreloaded(n) = design {
        let k2 = SECONDARY_STIFFNESS_FACTORS
            .iter()
            .map(|&f| {
                let m = SpringPreloadedNsm {
                    secondary_stiffness_n_per_m: n.secondary_stiffness_n_per_m * f,
                    preload_compression_m: n.preload_compression_m / f,
                    ..n
                };
                variant(
                    Mechanism::SpringPreloaded(m),
                    format!("k2 = {:.3e} N/m", m.secondary_stiffness_n_per_m),
                    f == 1.0,
                )
            })
            .collect();
        out.push(DesignFamily {
            name: "nsm_secondary_stiffness",
            title: "NSM: secondary spring k2 at the same preload P = k2 Ls (thesis Fig. 4-11)",
            variants: k2,
        });
    }

    let preload = PRELOAD_FACTORS
        .iter()
        .filter_map(|&f| {
            let m = match design {
                Mechanism::SpringPreloaded(n) => Mechanism::SpringPreloaded(SpringPreloadedNsm {
                    preload_compression_m: n.preload_compression_m * f,
                    ..n
                }),
                Mechanism::ConstantPreload(c) => Mechanism::ConstantPreload(ConstantPreloadNsm {
                    preload_n: c.preload_n * f,
                    ..c
                }),
            };
            (f == 1.0 || m.stiffness_at_zero_n_per_m() > 0.0)
                .then(|| variant(m, format!("P = {:.3e} N", m.preload_n()), f == 1.0))
        })
        .collect();
    out.push(DesignFamily {
        name: "nsm_preload",
        title: "NSM: preload P at the same bar length, k(0) = k1 − 2P/L (thesis Fig. 4-12)",
        variants: preload,
    });
    out
}

/// The design whose families a report shows: the isolator, or for a cabin the mount carrying
/// the largest static load (the first of equals), with its name.
pub fn family_design(r: &NsmSizingResult) -> Option<(Option<&str>, &NsmSizing)> {
    match r {
        NsmSizingResult::Isolator(s) => Some((None, s)),
        NsmSizingResult::Cabin(c) => c
            .mounts
            .iter()
            .fold(None, |best: Option<&MountSizing>, m| match best {
                Some(b) if b.static_load_n >= m.static_load_n => Some(b),
                _ => Some(m),
            })
            .map(|m| (Some(m.name.as_str()), &m.sizing)),
    }
}
