//! Who is asking, and whether the route lets them: API keys as Bearer tokens, the role each
//! route needs (one table, [`ROUTES`], read by the middleware and by the OpenAPI document), and
//! the single local engineer of a keyless loopback server.
//!
//! A key is `dvk_<key id, 32 hex>_<secret, 64 hex>`: 256 random bits of secret, of which the
//! store keeps only the SHA-256. A slow password hash (argon2, bcrypt) protects low-entropy
//! secrets against guessing; a 256-bit random secret cannot be guessed, so one SHA-256 is the
//! whole protection a leaked table needs, and it keeps authentication to microseconds. The
//! comparison of digests is constant-time ([`digests_equal`]), so response timing tells an
//! attacker nothing about how much of a guessed secret was right.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};

use axum::extract::{MatchedPath, Request, State};
use axum::http::{header, HeaderValue, Method};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};
use store::{Author, KeyId, KeyRecord, NewKey, Role, Store};
use subtle::ConstantTimeEq;

use crate::error::ApiError;

/// The prefix of every deckvib API key (lets secret scanners recognise a leaked one).
pub const TOKEN_PREFIX: &str = "dvk_";

/// How the server authenticates, decided at start ([`mode_at_start`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Loopback, no keys: a request without a key is the local engineer; a request with one
    /// is that key's (so an admin key works here too).
    Local,
    /// Every request to a protected route needs a valid key.
    Keys,
}

impl Mode {
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Local => "local",
            Mode::Keys => "keys",
        }
    }
}

/// The authentication mode for a server bound to `bind` over `store`: keyless loopback is the
/// single local engineer; keyless on any other address is refused (anyone on the network would
/// be an engineer); with keys, keys are required.
pub async fn mode_at_start(store: &Store, bind: SocketAddr) -> anyhow::Result<Mode> {
    let keys = store.count_active_keys().await?;
    if keys > 0 {
        tracing::info!(
            active_keys = keys,
            "API keys required (Authorization: Bearer …)"
        );
        return Ok(Mode::Keys);
    }
    if !bind.ip().is_loopback() {
        anyhow::bail!(
            "refusing to serve on {bind} without API keys: anyone who can reach it would be an \
             engineer. Create a first admin key with `deckvib-server keys create --role admin \
             --name <who>` (same --database-url), or bind to 127.0.0.1"
        );
    }
    tracing::warn!(
        "no API keys in the database and bound to loopback ({bind}): every request without a key \
         runs as the single local engineer. Create keys with `deckvib-server keys create` and \
         restart to require them"
    );
    Ok(Mode::Local)
}

// ---- keys -------------------------------------------------------------------------------------

/// SHA-256 of a secret, lowercase hex (what the store keeps).
pub fn secret_digest(secret: &str) -> String {
    hex::encode(Sha256::digest(secret.as_bytes()))
}

/// Constant-time equality of two digests (hex text of equal length; a length mismatch is
/// unequal, and length is not secret).
pub fn digests_equal(a: &str, b: &str) -> bool {
    a.len() == b.len() && bool::from(a.as_bytes().ct_eq(b.as_bytes()))
}

/// `(key id, secret)` of a token in the deckvib form, else `None`.
pub fn parse_token(token: &str) -> Option<(KeyId, &str)> {
    let rest = token.strip_prefix(TOKEN_PREFIX)?;
    let (id, secret) = rest.split_once('_')?;
    if id.len() != 32 || secret.len() != 64 || !secret.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    let hyphenated = format!(
        "{}-{}-{}-{}-{}",
        &id[0..8],
        &id[8..12],
        &id[12..16],
        &id[16..20],
        &id[20..32]
    );
    Some((KeyId::parse(&hyphenated)?, secret))
}

