//! `deckvib-worker analyze <kind> <input.json | ->`: one analysis without the service.
//! Prints the report JSON on stdout (exit 0); invalid input prints an RFC 9457 problem JSON
//! on stderr (exit 2); an unreadable file or a cancelled run exits 1.

use std::io::Read;

/// Exit codes a pipeline can rely on.
pub const EXIT_OK: u8 = 0;
pub const EXIT_FAILURE: u8 = 1;
pub const EXIT_INVALID_INPUT: u8 = 2;

/// Reads the input (`-` = stdin), runs the analysis, writes report or problem. Returns the exit code.
pub fn analyze(
    kind: &str,
    source: &str,
    out: &mut dyn std::io::Write,
    err: &mut dyn std::io::Write,
) -> u8 {
    let text = if source == "-" {
        let mut s = String::new();
        if let Err(e) = std::io::stdin().read_to_string(&mut s) {
            let _ = writeln!(err, "cannot read stdin: {e}");
            return EXIT_FAILURE;
        }
        s
    } else {
        match std::fs::read_to_string(source) {
            Ok(s) => s,
            Err(e) => {
                let _ = writeln!(err, "cannot read {source}: {e}");
                return EXIT_FAILURE;
            }
        }
    };
    match analyze_text(kind, &text) {
        Ok(report) => {
            let _ = writeln!(out, "{report}");
            EXIT_OK
        }
        Err(problem) => {
            let _ = writeln!(err, "{problem}");
            EXIT_INVALID_INPUT
        }
    }
}

/// The pure part: kind name and input text → report JSON, or a problem JSON.
pub fn analyze_text(kind: &str, text: &str) -> Result<serde_json::Value, serde_json::Value> {
    let kind = analysis::Kind::parse(kind).map_err(|e| e.to_problem_json())?;
    let input: serde_json::Value = serde_json::from_str(text).map_err(|e| {
        analysis::InputError::new("", format!("malformed JSON: {e}")).to_problem_json()
    })?;
    match analysis::run(kind, &input, &analysis::NoControl) {
        Ok(report) => Ok(serde_json::to_value(report).expect("a report always serialises")),
        Err(analysis::AnalysisError::Invalid(e)) => Err(e.to_problem_json()),
        Err(analysis::AnalysisError::Cancelled) => Err(serde_json::json!({
            "type": "about:blank", "title": "Cancelled", "status": 409, "detail": "analysis cancelled"
        })),
    }
}
