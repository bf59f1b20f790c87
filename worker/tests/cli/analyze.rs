//! `deckvib-worker analyze`: the offline path a pipeline uses. Report JSON on stdout and exit
//! 0; invalid input: problem JSON on stderr and exit 2.

use std::io::Write;
use std::process::{Command, Stdio};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_deckvib-worker"))
}

fn example() -> String {
    format!("{}/../examples/modal.json", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn modal_report_equals_the_library_call() {
    let out = bin()
        .args(["analyze", "modal", &example()])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let input: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example()).unwrap()).unwrap();
    let direct = analysis::run(analysis::Kind::Modal, &input, &analysis::NoControl).unwrap();
    assert_eq!(report, serde_json::to_value(direct).unwrap());
    assert_eq!(report["kind"], "modal");
    assert_eq!(report["result"]["modes"].as_array().unwrap().len(), 6);
}

#[test]
fn transmissibility_from_stdin() {
    let mut input: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example()).unwrap()).unwrap();
    input["frequencies_hz"] = serde_json::json!({"start": 0.5, "stop": 30.0, "points": 50});
    let mut child = bin()
        .args(["analyze", "transmissibility", "-"])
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
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        report["result"]["frequencies_hz"].as_array().unwrap().len(),
        50
    );
}

#[test]
fn invalid_input_exits_2_with_a_problem_naming_the_field() {
    let mut input: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(example()).unwrap()).unwrap();
    input["cabin"]["mass_kg"] = serde_json::json!(-4000);
    let dir = std::env::temp_dir().join(format!("deckvib-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.json");
    std::fs::write(&path, input.to_string()).unwrap();
    let out = bin()
        .args(["analyze", "modal", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let problem: serde_json::Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(problem["status"], 422);
    assert_eq!(problem["errors"][0]["pointer"], "/cabin/mass_kg");

    let out = bin()
        .args(["analyze", "eigenmodes", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let problem: serde_json::Value = serde_json::from_slice(&out.stderr).unwrap();
    assert_eq!(problem["errors"][0]["pointer"], "/kind");

    std::fs::write(&path, "{not json").unwrap();
    let out = bin()
        .args(["analyze", "modal", path.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