/// Stores a new key and returns it with its token, the only time the token exists outside the
/// caller: the store keeps its digest.
pub async fn create_key(store: &Store, key: &NewKey) -> Result<(KeyRecord, String), ApiError> {
    let mut bytes = [0u8; 32];
    getrandom::getrandom(&mut bytes)
        .map_err(|e| ApiError::Internal(anyhow::anyhow!("no randomness for a key: {e}")))?;
    let secret = hex::encode(bytes);
    let rec = store
        .create_key(key, &secret_digest(&secret))
        .await
        .map_err(|e| match e {
            store::StoreError::Invalid(m) => ApiError::invalid("/organisation_id", m),
            other => other.into(),
        })?;
    let token = format!(
        "{TOKEN_PREFIX}{}_{secret}",
        rec.id.to_string().replace('-', "")
    );
    Ok((rec, token))
}

/// A name of a key or an organisation: trimmed, 1–100 characters, no control characters (it is
/// shown in listings and recorded on revisions). `Err` is the rule broken.
pub fn display_name(raw: &str) -> Result<String, &'static str> {
    let n = raw.trim();
    if n.is_empty() || n.chars().count() > 100 || n.chars().any(char::is_control) {
        return Err("must be 1–100 characters without control characters");
    }
    Ok(n.to_string())
}

/// Keys' last-used times are written at most once a minute per key: a write per request
/// would serialise every read of an SQLite server on its one writer.
const TOUCH_EVERY_MS: i64 = 60_000;

/// What [`authorize`] needs of the application state: the store (keys) and the mode.
#[derive(Clone)]
pub struct Gate {
    pub store: Store,
    pub auth: Arc<Auth>,
}

/// The authentication state shared by the requests.
pub struct Auth {
    pub mode: Mode,
    touched: Mutex<HashMap<KeyId, i64>>,
}

impl Auth {
    pub fn new(mode: Mode) -> Auth {
        Auth {
            mode,
            touched: Mutex::default(),
        }
    }

    /// The caller a request's `Authorization` header names: `Ok(None)` without one.
    async fn authenticate(
        &self,
        store: &Store,
        header: Option<&HeaderValue>,
    ) -> Result<Option<Author>, ApiError> {
        let Some(value) = header else {
            return Ok(None);
        };
        let unauthorized = || ApiError::Unauthorized("the API key is not valid".into());
        // Strict: the scheme (case-insensitive, RFC 9110 §11.1), one space, the key, nothing
        // else — so no two readers of the header can take a different key from it.
        let token = value
            .to_str()
            .ok()
            .and_then(|v| {
                let (scheme, token) = v.split_at_checked(7)?;
                scheme.eq_ignore_ascii_case("bearer ").then_some(token)
            })
            .ok_or_else(|| {
                ApiError::Unauthorized("the Authorization header must be `Bearer <API key>`".into())
            })?;
        let (id, secret) = parse_token(token).ok_or_else(unauthorized)?;
        let Some((rec, digest)) = store.key_secret(id).await? else {
            return Err(unauthorized());
        };
        // Compare before looking at revocation, so a revoked key costs the same time.
        if !digests_equal(&secret_digest(secret), &digest) {
            return Err(unauthorized());
        }
        if rec.revoked_at.is_some() {
            return Err(ApiError::Unauthorized(
                "the API key has been revoked".into(),
            ));
        }
        self.touch(store, rec.id);
        Ok(Some(Author::of_key(&rec)))
    }

    fn touch(&self, store: &Store, id: KeyId) {
        let now = store::now_ms();
        let due = match self.touched.lock() {
            Ok(mut m) => {
                let last = m.entry(id).or_insert(i64::MIN);
                let due = now.saturating_sub(*last) >= TOUCH_EVERY_MS;
                if due {
                    *last = now;
                }
                due
            }
            Err(_) => false,
        };
        if due {
            let store = store.clone();
            tokio::spawn(async move {
                if let Err(e) = store.touch_key(id, now).await {
                    tracing::warn!("recording the last use of key {id}: {e}");
                }
            });
        }
    }
}

// ---- the route table --------------------------------------------------------------------------

const ALL: &[Role] = &[Role::Admin, Role::Engineer, Role::Supplier];
const YARD: &[Role] = &[Role::Admin, Role::Engineer];
const ADMIN: &[Role] = &[Role::Admin];
/// No key needed.
const PUBLIC: &[Role] = &[];

