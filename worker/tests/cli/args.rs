//! The `deckvib-worker` binary's command line (and, as a side effect that the end-to-end tests
//! rely on, this test makes `cargo test --workspace` build the binary).

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_deckvib-worker");

#[test]
fn analyze_unknown_kind_is_problem_json_exit_2() {
    let dir = std::env::temp_dir().join(format!("deckvib-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("in.json");
    std::fs::write(&input, "{}").unwrap();
    let out = Command::new(BIN)
        .args(["analyze", "no_such_kind"])
        .arg(&input)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let problem: serde_json::Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(problem["status"], 422);
    assert_eq!(problem["pointer"], "/kind");
    assert!(out.stdout.is_empty());
}

#[test]
fn analyze_missing_file_exits_1() {
    let out = Command::new(BIN)
        .args(["analyze", "modal", "/nonexistent/deckvib-input.json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn worker_help_lists_env_settings() {
    let out = Command::new(BIN).arg("--help").output().unwrap();
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("DECKVIB_DATABASE_URL"), "{help}");
    assert!(help.contains("--lease-ms"), "{help}");
}
