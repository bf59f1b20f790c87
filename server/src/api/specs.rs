//! `cabins` and `vessels`: create, read (any revision), list, revise (PUT), archive (DELETE).

use axum::extract::{Path, State};
use axum::http::{header, StatusCode};
use axum::response::IntoResponse;
use axum::Extension;
use axum::Json;
use serde::Deserialize;
use store::Collection;
use utoipa::IntoParams;
use utoipa_axum::{router::OpenApiRouter, routes};

use crate::app;
use crate::error::{ApiError, ApiResult, Problem};
use crate::extract::{bool_param, cursor_param, int_param, JsonBody, Query};
use crate::views::{CabinPage, CabinResource, RevisionPage, VesselPage, VesselResource};
use crate::AppState;
use store::Author;

/// Cursor pagination.
#[derive(Debug, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ListParams {
    /// Page size, 1–500 (default 50).
    #[param(value_type = Option<i64>, example = 50, minimum = 1, maximum = 500)]
    pub limit: Option<String>,
    /// `next_cursor` of the previous page (an id).
    #[param(pattern = r"^[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$")]
    pub cursor: Option<String>,
    /// Include archived specs (default false).
    #[param(value_type = Option<bool>)]
    pub include_archived: Option<String>,
}

impl ListParams {
    /// `(limit, include_archived, cursor)`, each checked (a bad one is a 400 naming it).
    pub(crate) fn checked(self) -> ApiResult<(i64, bool, Option<String>)> {
        let limit = int_param("limit", self.limit.as_deref(), 50, 1, 500)?;
        let archived = bool_param("include_archived", self.include_archived.as_deref())?;
        let cursor = cursor_param(self.cursor, |c| store::SpecId::parse(c).is_some())?;
        Ok((limit, archived, cursor))
    }
}

