//! `deckvib-worker analyze`: the offline CLI contract (report on stdout, exit 0; invalid input:
//! problem JSON on stderr, exit 2).

use std::io::Write;
use std::process::{Command, Stdio};

fn analyze(kind: &str, input: &serde_json::Value) -> std::process::Output {
    let mut child = Command::new(deckvib_tests::worker_bin())
        .args(["analyze", kind, "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.to_string().as_bytes())
        .unwrap();
    child.wait_with_output().unwrap()
}

#[test]
fn analyze_prints_the_same_report_as_the_library() {
    let input = serde_json::json!({"cabin": deckvib_tests::cabin(4000.0)});
    let out = analyze("modal", &input);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let direct = analysis::run(analysis::Kind::Modal, &input, &analysis::NoControl).unwrap();
    assert_eq!(report, serde_json::to_value(direct).unwrap());
}

#[test]
fn analyze_invalid_input_is_problem_json_exit_2() {
    let mut cabin = deckvib_tests::cabin(4000.0);
    cabin["mass_kg"] = serde_json::json!(-1.0);
    let out = analyze("modal", &serde_json::json!({ "cabin": cabin }));
    assert_eq!(out.status.code(), Some(2));
    let problem: serde_json::Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(problem["status"], 422);
    assert_eq!(problem["pointer"], "/cabin/mass_kg");
}
