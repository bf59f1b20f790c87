//! Sharing vessels and spectra with supplier organisations: the yard decides which excitation
//! a supplier sees. The endpoints are the same for both collections, written once here and
//! instantiated in each collection's module.

/// `GET …/shares`, `PUT` and `DELETE …/shares/{organisation_id}` for one collection.
macro_rules! share_endpoints {
    (
        collection: $collection:expr, what: $what:tt, tag: $tag:tt,
        paths: ($list_path:tt, $item_path:tt),
        list: $list:ident, share: $share:ident, unshare: $unshare:ident $(,)?
    ) => {
        /// List the supplier organisations it is shared with.
        #[utoipa::path(get, path = $list_path, tag = $tag,
            params(("id" = String, Path, description = concat!("Id of the ", $what), format = "uuid")),
            responses(
                (status = 200, description = "The organisations that can read it", body = $crate::views::OrganisationPage),
                (status = 404, description = concat!("No such ", $what), body = $crate::error::Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $list(
            axum::extract::State(st): axum::extract::State<$crate::AppState>,
            axum::extract::Path(id): axum::extract::Path<String>,
        ) -> $crate::error::ApiResult<axum::Json<$crate::views::OrganisationPage>> {
            let orgs = $crate::app::list_shares(&st.store, $collection, &id).await?;
            Ok(axum::Json($crate::views::OrganisationPage::from(orgs)))
        }

        /// Share it with a supplier organisation: its keys can then read it (every revision),
        /// use it in analyses and, for a vessel, see its excitation. Idempotent.
        #[utoipa::path(put, path = $item_path, tag = $tag,
            params(
                ("id" = String, Path, description = concat!("Id of the ", $what), format = "uuid"),
                ("organisation_id" = String, Path, description = "A supplier organisation", format = "uuid"),
            ),
            responses(
                (status = 204, description = "Shared"),
                (status = 404, description = concat!("No such ", $what, " or organisation"), body = $crate::error::Problem, content_type = "application/problem+json"),
                (status = 422, description = "The organisation is the yard, which sees everything already", body = $crate::error::Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $share(
            axum::extract::State(st): axum::extract::State<$crate::AppState>,
            axum::extract::Path((id, org)): axum::extract::Path<(String, String)>,
        ) -> $crate::error::ApiResult<axum::http::StatusCode> {
            $crate::app::set_share(&st.store, $collection, &id, &org, true).await?;
            Ok(axum::http::StatusCode::NO_CONTENT)
        }

        /// Stop sharing it with an organisation: its keys lose access at once (analyses already
        /// run keep their reports). Idempotent.
        #[utoipa::path(delete, path = $item_path, tag = $tag,
            params(
                ("id" = String, Path, description = concat!("Id of the ", $what), format = "uuid"),
                ("organisation_id" = String, Path, description = "A supplier organisation", format = "uuid"),
            ),
            responses(
                (status = 204, description = "No longer shared"),
                (status = 404, description = concat!("No such ", $what, " or organisation"), body = $crate::error::Problem, content_type = "application/problem+json"),
                (status = 422, description = "The organisation is the yard", body = $crate::error::Problem, content_type = "application/problem+json"),
            ))]
        pub async fn $unshare(
            axum::extract::State(st): axum::extract::State<$crate::AppState>,
            axum::extract::Path((id, org)): axum::extract::Path<(String, String)>,
        ) -> $crate::error::ApiResult<axum::http::StatusCode> {
            $crate::app::set_share(&st.store, $collection, &id, &org, false).await?;
            Ok(axum::http::StatusCode::NO_CONTENT)
        }
    };
}
pub(crate) use share_endpoints;
