//! `cabins` and `vessels`: create, read (any revision), list, revise (PUT), archive (DELETE).

use axum::extract::{Path, State};
use axum::http::{header, StatusCode};
use axum::response::IntoResponse;
use axum::Json;
use serde::Deserialize;
use store::Collection;
use utoipa::IntoParams;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::error::{ApiError, ApiResult, Problem};
use crate::extract::{bool_param, int_param, JsonBody, Query};
use crate::views::{CabinPage, CabinResource, VesselPage, VesselResource};
use crate::AppState;

/// Cursor pagination.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ListParams {
    /// Page size, 1–500 (default 50).
    #[param(value_type = Option<i64>, example = 50)]
    pub limit: Option<String>,
    /// `next_cursor` of the previous page.
    pub cursor: Option<String>,
    /// Include archived specs (default false).
    #[param(value_type = Option<bool>)]
    pub include_archived: Option<String>,
}

pub(crate) fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(create_cabin, list_cabins))
        .routes(routes!(get_cabin, put_cabin, delete_cabin))
        .routes(routes!(get_cabin_revision))
        .routes(routes!(create_vessel, list_vessels))
        .routes(routes!(get_vessel, put_vessel, delete_vessel))
        .routes(routes!(get_vessel_revision))
}

fn validate(collection: Collection, body: &serde_json::Value) -> ApiResult<()> {
    match collection {
        Collection::Cabin => analysis::cabin::Cabin::from_json(body, "").map(|_| ())?,
        Collection::Vessel => analysis::vessel::Vessel::from_json(body, "").map(|_| ())?,
    }
    Ok(())
}

fn not_found(collection: Collection, id: &str) -> ApiError {
    ApiError::NotFound(format!("no {} with id `{id}`", collection.as_str()))
}

async fn create(
    st: &AppState,
    collection: Collection,
    body: serde_json::Value,
) -> ApiResult<store::SpecRecord> {
    validate(collection, &body)?;
    Ok(st.store.create_spec(collection, &body).await?)
}

async fn get(
    st: &AppState,
    collection: Collection,
    id: &str,
    rev: Option<i64>,
) -> ApiResult<store::SpecRecord> {
    match st.store.get_spec(collection, id, rev).await? {
        Some(r) => Ok(r),
        None => match rev {
            Some(n) if st.store.get_spec(collection, id, None).await?.is_some() => {
                Err(ApiError::NotFound(format!(
                    "{} `{id}` has no revision {n}",
                    collection.as_str()
                )))
            }
            _ => Err(not_found(collection, id)),
        },
    }
}

async fn list(
    st: &AppState,
    collection: Collection,
    p: ListParams,
) -> ApiResult<(Vec<store::SpecRecord>, Option<String>)> {
    let limit = int_param("limit", p.limit.as_deref(), 50, 1, 500)?;
    let archived = bool_param("include_archived", p.include_archived.as_deref())?;
    let mut items = st
        .store
        .list_specs(collection, p.cursor.as_deref(), limit + 1, archived)
        .await?;
    let next = if items.len() as i64 > limit {
        items.truncate(limit as usize);
        items.last().map(|r| r.id.clone())
    } else {
        None
    };
    Ok((items, next))
}

async fn revise(
    st: &AppState,
    collection: Collection,
    id: &str,
    body: serde_json::Value,
) -> ApiResult<store::SpecRecord> {
    validate(collection, &body)?;
    match st.store.revise_spec(collection, id, &body).await {
        Err(store::StoreError::NotFound) => Err(not_found(collection, id)),
        other => Ok(other?),
    }
}

async fn archive(st: &AppState, collection: Collection, id: &str) -> ApiResult<StatusCode> {
    match st.store.archive_spec(collection, id).await {
        Err(store::StoreError::NotFound) => Err(not_found(collection, id)),
        other => {
            other?;
            Ok(StatusCode::NO_CONTENT)
        }
    }
}

fn created<T: serde::Serialize>(prefix: &str, id: &str, body: T) -> impl IntoResponse {
    (
        StatusCode::CREATED,
        [(header::LOCATION, format!("/api/v1/{prefix}/{id}"))],
        Json(body),
    )
}

