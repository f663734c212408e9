//! The dataset conformance suite on an R0_FA0 stand-in.

mod common;

use eventlab_plugin_testkit::dataset::{assert_conforms_with, Inputs};

#[test]
fn conformance() {
    let raw = tempfile::tempdir().unwrap();
    common::write_sequence(raw.path(), "R0_FA0");
    assert_conforms_with(
        eventlab_dataset_nsavp::eventlab_root_module,
        &Inputs::from_raw(raw.path(), "R0_FA0"),
    );
}
