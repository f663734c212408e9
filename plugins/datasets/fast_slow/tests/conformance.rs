//! The dataset conformance suite on a q_low1 stand-in.

mod common;

use eventlab_plugin_testkit::dataset::{assert_conforms_with, Inputs};

#[test]
fn conformance() {
    let raw = tempfile::tempdir().unwrap();
    common::write_sequence(raw.path(), "q_low1", "c_l_qry");
    assert_conforms_with(
        eventlab_dataset_fast_slow::eventlab_root_module,
        &Inputs::from_raw(raw.path(), "q_low1"),
    );
}

/// The same suite on a q_low1 stand-in holding only the archives' AEDAT 2.0 recording.
#[test]
fn conformance_from_an_aedat2_recording() {
    let raw = tempfile::tempdir().unwrap();
    let dir = raw.path().join("q_low1");
    std::fs::create_dir_all(&dir).unwrap();
    let sample = common::davis346_events();
    common::write_events_aedat2(
        &dir.join("c_l_qry.aedat"),
        &common::on_camera_clock(&sample),
    );
    let (t, x, y) = common::odometry_for(&sample);
    common::write_odometry(&dir.join("c_l_qry_odom.parquet"), &t, &x, &y);
    let shift = sample.t[0] - common::AEDAT_T0_US;
    assert_conforms_with(
        eventlab_dataset_fast_slow::eventlab_root_module,
        &Inputs {
            overrides: serde_json::json!({"odometry_time_offset": {"value": -(shift as f64), "unit": "us"}}),
            ..Inputs::from_raw(raw.path(), "q_low1")
        },
    );
}