// ---- cabins ---------------------------------------------------------------------------------

/// Store a new cabin (revision 1).
///
/// The body is the cabin spec; it is validated completely (every broken rule is named by its
/// JSON pointer) and nothing is stored when it is invalid.
#[utoipa::path(post, path = "/cabins", tag = "cabins",
    request_body(content = analysis::cabin::CabinSpec, content_type = "application/json"),
    responses(
        (status = 201, description = "Stored", body = CabinResource,
            headers(("Location" = String, description = "URL of the new cabin"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid cabin", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn create_cabin(
    State(st): State<AppState>,
    JsonBody(body): JsonBody,
) -> ApiResult<impl IntoResponse> {
    let r = create(&st, Collection::Cabin, body).await?;
    Ok(created("cabins", &r.id.clone(), CabinResource::from(r)))
}

/// List cabins (latest revisions), oldest first, with cursor pagination.
#[utoipa::path(get, path = "/cabins", tag = "cabins", params(ListParams),
    responses(
        (status = 200, description = "A page of cabins", body = CabinPage),
        (status = 400, description = "Bad query parameter", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn list_cabins(
    State(st): State<AppState>,
    Query(p): Query<ListParams>,
) -> ApiResult<Json<CabinPage>> {
    let (items, next_cursor) = list(&st, Collection::Cabin, p).await?;
    Ok(Json(CabinPage {
        items: items.into_iter().map(Into::into).collect(),
        next_cursor,
    }))
}

/// Get a cabin at its latest revision (archived cabins stay readable).
#[utoipa::path(get, path = "/cabins/{id}", tag = "cabins",
    params(("id" = String, Path, description = "Cabin id")),
    responses(
        (status = 200, description = "The cabin", body = CabinResource),
        (status = 404, description = "No such cabin", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_cabin(
    State(st): State<AppState>,
    Path(id): Path<String>,
) -> ApiResult<Json<CabinResource>> {
    Ok(Json(get(&st, Collection::Cabin, &id, None).await?.into()))
}

/// Get one revision of a cabin.
#[utoipa::path(get, path = "/cabins/{id}/revisions/{revision}", tag = "cabins",
    params(("id" = String, Path, description = "Cabin id"), ("revision" = i64, Path, description = "Revision, from 1")),
    responses(
        (status = 200, description = "The cabin at that revision", body = CabinResource),
        (status = 404, description = "No such cabin or revision", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_cabin_revision(
    State(st): State<AppState>,
    Path((id, rev)): Path<(String, String)>,
) -> ApiResult<Json<CabinResource>> {
    let rev = parse_revision(&rev)?;
    Ok(Json(
        get(&st, Collection::Cabin, &id, Some(rev)).await?.into(),
    ))
}

/// Replace a cabin's spec: stores a new immutable revision (the old ones stay readable).
#[utoipa::path(put, path = "/cabins/{id}", tag = "cabins",
    params(("id" = String, Path, description = "Cabin id")),
    request_body(content = analysis::cabin::CabinSpec, content_type = "application/json"),
    responses(
        (status = 200, description = "The new revision", body = CabinResource),
        (status = 404, description = "No such cabin", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The cabin is archived", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid cabin", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn put_cabin(
    State(st): State<AppState>,
    Path(id): Path<String>,
    JsonBody(body): JsonBody,
) -> ApiResult<Json<CabinResource>> {
    Ok(Json(
        revise(&st, Collection::Cabin, &id, body).await?.into(),
    ))
}

/// Archive a cabin: kept (with every revision) for traceability, no longer listed or revisable.
#[utoipa::path(delete, path = "/cabins/{id}", tag = "cabins",
    params(("id" = String, Path, description = "Cabin id")),
    responses(
        (status = 204, description = "Archived"),
        (status = 404, description = "No such cabin", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn delete_cabin(
    State(st): State<AppState>,
    Path(id): Path<String>,
) -> ApiResult<StatusCode> {
    archive(&st, Collection::Cabin, &id).await
}

// ---- vessels --------------------------------------------------------------------------------

/// Store a new vessel (revision 1).
#[utoipa::path(post, path = "/vessels", tag = "vessels",
    request_body(content = analysis::vessel::VesselSpec, content_type = "application/json"),
    responses(
        (status = 201, description = "Stored", body = VesselResource,
            headers(("Location" = String, description = "URL of the new vessel"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid vessel", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn create_vessel(
    State(st): State<AppState>,
    JsonBody(body): JsonBody,
) -> ApiResult<impl IntoResponse> {
    let r = create(&st, Collection::Vessel, body).await?;
    Ok(created("vessels", &r.id.clone(), VesselResource::from(r)))
}

/// List vessels (latest revisions), oldest first, with cursor pagination.
#[utoipa::path(get, path = "/vessels", tag = "vessels", params(ListParams),
    responses(
        (status = 200, description = "A page of vessels", body = VesselPage),
        (status = 400, description = "Bad query parameter", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn list_vessels(
    State(st): State<AppState>,
    Query(p): Query<ListParams>,
) -> ApiResult<Json<VesselPage>> {
    let (items, next_cursor) = list(&st, Collection::Vessel, p).await?;
    Ok(Json(VesselPage {
        items: items.into_iter().map(Into::into).collect(),
        next_cursor,
    }))
}

/// Get a vessel at its latest revision (archived vessels stay readable).
#[utoipa::path(get, path = "/vessels/{id}", tag = "vessels",
    params(("id" = String, Path, description = "Vessel id")),
    responses(
        (status = 200, description = "The vessel", body = VesselResource),
        (status = 404, description = "No such vessel", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_vessel(
    State(st): State<AppState>,
    Path(id): Path<String>,
) -> ApiResult<Json<VesselResource>> {
    Ok(Json(get(&st, Collection::Vessel, &id, None).await?.into()))
}

/// Get one revision of a vessel.
#[utoipa::path(get, path = "/vessels/{id}/revisions/{revision}", tag = "vessels",
    params(("id" = String, Path, description = "Vessel id"), ("revision" = i64, Path, description = "Revision, from 1")),
    responses(
        (status = 200, description = "The vessel at that revision", body = VesselResource),
        (status = 404, description = "No such vessel or revision", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_vessel_revision(
    State(st): State<AppState>,
    Path((id, rev)): Path<(String, String)>,
) -> ApiResult<Json<VesselResource>> {
    let rev = parse_revision(&rev)?;
    Ok(Json(
        get(&st, Collection::Vessel, &id, Some(rev)).await?.into(),
    ))
}

/// Replace a vessel's spec: stores a new immutable revision.
#[utoipa::path(put, path = "/vessels/{id}", tag = "vessels",
    params(("id" = String, Path, description = "Vessel id")),
    request_body(content = analysis::vessel::VesselSpec, content_type = "application/json"),
    responses(
        (status = 200, description = "The new revision", body = VesselResource),
        (status = 404, description = "No such vessel", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The vessel is archived", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid vessel", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn put_vessel(
    State(st): State<AppState>,
    Path(id): Path<String>,
    JsonBody(body): JsonBody,
) -> ApiResult<Json<VesselResource>> {
    Ok(Json(
        revise(&st, Collection::Vessel, &id, body).await?.into(),
    ))
}

/// Archive a vessel (kept for traceability).
#[utoipa::path(delete, path = "/vessels/{id}", tag = "vessels",
    params(("id" = String, Path, description = "Vessel id")),
    responses(
        (status = 204, description = "Archived"),
        (status = 404, description = "No such vessel", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn delete_vessel(
    State(st): State<AppState>,
    Path(id): Path<String>,
) -> ApiResult<StatusCode> {
    archive(&st, Collection::Vessel, &id).await
}

fn parse_revision(s: &str) -> ApiResult<i64> {
    match s.parse::<i64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(ApiError::NotFound(format!(
            "revision `{s}` does not exist (revisions are 1, 2, …)"
        ))),
    }
}
