//! The dataset conformance suite on a normal1 stand-in.

mod common;

use eventlab_plugin_testkit::dataset::{assert_conforms_with, Inputs};

#[test]
fn conformance() {
    let raw = tempfile::tempdir().unwrap();
    common::write_sequence(raw.path(), "normal1", "2021-08-19-08-25-42");
    assert_conforms_with(
        eventlab_dataset_qcr_event::eventlab_root_module,
        &Inputs::from_raw(raw.path(), "normal1"),
    );
}
