//! Every kind of the registry, from its example (`examples/<kind>.json`): it validates, it
//! runs, its report's writer gives the derived JSON byte for byte on one and two threads,
//! the stored text reads back typed, and its plots are valid Vega-Lite. Driven by
//! `Kind::ALL`, so a new kind is covered once its example exists (and fails until then).

use analysis::{Kind, NoControl, Report};
use serde_json::Value;

use crate::plots::assert_plot_ok;

/// The kind's example input, as the CLI and the README use it.
pub(crate) fn example(kind: Kind) -> Value {
    let path = format!(
        "{}/../examples/{}.json",
        env!("CARGO_MANIFEST_DIR"),
        kind.as_str()
    );
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("every kind has an example: {path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn every_kind_has_an_example_that_validates() {
    for kind in Kind::ALL {
        analysis::validate(kind, &example(kind)).unwrap_or_else(|e| panic!("{kind:?}: {e:?}"));
        assert_eq!(Kind::parse(kind.as_str()).unwrap(), kind);
        assert_eq!(serde_json::to_value(kind).unwrap(), kind.as_str());
    }
}

#[test]
fn every_kind_runs_its_example_writes_the_derived_json_and_reads_back() {
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for kind in Kind::ALL {
            let input = example(kind);
            let report = analysis::run(kind, &input, &NoControl)
                .unwrap_or_else(|e| panic!("{kind:?}: {e:?}"));
            assert_eq!(report.kind, kind);
            assert_eq!(report.result.kind(), kind);
            let derived = serde_json::to_string(&report).unwrap();
            let written = pool
                .install(|| analysis::run_json(kind, &input, &NoControl))
                .unwrap();
            assert!(
                written.json == derived,
                "{kind:?} on {threads} thread(s): the written report differs from the derived one"
            );
            assert_eq!(written.input_hash, report.input_hash);
            let back = Report::from_stored(&written.json).unwrap();
            assert_eq!(back.result, report.result, "{kind:?}");
            assert_eq!(back.summary, report.summary);
            assert_eq!(back.warnings, report.warnings);
            assert!(back.plots.is_empty());
            assert!(!report.plots.is_empty(), "{kind:?} has plots");
            if threads == 1 {
                for p in &report.plots {
                    assert_plot_ok(p);
                }
            }
        }
    }
}
