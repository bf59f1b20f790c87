//! `GET /vessels/{id}/excitation`: the bands of a vessel's sources and spectra and the
//! isolation windows between them (thesis §3.2.5, Fig. 3-13).

use axum::extract::{Path, State};
use axum::Json;
use serde::Deserialize;
use utoipa::IntoParams;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::app;
use crate::error::{ApiError, ApiResult, Problem};
use crate::extract::Query;
use crate::AppState;

/// Largest accepted margin: at ±90 % every gap closes; beyond, the narrowed edges cross zero.
const MAX_MARGIN: f64 = 0.9;

/// Query of the excitation view.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ExcitationParams {
    /// Relative margin kept off every band, 0–0.9 (default 0.2 = ±20 %).
    #[param(value_type = Option<f64>, example = 0.2, minimum = 0, maximum = 0.9)]
    pub margin: Option<String>,
    /// Vessel revision (default the latest).
    #[param(value_type = Option<i64>, example = 1, minimum = 1)]
    pub revision: Option<String>,
}

/// Excitation bands and isolation windows of a vessel.
///
/// Every band of the vessel's rotating sources with its origin (shaft order, blade passing
/// and harmonic, rpm range), the typical wave-motion band, the band of each of its stored
/// spectra (where it exceeds 1 % of its peak), and the isolation windows: the gaps between
/// the primary bands narrowed by the margin, with a recommended target natural frequency,
/// and the spectrum overview as a Vega-Lite plot.
#[utoipa::path(get, path = "/vessels/{id}/excitation", tag = "vessels",
    params(("id" = String, Path, description = "Vessel id", format = "uuid"), ExcitationParams),
    responses(
        (status = 200, description = "The excitation view", body = analysis::excitation::Excitation),
        (status = 400, description = "Unknown query parameter", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such vessel or revision", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Margin or revision out of range", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_vessel_excitation(
    State(st): State<AppState>,
    axum::Extension(who): axum::Extension<store::Author>,
    Path(id): Path<String>,
    Query(p): Query<ExcitationParams>,
) -> ApiResult<Json<analysis::excitation::Excitation>> {
    let margin = match p.margin.as_deref() {
        None => analysis::excitation::DEFAULT_MARGIN,
        Some(s) => match s.parse::<f64>() {
            Ok(m) if (0.0..=MAX_MARGIN).contains(&m) => m,
            _ => {
                return Err(ApiError::invalid(
                    "/query/margin",
                    format!("must be a number from 0 to {MAX_MARGIN}"),
                ))
            }
        },
    };
    let revision = match p.revision.as_deref() {
        None => None,
        Some(s) => match s.parse::<i64>() {
            Ok(n) if n >= 1 => Some(n),
            _ => {
                return Err(ApiError::invalid(
                    "/query/revision",
                    "must be an integer ≥ 1",
                ))
            }
        },
    };
    Ok(Json(
        app::vessel_excitation(&st.store, who.scope(), &st.spectra, &id, revision, margin).await?,
    ))
}

pub(crate) fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new().routes(routes!(get_vessel_excitation))
}