/// Every API route and the roles it admits (an empty list: public). Suppliers reach only what
/// their scope shows them within a route they may call (another organisation's id is a 404).
/// A route missing here is refused to everyone (and the contract test fails).
pub const ROUTES: &[(&str, &str, &[Role])] = &[
    ("GET", "/health", PUBLIC),
    ("GET", "/api/v1/me", ALL),
    // cabins: suppliers create and revise their own
    ("GET", "/api/v1/cabins", ALL),
    ("POST", "/api/v1/cabins", ALL),
    ("GET", "/api/v1/cabins/{id}", ALL),
    ("PUT", "/api/v1/cabins/{id}", ALL),
    ("DELETE", "/api/v1/cabins/{id}", ALL),
    ("GET", "/api/v1/cabins/{id}/revisions", ALL),
    ("GET", "/api/v1/cabins/{id}/revisions/{revision}", ALL),
    // vessels: the yard writes, suppliers read what is shared with them
    ("GET", "/api/v1/vessels", ALL),
    ("POST", "/api/v1/vessels", YARD),
    ("GET", "/api/v1/vessels/{id}", ALL),
    ("PUT", "/api/v1/vessels/{id}", YARD),
    ("DELETE", "/api/v1/vessels/{id}", YARD),
    ("GET", "/api/v1/vessels/{id}/revisions", ALL),
    ("GET", "/api/v1/vessels/{id}/revisions/{revision}", ALL),
    ("GET", "/api/v1/vessels/{id}/excitation", ALL),
    ("GET", "/api/v1/vessels/{id}/shares", YARD),
    ("PUT", "/api/v1/vessels/{id}/shares/{organisation_id}", YARD),
    (
        "DELETE",
        "/api/v1/vessels/{id}/shares/{organisation_id}",
        YARD,
    ),
    // spectra: as vessels
    ("GET", "/api/v1/spectra", ALL),
    ("POST", "/api/v1/spectra", YARD),
    ("POST", "/api/v1/spectra/csv", YARD),
    ("PUT", "/api/v1/spectra/{id}/csv", YARD),
    ("GET", "/api/v1/spectra/{id}", ALL),
    ("PUT", "/api/v1/spectra/{id}", YARD),
    ("DELETE", "/api/v1/spectra/{id}", YARD),
    ("GET", "/api/v1/spectra/{id}/revisions", ALL),
    ("GET", "/api/v1/spectra/{id}/revisions/{revision}", ALL),
    ("GET", "/api/v1/spectra/{id}/samples", ALL),
    ("GET", "/api/v1/spectra/{id}/statistics", ALL),
    ("GET", "/api/v1/spectra/{id}/shares", YARD),
    ("PUT", "/api/v1/spectra/{id}/shares/{organisation_id}", YARD),
    (
        "DELETE",
        "/api/v1/spectra/{id}/shares/{organisation_id}",
        YARD,
    ),
    // jobs: everyone runs analyses; a supplier sees its organisation's jobs only
    ("GET", "/api/v1/jobs", ALL),
    ("POST", "/api/v1/jobs", ALL),
    ("GET", "/api/v1/jobs/{id}", ALL),
    ("POST", "/api/v1/jobs/{id}/cancel", ALL),
    ("GET", "/api/v1/jobs/{id}/report", ALL),
    ("GET", "/api/v1/jobs/{id}/report.html", ALL),
    // administration
    ("GET", "/api/v1/organisations", YARD),
    ("POST", "/api/v1/organisations", ADMIN),
    ("GET", "/api/v1/organisations/{id}", YARD),
    ("GET", "/api/v1/keys", ADMIN),
    ("POST", "/api/v1/keys", ADMIN),
    ("GET", "/api/v1/keys/{id}", ADMIN),
    ("DELETE", "/api/v1/keys/{id}", ADMIN),
];

/// The roles `method path` admits (`Some(&[])` = public), `None` for a route not in the table.
pub fn roles_for(method: &str, path: &str) -> Option<&'static [Role]> {
    ROUTES
        .iter()
        .find(|(m, p, _)| *m == method && *p == path)
        .map(|(_, _, r)| *r)
}