/// Both collections have the same six endpoints, written once here; what differs (names,
/// paths, schemas, doc text) is passed in, so the OpenAPI document describes each fully.
macro_rules! spec_endpoints {
    (
        collection: $collection:expr, what: $what:tt, id_doc: $id_doc:tt, location_doc: $location_doc:tt,
        tag: $tag:tt,
        spec: $spec:ty, resource: $resource:ident, page: $page:ident,
        paths: ($items:tt, $item:tt, $revisions:tt, $revision:tt),
        $(#[$create_doc:meta])* create: $create:ident,
        $(#[$list_doc:meta])* list: $list:ident,
        $(#[$get_doc:meta])* get: $get:ident,
        $(#[$revisions_doc:meta])* revisions: $list_revisions:ident,
        $(#[$revision_doc:meta])* revision: $get_revision:ident,
        $(#[$put_doc:meta])* put: $put:ident,
        $(#[$delete_doc:meta])* delete: $delete:ident $(,)?
    ) => {
        $(#[$create_doc])*
        #[utoipa::path(post, path = $items, tag = $tag,
            request_body(content = $spec, content_type = "application/json"),
            responses(
                (status = 201, description = "Stored", body = $resource,
                    headers(("Location" = String, description = $location_doc))),
                (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
                (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
                (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
                (status = 422, description = concat!("Invalid ", $what), body = Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $create(
            State(st): State<AppState>,
            Extension(who): Extension<Author>,
            JsonBody(body): JsonBody,
        ) -> ApiResult<impl IntoResponse> {
            let r = app::create_spec(&st.store, &who, $collection, body).await?;
            Ok(created($tag, &r.id.to_string(), $resource::from(r)))
        }

        $(#[$list_doc])*
        #[utoipa::path(get, path = $items, tag = $tag, params(ListParams),
            responses(
                (status = 200, description = concat!("A page of ", $what, "s"), body = $page),
                (status = 400, description = "Bad query parameter", body = Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $list(
            State(st): State<AppState>,
            Extension(who): Extension<Author>,
            Query(p): Query<ListParams>,
        ) -> ApiResult<Json<$page>> {
            let (items, next_cursor) = list(&st, &who, $collection, p).await?;
            Ok(Json($page {
                items: items.into_iter().map(Into::into).collect(),
                next_cursor,
            }))
        }

        $(#[$get_doc])*
        #[utoipa::path(get, path = $item, tag = $tag,
            params(("id" = String, Path, description = $id_doc, format = "uuid")),
            responses(
                (status = 200, description = concat!("The ", $what), body = $resource),
                (status = 404, description = concat!("No such ", $what), body = Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $get(
            State(st): State<AppState>,
            Extension(who): Extension<Author>,
            Path(id): Path<String>,
        ) -> ApiResult<Json<$resource>> {
            let r = app::get_spec(&st.store, who.scope(), $collection, &id, None).await?;
            Ok(Json(r.into()))
        }

        $(#[$revisions_doc])*
        #[utoipa::path(get, path = $revisions, tag = $tag,
            params(("id" = String, Path, description = $id_doc, format = "uuid")),
            responses(
                (status = 200, description = "Every revision, oldest first, with its author", body = RevisionPage),
                (status = 404, description = concat!("No such ", $what), body = Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $list_revisions(
            State(st): State<AppState>,
            Extension(who): Extension<Author>,
            Path(id): Path<String>,
        ) -> ApiResult<Json<RevisionPage>> {
            let items = app::list_revisions(&st.store, who.scope(), $collection, &id).await?;
            Ok(Json(RevisionPage::from(items)))
        }

        $(#[$revision_doc])*
        #[utoipa::path(get, path = $revision, tag = $tag,
            params(("id" = String, Path, description = $id_doc, format = "uuid"), ("revision" = i64, Path, description = "Revision, from 1", minimum = 1)),
            responses(
                (status = 200, description = concat!("The ", $what, " at that revision"), body = $resource),
                (status = 404, description = concat!("No such ", $what, " or revision"), body = Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $get_revision(
            State(st): State<AppState>,
            Extension(who): Extension<Author>,
            Path((id, rev)): Path<(String, String)>,
        ) -> ApiResult<Json<$resource>> {
            let rev = parse_revision(&rev)?;
            let r = app::get_spec(&st.store, who.scope(), $collection, &id, Some(rev)).await?;
            Ok(Json(r.into()))
        }

        $(#[$put_doc])*
        #[utoipa::path(put, path = $item, tag = $tag,
            params(("id" = String, Path, description = $id_doc, format = "uuid")),
            request_body(content = $spec, content_type = "application/json"),
            responses(
                (status = 200, description = "The new revision", body = $resource),
                (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
                (status = 404, description = concat!("No such ", $what), body = Problem, content_type = "application/problem+json"),
                (status = 409, description = concat!("The ", $what, " is archived"), body = Problem, content_type = "application/problem+json"),
                (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
                (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
                (status = 422, description = concat!("Invalid ", $what), body = Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $put(
            State(st): State<AppState>,
            Extension(who): Extension<Author>,
            Path(id): Path<String>,
            JsonBody(body): JsonBody,
        ) -> ApiResult<Json<$resource>> {
            let r = app::revise_spec(&st.store, &who, $collection, &id, body).await?;
            Ok(Json(r.into()))
        }

        $(#[$delete_doc])*
        #[utoipa::path(delete, path = $item, tag = $tag,
            params(("id" = String, Path, description = $id_doc, format = "uuid")),
            responses(
                (status = 204, description = "Archived"),
                (status = 404, description = concat!("No such ", $what), body = Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $delete(
            State(st): State<AppState>,
            Extension(who): Extension<Author>,
            Path(id): Path<String>,
        ) -> ApiResult<StatusCode> {
            app::archive_spec(&st.store, who.scope(), $collection, &id).await?;
            Ok(StatusCode::NO_CONTENT)
        }
    };
}

pub(crate) fn router() -> OpenApiRouter<AppState> {
    OpenApiRouter::new()
        .routes(routes!(create_cabin, list_cabins))
        .routes(routes!(get_cabin, put_cabin, delete_cabin))
        .routes(routes!(list_cabin_revisions))
        .routes(routes!(get_cabin_revision))
        .routes(routes!(create_vessel, list_vessels))
        .routes(routes!(get_vessel, put_vessel, delete_vessel))
        .routes(routes!(list_vessel_revisions))
        .routes(routes!(get_vessel_revision))
        .routes(routes!(list_vessel_shares))
        .routes(routes!(share_vessel, unshare_vessel))
}

async fn list(
    st: &AppState,
    who: &Author,
    collection: Collection,
    p: ListParams,
) -> ApiResult<(Vec<store::SpecRecord>, Option<String>)> {
    let (limit, archived, cursor) = p.checked()?;
    Ok(app::list_specs(
        &st.store,
        who.scope(),
        collection,
        cursor.as_deref(),
        limit,
        archived,
    )
    .await?)
}

fn created<T: serde::Serialize>(prefix: &str, id: &str, body: T) -> impl IntoResponse {
    (
        StatusCode::CREATED,
        [(header::LOCATION, format!("/api/v1/{prefix}/{id}"))],
        Json(body),
    )
}

spec_endpoints! {
    collection: Collection::Cabin, what: "cabin", id_doc: "Cabin id",
    location_doc: "URL of the new cabin", tag: "cabins",
    spec: analysis::cabin::CabinSpec, resource: CabinResource, page: CabinPage,
    paths: ("/cabins", "/cabins/{id}", "/cabins/{id}/revisions", "/cabins/{id}/revisions/{revision}"),
    /// Store a new cabin (revision 1).
    ///
    /// The body is the cabin spec; it is validated completely (every broken rule is named by its
    /// JSON pointer) and nothing is stored when it is invalid.
    create: create_cabin,
    /// List cabins (latest revisions), oldest first, with cursor pagination.
    list: list_cabins,
    /// Get a cabin at its latest revision (archived cabins stay readable).
    get: get_cabin,
    /// List a cabin's revisions: number, time and author (key name, role, organisation).
    revisions: list_cabin_revisions,
    /// Get one revision of a cabin.
    revision: get_cabin_revision,
    /// Replace a cabin's spec: stores a new immutable revision (the old ones stay readable).
    put: put_cabin,
    /// Archive a cabin: kept (with every revision) for traceability, no longer listed or revisable.
    delete: delete_cabin,
}

spec_endpoints! {
    collection: Collection::Vessel, what: "vessel", id_doc: "Vessel id",
    location_doc: "URL of the new vessel", tag: "vessels",
    spec: analysis::vessel::VesselSpec, resource: VesselResource, page: VesselPage,
    paths: ("/vessels", "/vessels/{id}", "/vessels/{id}/revisions", "/vessels/{id}/revisions/{revision}"),
    /// Store a new vessel (revision 1).
    create: create_vessel,
    /// List vessels (latest revisions), oldest first, with cursor pagination.
    list: list_vessels,
    /// Get a vessel at its latest revision (archived vessels stay readable).
    get: get_vessel,
    /// List a vessel's revisions: number, time and author (key name, role, organisation).
    revisions: list_vessel_revisions,
    /// Get one revision of a vessel.
    revision: get_vessel_revision,
    /// Replace a vessel's spec: stores a new immutable revision.
    put: put_vessel,
    /// Archive a vessel (kept for traceability).
    delete: delete_vessel,
}

fn parse_revision(s: &str) -> ApiResult<i64> {
    match s.parse::<i64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(ApiError::NotFound(format!(
            "revision `{s}` does not exist (revisions are 1, 2, …)"
        ))),
    }
}

crate::api::shares::share_endpoints! {
    collection: Collection::Vessel, what: "vessel", tag: "vessels",
    paths: ("/vessels/{id}/shares", "/vessels/{id}/shares/{organisation_id}"),
    list: list_vessel_shares, share: share_vessel, unshare: unshare_vessel,
}
