// `sqlx::migrate!` embeds the migrations at compile time; rebuild when one is added or changed
// (sqlx's documented build script for embedded migrations). The SQLite migrations are the
// files of `migrations/`, the PostgreSQL ones those of `migrations/postgres/`.
fn main() {
    println!("cargo:rerun-if-changed=../migrations");
    println!("cargo:rerun-if-changed=../migrations/postgres");
}
