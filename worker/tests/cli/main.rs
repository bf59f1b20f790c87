//! The worker binary from the outside: its arguments, `analyze` and `check`.

mod analyze;
mod args;
mod check;
