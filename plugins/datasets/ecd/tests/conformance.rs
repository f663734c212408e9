//! The dataset conformance suite, in-process through this crate's rlib, on a stand-in
//! `slider_depth.zip` built from the real sample.

mod common;

use eventlab_plugin_testkit::dataset::{assert_conforms_with, Inputs};

#[test]
fn conformance() {
    let raw = tempfile::tempdir().unwrap();
    common::write_slider_depth_zip(raw.path());
    assert_conforms_with(
        eventlab_dataset_ecd::eventlab_root_module,
        &Inputs::from_raw(raw.path(), "slider_depth"),
    );
}
