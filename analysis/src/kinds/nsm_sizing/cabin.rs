//! The cabin-wide sizing of `nsm_sizing`: every mount sized for its own vertical static load
//! from the modal analysis' statics.

use super::{CabinNsmSizing, MountSizing};
use crate::cabin::Cabin;
use crate::error::{Errors, InputError};
use crate::modal::{self, DEFLECTION_SPREAD_LIMIT_M};
use crate::nsm::sizing::{self, SizingRequest};
use crate::stats::min_max;
use crate::STANDARD_GRAVITY_M_PER_S2;

/// Every mount of `cabin` sized as `template` with the mass its static load carries, and the
/// sizing's warnings; an error names each mount that cannot be sized.
pub(super) fn cabin_sizing(
    cabin: &Cabin,
    template: &SizingRequest,
) -> Result<(CabinNsmSizing, Vec<String>), InputError> {
    let statics = modal::statics(cabin)?;
    let mut errs = Errors::default();
    let mut mounts = Vec::with_capacity(statics.len());
    let mut warnings = Vec::new();
    for (i, st) in statics.iter().enumerate() {
        let load = st.static_load_n[2];
        if load.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            errs.push(
                format!("/cabin/mounts/{i}"),
                format!("mount `{}` carries no weight ({load:.3} N under gravity): an NSM cannot be sized for it", st.name),
            );
            continue;
        }
        let mass = load / STANDARD_GRAVITY_M_PER_S2;
        let req = SizingRequest {
            mass_kg: mass,
            ..*template
        };
        match sizing::design(&req) {
            Ok(mech) => {
                let (s, w) =
                    sizing::evaluate(&mech, mass, req.stroke_m, Some(req.target_frequency_hz));
                warnings.extend(w.into_iter().map(|w| format!("mount `{}`: {w}", st.name)));
                mounts.push(MountSizing {
                    name: st.name.clone(),
                    static_load_n: load,
                    mass_kg: mass,
                    sizing: s,
                });
            }
            Err(e) => errs.push(
                format!("/{}", e.field),
                format!("mount `{}` ({mass:.3} kg): {}", st.name, e.detail),
            ),
        }
    }
    errs.into_result()?;
    // One k1 for unequal loads sags the mounts unequally: the cabin sits tilted (the modal
    // report's 2 mm practice); an allowable deflection gives every mount the same sag.
    let (lo, hi) = min_max(mounts.iter().map(|m| m.sizing.static_deflection_m));
    if mounts.len() > 1 && hi - lo > DEFLECTION_SPREAD_LIMIT_M {
        warnings.push(format!(
            "with one main spring k1 for all mounts the static deflections range {:.1}–{:.1} mm (more than 2 mm apart): the cabin sits tilted — give allowable_static_deflection_m to size k1 per mount for an equal sag",
            lo * 1e3,
            hi * 1e3
        ));
    }
    Ok((
        CabinNsmSizing {
            cabin_mass_kg: cabin.mass_kg(),
            target_frequency_hz: template.target_frequency_hz,
            mounts,
        },
        warnings,
    ))
}