fn role_list(roles: &[Role]) -> String {
    roles
        .iter()
        .map(|r| r.as_str())
        .collect::<Vec<_>>()
        .join(" or ")
}

/// The middleware of every routed API request: authenticates, checks the route's roles, and
/// hands the [`Author`] to the handler as an extension. A HEAD is checked as its GET.
pub async fn authorize(State(st): State<Gate>, mut req: Request, next: Next) -> Response {
    let path = req
        .extensions()
        .get::<MatchedPath>()
        .map(|p| p.as_str().to_string())
        .unwrap_or_default();
    let method = if req.method() == Method::HEAD {
        "GET".to_string()
    } else {
        req.method().as_str().to_string()
    };
    let Some(roles) = roles_for(&method, &path) else {
        // A method the route does not take: let the router answer its 405 (with `Allow`).
        // Every handler is a documented operation, and the access test fails for one that is
        // not in the table, so no handled method can come through here.
        if ROUTES.iter().any(|(_, p, _)| *p == path) {
            return next.run(req).await;
        }
        tracing::error!(%method, %path, "route missing from the access table: refused");
        return ApiError::Forbidden("this route is not open to any role".into()).into_response();
    };
    if roles.is_empty() {
        return next.run(req).await;
    }
    let who = match st
        .auth
        .authenticate(&st.store, req.headers().get(header::AUTHORIZATION))
        .await
    {
        Ok(Some(p)) => p,
        Ok(None) if st.auth.mode == Mode::Local => Author::local_engineer(),
        Ok(None) => {
            return ApiError::Unauthorized(
                "this server requires an API key: send `Authorization: Bearer <key>`".into(),
            )
            .into_response()
        }
        Err(e) => return e.into_response(),
    };
    if !roles.contains(&who.role) {
        return ApiError::Forbidden(format!(
            "{method} {path} needs the role {}; this caller is {}",
            role_list(roles),
            who.role.as_str()
        ))
        .into_response();
    }
    req.extensions_mut().insert(who);
    next.run(req).await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_parse_only_in_their_own_form() {
        let id = "0193a0b2c3d47e5f8a9b0c1d2e3f4a5b";
        let secret = "ab".repeat(32);
        let token = format!("dvk_{id}_{secret}");
        let (k, s) = parse_token(&token).unwrap();
        assert_eq!(k.to_string().replace('-', ""), id);
        assert_eq!(s, secret);
        for bad in [
            format!("dvk_{id}_{}", &secret[1..]),
            format!("dvk_{id}x_{secret}"),
            format!("dvk_{}_{secret}", id.to_uppercase()),
            format!("xyz_{id}_{secret}"),
            format!("dvk_{id}_{}zz", &secret[2..]),
            "dvk_".into(),
            String::new(),
        ] {
            assert!(parse_token(&bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn digests_compare_equal_only_when_equal() {
        let d = secret_digest("s");
        assert!(digests_equal(&d, &secret_digest("s")));
        assert!(!digests_equal(&d, &secret_digest("t")));
        // A difference in the first and in the last character both fail (the comparison
        // looks at every byte: `ct_eq` has no early exit).
        let mut first = d.clone().into_bytes();
        first[0] ^= 1;
        let mut last = d.clone().into_bytes();
        last[63] ^= 1;
        assert!(!digests_equal(&d, std::str::from_utf8(&first).unwrap()));
        assert!(!digests_equal(&d, std::str::from_utf8(&last).unwrap()));
        assert!(!digests_equal(&d, &d[..63]));
        assert_eq!(
            secret_digest("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad",
            "FIPS 180-2 test vector"
        );
    }

    #[test]
    fn every_route_names_known_roles_once() {
        let mut seen = std::collections::HashSet::new();
        for (m, p, _) in ROUTES {
            assert!(seen.insert((m, p)), "{m} {p} twice");
        }
        assert_eq!(roles_for("GET", "/health"), Some(PUBLIC));
        assert_eq!(roles_for("POST", "/api/v1/keys"), Some(ADMIN));
        assert_eq!(roles_for("GET", "/nope"), None);
    }
}
