//! Access: who am I (`/me`), organisations and API keys (administrators only, except that
//! engineers may list organisations to share with them).

use axum::extract::{Path, State};
use axum::http::{header, StatusCode};
use axum::response::IntoResponse;
use axum::{Extension, Json};
use store::{KeyId, NewKey, OrgId, Role};
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::auth;
use crate::error::{ApiError, ApiResult, Problem};
use crate::extract::JsonBody;
use crate::views::{
    ApiKey, ApiKeyPage, CreatedApiKey, Me, NewApiKey, NewOrganisation, Organisation,
    OrganisationPage,
};
use crate::AppState;
use store::Author;

pub(crate) fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(me))
        .routes(routes!(list_organisations, create_organisation))
        .routes(routes!(get_organisation))
        .routes(routes!(list_keys, create_key))
        .routes(routes!(get_key, revoke_key))
}

/// Who the server takes the caller for: the key's name, role and organisation, or the local
/// engineer of a keyless loopback server.
#[utoipa::path(get, path = "/me", tag = "access",
    responses((status = 200, description = "The caller", body = Me)))]
pub async fn me(State(st): State<AppState>, Extension(who): Extension<Author>) -> Json<Me> {
    Json(Me {
        name: who.name,
        role: who.role,
        organisation_id: who.organisation_id.to_string(),
        key_id: who.key_id.map(|k| k.to_string()),
        mode: st.auth.mode.as_str().into(),
    })
}

fn name(pointer: &str, raw: &str) -> ApiResult<String> {
    auth::display_name(raw).map_err(|rule| ApiError::invalid(pointer, rule))
}

/// List organisations: the yard and every supplier.
#[utoipa::path(get, path = "/organisations", tag = "access",
    responses((status = 200, description = "Organisations, oldest first", body = OrganisationPage)))]
pub async fn list_organisations(State(st): State<AppState>) -> ApiResult<Json<OrganisationPage>> {
    Ok(Json(st.store.list_organisations().await?.into()))
}

/// Create a supplier organisation (its keys then see only its own cabins and jobs and what
/// the yard shares with it).
#[utoipa::path(post, path = "/organisations", tag = "access",
    request_body(content = NewOrganisation, content_type = "application/json"),
    responses(
        (status = 201, description = "Created", body = Organisation,
            headers(("Location" = String, description = "URL of the organisation"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "An organisation of that name exists", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid name", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn create_organisation(
    State(st): State<AppState>,
    JsonBody(body): JsonBody,
) -> ApiResult<impl IntoResponse> {
    let req: NewOrganisation = analysis::error::from_value(&body, "")?;
    let n = name("/name", &req.name)?;
    let org = st.store.create_organisation(&n).await?;
    let location = format!("/api/v1/organisations/{}", org.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, location)],
        Json(Organisation::from(org)),
    ))
}

/// Get an organisation.
#[utoipa::path(get, path = "/organisations/{id}", tag = "access",
    params(("id" = String, Path, description = "Organisation id", format = "uuid")),
    responses(
        (status = 200, description = "The organisation", body = Organisation),
        (status = 404, description = "No such organisation", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_organisation(
    State(st): State<AppState>,
    Path(id): Path<String>,
) -> ApiResult<Json<Organisation>> {
    let not_found = || ApiError::NotFound(format!("no organisation with id `{id}`"));
    let org = OrgId::parse(&id).ok_or_else(not_found)?;
    let rec = st
        .store
        .get_organisation(org)
        .await?
        .ok_or_else(not_found)?;
    Ok(Json(rec.into()))
}

/// List API keys (never their secrets), revoked ones included.
#[utoipa::path(get, path = "/keys", tag = "access",
    responses((status = 200, description = "Keys, oldest first", body = ApiKeyPage)))]
pub async fn list_keys(State(st): State<AppState>) -> ApiResult<Json<ApiKeyPage>> {
    let items = st.store.list_keys().await?;
    Ok(Json(ApiKeyPage {
        items: items.into_iter().map(Into::into).collect(),
    }))
}

/// Create an API key: the answer carries its token, shown this once (the server keeps only
/// its SHA-256). Admin and engineer keys belong to the yard, supplier keys to a supplier
/// organisation.
#[utoipa::path(post, path = "/keys", tag = "access",
    request_body(content = NewApiKey, content_type = "application/json"),
    responses(
        (status = 201, description = "Created; `token` is shown only now", body = CreatedApiKey,
            headers(("Location" = String, description = "URL of the key"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid name, role or organisation (a supplier key needs a supplier organisation)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn create_key(
    State(st): State<AppState>,
    JsonBody(body): JsonBody,
) -> ApiResult<impl IntoResponse> {
    let req: NewApiKey = analysis::error::from_value(&body, "")?;
    let n = name("/name", &req.name)?;
    let organisation_id = match (req.organisation_id.as_deref(), req.role) {
        (None, Role::Supplier) => {
            return Err(ApiError::invalid(
                "/organisation_id",
                "a supplier key needs the id of its supplier organisation",
            ))
        }
        (None, _) => store::YARD,
        (Some(o), _) => OrgId::parse(o).ok_or_else(|| {
            ApiError::invalid("/organisation_id", format!("no organisation with id `{o}`"))
        })?,
    };
    let (rec, token) = auth::create_key(
        &st.store,
        &NewKey {
            name: n,
            role: req.role,
            organisation_id,
        },
    )
    .await?;
    let location = format!("/api/v1/keys/{}", rec.id);
    Ok((
        StatusCode::CREATED,
        [(header::LOCATION, location)],
        Json(CreatedApiKey {
            key: rec.into(),
            token,
        }),
    ))
}

fn key_id(id: &str) -> ApiResult<KeyId> {
    KeyId::parse(id).ok_or_else(|| ApiError::NotFound(format!("no key with id `{id}`")))
}

/// Get an API key (not its secret).
#[utoipa::path(get, path = "/keys/{id}", tag = "access",
    params(("id" = String, Path, description = "Key id", format = "uuid")),
    responses(
        (status = 200, description = "The key", body = ApiKey),
        (status = 404, description = "No such key", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn get_key(
    State(st): State<AppState>,
    Path(id): Path<String>,
) -> ApiResult<Json<ApiKey>> {
    let rec = st
        .store
        .get_key(key_id(&id)?)
        .await?
        .ok_or_else(|| ApiError::NotFound(format!("no key with id `{id}`")))?;
    Ok(Json(rec.into()))
}

/// Revoke an API key: every request with it fails from now on (idempotent; the key stays
/// listed, with its revocation time, because revisions name it). The key of the request
/// itself is refused (409): an administrator cannot lock themselves out by a slip; revoke it
/// with another admin key or `deckvib-server keys revoke`.
#[utoipa::path(delete, path = "/keys/{id}", tag = "access",
    params(("id" = String, Path, description = "Key id", format = "uuid")),
    responses(
        (status = 200, description = "Revoked", body = ApiKey),
        (status = 404, description = "No such key", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The key of this very request", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn revoke_key(
    State(st): State<AppState>,
    Extension(who): Extension<Author>,
    Path(id): Path<String>,
) -> ApiResult<Json<ApiKey>> {
    let kid = key_id(&id)?;
    if who.key_id == Some(kid) {
        return Err(ApiError::Conflict(
            "this is the key of this request: revoke it with another admin key or \
             `deckvib-server keys revoke`"
                .into(),
        ));
    }
    let rec = match st.store.revoke_key(kid).await {
        Err(store::StoreError::NotFound) => {
            return Err(ApiError::NotFound(format!("no key with id `{id}`")))
        }
        other => other?,
    };
    Ok(Json(rec.into()))
}
