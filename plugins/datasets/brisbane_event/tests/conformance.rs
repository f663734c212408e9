//! The dataset conformance suite on a sunset1 stand-in (HDF5 + NMEA + hot pixels).

mod common;

use eventlab_plugin_testkit::dataset::{assert_conforms_with, Inputs};

#[test]
fn conformance() {
    let raw = tempfile::tempdir().unwrap();
    common::write_sunset1(raw.path());
    assert_conforms_with(
        eventlab_dataset_brisbane_event::eventlab_root_module,
        &Inputs::from_raw(raw.path(), "sunset1"),
    );
}
