//! Access control, the store side: organisations (the yard and its suppliers), API keys
//! (the server hashes the secrets; the store keeps the hash and the key's role, organisation
//! and use) and the shares of specs with suppliers. Which rows a request sees is the
//! [`Scope`](crate::Scope) parameter of the spec and job statements.
//!
//! Split by concern: `organisations.rs`, `keys.rs`, `shares.rs`, and the tests in `tests.rs`.

mod keys;
mod organisations;
mod shares;
#[cfg(test)]
mod tests;

/// Why [`Store::set_share`](crate::Store::set_share) refused: told apart so that the server can answer 404 for an
/// unknown organisation or spec and 422 for the yard.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShareRefused {
    /// No organisation has the id.
    NoOrganisation,
    /// The organisation is the yard, which reads every spec anyway.
    Yard,
    /// No vessel or spectrum (of the collection named) has the id.
    NoSpec,
}
