//! Parsing of the `nsm_sizing` request: every input rule, each naming its JSON pointer, then
//! what the kind does ([`Task`]).

use super::{NsmSizingRequest, Task};
use crate::cabin::Cabin;
use crate::error::{Errors, InputError};
use crate::nsm::sizing::{self, BarLength, MainSpring, SizingRequest, Variant};
use crate::nsm::{ConstantPreloadNsm, Mechanism, SpringPreloadedNsm};

/// Checks every rule (all errors at once, the cabin's included) and reads the request into
/// what the kind does.
pub(super) fn parse(i: NsmSizingRequest) -> Result<Task, InputError> {
    let mut errs = Errors::default();
    check_values(&i, &mut errs);
    check_choices(&i, &mut errs);
    // Parse the cabin even when the rest has errors, so every problem is named in one pass.
    let cabin = match &i.cabin {
        Some(v) => match Cabin::from_json(v, "/cabin") {
            Ok(c) => Some(c),
            Err(e) => {
                errs.0.extend(e.errors);
                None
            }
        },
        None => None,
    };
    errs.into_result()?;
    task(&i, cabin)
}

/// The ranges of the numbers given: lengths, stiffnesses and masses positive, preloads
/// non-negative, the deflection ratio in (0, 1).
fn check_values(i: &NsmSizingRequest, errs: &mut Errors) {
    for (name, v) in [
        ("mass_kg", i.mass_kg),
        ("target_frequency_hz", i.target_frequency_hz),
        ("main_stiffness_n_per_m", i.main_stiffness_n_per_m),
        (
            "allowable_static_deflection_m",
            i.allowable_static_deflection_m,
        ),
        ("bar_length_m", i.bar_length_m),
        ("secondary_stiffness_n_per_m", i.secondary_stiffness_n_per_m),
        ("stroke_m", Some(i.stroke_m)),
    ] {
        if let Some(x) = v {
            errs.positive(&format!("/{name}"), x);
        }
    }
    for (name, v) in [
        ("preload_compression_m", i.preload_compression_m),
        ("preload_n", i.preload_n),
    ] {
        if let Some(x) = v {
            errs.non_negative(&format!("/{name}"), x);
        }
    }
    if let Some(r) = i.max_deflection_ratio {
        if errs.finite("/max_deflection_ratio", r) {
            errs.rule(
                "/max_deflection_ratio",
                r > 0.0 && r < 1.0,
                "|z|/L limit must be in (0, 1): the mechanism is singular at |z| = L",
            );
        }
    }
}

/// The fields that exclude or require each other: cabin or mass, k1 or the allowable
/// deflection, L or the deflection ratio, the variant's preload, sizing or evaluation.
fn check_choices(i: &NsmSizingRequest, errs: &mut Errors) {
    match (&i.cabin, i.mass_kg) {
        (Some(_), Some(_)) => errs.push(
            "/mass_kg",
            "give either cabin (sized per mount from its static loads) or mass_kg, not both",
        ),
        (None, None) => errs.push(
            "/mass_kg",
            "required: the mass carried by the isolator (or a cabin, sized per mount)",
        ),
        _ => {}
    }
    match (i.main_stiffness_n_per_m, i.allowable_static_deflection_m) {
        (Some(_), Some(_)) => errs.push(
            "/allowable_static_deflection_m",
            "give either main_stiffness_n_per_m or allowable_static_deflection_m, not both",
        ),
        (None, None) => errs.push(
            "/main_stiffness_n_per_m",
            "required: the main spring k1, or allowable_static_deflection_m to derive it (k1 = m g / δ)",
        ),
        _ => {}
    }
    if i.bar_length_m.is_some() && i.max_deflection_ratio.is_some() {
        errs.push(
            "/max_deflection_ratio",
            "give either bar_length_m or max_deflection_ratio, not both",
        );
    }
    let preload_given = match i.variant {
        Variant::SpringPreloaded => {
            if i.preload_n.is_some() {
                errs.push("/preload_n", "the spring-preloaded variant takes preload_compression_m (P = k2 Ls); preload_n is for variant constant_preload");
            }
            if i.secondary_stiffness_n_per_m.is_none() {
                errs.push("/secondary_stiffness_n_per_m", "required for the spring-preloaded variant: the preload spring rate k2 of each bar");
            }
            i.preload_compression_m.is_some()
        }
        Variant::ConstantPreload => {
            if i.preload_compression_m.is_some() {
                errs.push(
                    "/preload_compression_m",
                    "the constant-preload variant has no preload spring; give preload_n",
                );
            }
            if i.secondary_stiffness_n_per_m.is_some() {
                errs.push(
                    "/secondary_stiffness_n_per_m",
                    "the constant-preload variant has no preload spring",
                );
            }
            i.preload_n.is_some()
        }
    };
    let preload_field = match i.variant {
        Variant::SpringPreloaded => "/preload_compression_m",
        Variant::ConstantPreload => "/preload_n",
    };
    match (i.target_frequency_hz.is_some(), preload_given) {
        (true, true) => errs.push(preload_field, "give either target_frequency_hz (sizing) or the preload (evaluation of an existing mechanism), not both"),
        (false, false) => errs.push("/target_frequency_hz", "required: the target isolation frequency (or the preload, to evaluate an existing mechanism)"),
        (false, true) => {
            if i.cabin.is_some() {
                errs.push(preload_field, "a cabin is sized from a target frequency; to evaluate its NSM mounts use the modal or nonlinear_transmissibility analyses");
            }
            if i.main_stiffness_n_per_m.is_none() {
                errs.push("/main_stiffness_n_per_m", "evaluating a mechanism needs its main spring k1");
            }
            if i.bar_length_m.is_none() {
                errs.push("/bar_length_m", "evaluating a mechanism needs its bar length");
            }
        }
        (true, false) => {}
    }
}

