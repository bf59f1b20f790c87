// `sqlx::migrate!` embeds the migrations at compile time; rebuild when one is added or changed
// (sqlx's documented build script for embedded migrations).
fn main() {
    println!("cargo:rerun-if-changed=../migrations");
}
