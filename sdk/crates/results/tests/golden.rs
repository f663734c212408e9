//! The record format is a contract: records written today must read in every later
//! version. `golden/record_v1.json` is a schema-1 record as this build writes it; if this
//! test fails after a change, the change altered the format: bump `SCHEMA_VERSION` and keep
//! reading the old file, instead of editing the golden file.

mod common;

use std::path::Path;

use eventlab_results::RunRecord;

const GOLDEN: &str = "tests/golden/record_v1.json";

fn golden_record() -> RunRecord {
    let mut r = common::record(common::identity("golden", 33), 0.75, 11);
    r.artifacts = vec![eventlab_results::Artifact {
        name: "matrix_raw.npy".into(),
        bytes: 176,
        sha256: "ef".repeat(32),
    }];
    r
}

#[test]
fn schema_1_records_read_back_and_are_written_identically() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(GOLDEN);
    let text = std::fs::read_to_string(&path).expect("golden record");
    let read =
        RunRecord::from_json(&text, &path).expect("the schema-1 golden record must stay readable");
    let expected = golden_record();
    // NaN != NaN, so compare through JSON text.
    assert_eq!(read.to_json(), expected.to_json());
    assert_eq!(
        expected.to_json().trim_end(),
        text.trim_end(),
        "the written format changed"
    );
}

#[test]
fn records_of_older_minor_shape_read_with_defaults() {
    // A record with only the required fields (what the first schema-1 writers emitted).
    let path = Path::new("minimal.json");
    let minimal = r#"{
        "schema_version": 1, "run_key": "k", "baseline": "b", "dataset": "d",
        "reference": "r", "query": "q",
        "frames": {"params": {"window_ms": 33}, "label": "w33ms"},
        "metrics": {}, "timings": {},
        "provenance": {"eventlab_version": "0.1.0", "config": null, "config_hash": "",
            "host_name": "h", "started_utc": "", "finished_utc": "",
            "status": {"state": "failed", "error": "boom"}}
    }"#;
    let r = RunRecord::from_json(minimal, path).unwrap();
    assert_eq!(r.identity.variant, None);
    assert_eq!(r.identity.repeat, 0);
    assert!(r.metrics.vpr.is_empty() && r.artifacts.is_empty());
    assert!(!r.provenance.status.is_ok());
    let e = RunRecord::from_json(
        &minimal.replace("\"state\": \"failed\"", "\"state\": \"odd\""),
        path,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("minimal.json") && e.to_string().contains("not a valid run record"),
        "{e}"
    );
}