/// The task of a request whose rules hold: a sizing (of one isolator, checked here, or of
/// every mount of `cabin`) or the evaluation of a given mechanism.
fn task(i: &NsmSizingRequest, cabin: Option<Cabin>) -> Result<Task, InputError> {
    let main_spring = match (i.main_stiffness_n_per_m, i.allowable_static_deflection_m) {
        (Some(k), _) => MainSpring::Stiffness(k),
        (None, Some(d)) => MainSpring::AllowableStaticDeflection(d),
        (None, None) => unreachable!("checked above"),
    };
    let bar_length = match (i.bar_length_m, i.max_deflection_ratio) {
        (Some(l), _) => BarLength::Given(l),
        (None, r) => {
            BarLength::MaxDeflectionRatio(r.unwrap_or(sizing::DEFAULT_MAX_DEFLECTION_RATIO))
        }
    };
    if let Some(f) = i.target_frequency_hz {
        let template = SizingRequest {
            mass_kg: i.mass_kg.unwrap_or(0.0),
            target_frequency_hz: f,
            main_spring,
            bar_length,
            variant: i.variant,
            secondary_stiffness_n_per_m: i.secondary_stiffness_n_per_m,
            stroke_m: i.stroke_m,
        };
        return Ok(match cabin {
            Some(c) => Task::Cabin {
                cabin: Box::new(c),
                template,
            },
            None => {
                sizing::design(&template)
                    .map_err(|e| InputError::new(format!("/{}", e.field), e.detail))?;
                Task::Size(template)
            }
        });
    }
    let (k1, l) = (
        i.main_stiffness_n_per_m.unwrap_or(0.0),
        i.bar_length_m.unwrap_or(0.0),
    );
    let mech = match i.variant {
        Variant::SpringPreloaded => Mechanism::SpringPreloaded(SpringPreloadedNsm {
            main_stiffness_n_per_m: k1,
            secondary_stiffness_n_per_m: i.secondary_stiffness_n_per_m.unwrap_or(0.0),
            bar_length_m: l,
            preload_compression_m: i.preload_compression_m.unwrap_or(0.0),
        }),
        Variant::ConstantPreload => Mechanism::ConstantPreload(ConstantPreloadNsm {
            main_stiffness_n_per_m: k1,
            preload_n: i.preload_n.unwrap_or(0.0),
            bar_length_m: l,
        }),
    };
    Ok(Task::Evaluate {
        mech,
        mass_kg: i.mass_kg.unwrap_or(0.0),
        stroke_m: i.stroke_m,
    })
}
