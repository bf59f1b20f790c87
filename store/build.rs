//! Embeds the migrations: lists the files of `migrations/` (SQLite) and `migrations/postgres/`
//! into `$OUT_DIR/migrations.rs` as `(file name, include_str!)` pairs, which `db.rs` turns
//! into sqlx `Migrator`s exactly as `sqlx::migrate!` would (same versions, descriptions and
//! checksums: a test compares them with sqlx's own resolver over the folders).
//!
//! Why not `sqlx::migrate!`: it is sqlx's only macro this crate used, and the `macros`
//! feature compiles sqlx's whole PostgreSQL and SQLite drivers a second time for the host
//! (the proc-macro side), about a tenth of a fresh test build.

use std::fmt::Write as _;
use std::path::Path;

fn list(dir: &Path) -> String {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|e| e.expect("a directory entry").path())
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "sql"))
        .collect();
    files.sort();
    let mut out = String::from("&[\n");
    for p in files {
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        let abs = p.canonicalize().expect("a migration file's path");
        writeln!(
            out,
            "    ({name:?}, include_str!({:?})),",
            abs.display().to_string()
        )
        .unwrap();
    }
    out.push(']');
    out
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("migrations");
    println!("cargo:rerun-if-changed={}", root.display());
    println!("cargo:rerun-if-changed={}", root.join("postgres").display());
    let code = format!(
        "/// SQLite migrations: `(file name, SQL)`, sorted by name.\n\
         pub(crate) const SQLITE: &[(&str, &str)] = {};\n\
         /// PostgreSQL migrations: `(file name, SQL)`, sorted by name.\n\
         pub(crate) const POSTGRES: &[(&str, &str)] = {};\n",
        list(&root),
        list(&root.join("postgres")),
    );
    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).join("migrations.rs");
    std::fs::write(out, code).expect("writing migrations.rs");
}
