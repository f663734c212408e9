//! The dataset conformance suite on a q_low1 stand-in.

mod common;

use eventlab_plugin_testkit::dataset::{assert_conforms_with, Inputs};

#[test]
fn conformance() {
    let raw = tempfile::tempdir().unwrap();
    common::write_sequence(raw.path(), "q_low1", "c_l_qry");
    assert_conforms_with(
        eventlab_dataset_fast_slow::eventlab_root_module,
        &Inputs {
            overrides: serde_json::json!({}),
            raw_root: Some(raw.path().to_path_buf()),
            sequence: Some("q_low1".into()),
        },
    );
}
