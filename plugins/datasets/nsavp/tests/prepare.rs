//! prepare() on stand-ins of NSAVP's published layout; ENU against an independent distance.

mod common;

use eventlab_dataset_nsavp::Nsavp;
use eventlab_download::loopback::{Behaviour, Server};
use eventlab_download::{fetch, FetchOptions, FileSpec, Progress};
use eventlab_events::{EventReader, LayoutMapping};
use eventlab_groundtruth::{MetricFrame, TrackPositions};
use eventlab_plugin_api::types::TimeUnitName;
use eventlab_plugin_api::{Dataset, ErrorCode};
use eventlab_plugin_testkit::dataset::prepare_request as request;

#[test]
fn events_in_place_and_ecef_poses_as_local_enu() {
    let raw = tempfile::tempdir().unwrap();
    let dir = common::write_sequence(raw.path(), "R0_RN0");
    let mut ds = Nsavp::new(common::params(serde_json::json!({}))).unwrap();
    let p = ds
        .prepare(&request(&dir, &raw.path().join("out"), "R0_RN0"))
        .unwrap();
    assert_eq!(p.events_path, dir.join("R0_RN0_dvxplorer_left.h5"));
    assert_eq!((p.time_unit, p.sensor), (TimeUnitName::Ns, [640, 480]));
    let layout: LayoutMapping = serde_json::from_value(p.layout.unwrap()).unwrap();
    let reader = EventReader::open_with(&p.events_path, &layout).unwrap();
    assert_eq!(reader.len(), common::SAMPLE_EVENTS as u64);
    assert_eq!(reader.t_range().unwrap().0, common::FIRST_EVENT_NS);

    let track = eventlab_groundtruth::read_track_csv(&p.track.unwrap().path).unwrap();
    assert_eq!(track.len(), 120);
    assert_eq!(
        track.t[0],
        common::FIRST_EVENT_NS,
        "same TAI clock, no offset"
    );
    let TrackPositions::Metric { frame, x, y, z } = &track.pos else {
        panic!("a metric track")
    };
    assert!(matches!(frame, MetricFrame::Enu { .. }), "{frame:?}");
    // ENU around the first pose (the geodetic round trip leaves nanometres).
    assert!(
        x[0].abs() < 1e-6 && y[0].abs() < 1e-6 && z[0].abs() < 1e-6,
        "{} {} {}",
        x[0],
        y[0],
        z[0]
    );
    // A rotation keeps lengths: the ENU end point is as far as the ECEF chord.
    let chord = (0..3)
        .map(|k| (common::END_ECEF[k] - common::START_ECEF[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    let n = x.len() - 1;
    let enu = (x[n] * x[n] + y[n] * y[n] + z[n] * z[n]).sqrt();
    assert!((enu - chord).abs() < 1e-3, "{enu} vs {chord}");
    // The drive goes east (ECEF x grows at longitude -83.8°): east is positive.
    assert!(x[n] > 5000.0, "{}", x[n]);
}

#[test]
fn fetched_over_http_with_eventlab_download_then_prepared() {
    let raw = tempfile::tempdir().unwrap();
    let staged = common::write_sequence(&raw.path().join("staged"), "R0_FA0");
    let server = Server::start().unwrap();
    for name in ["R0_FA0_dvxplorer_left.h5", "R0_FA0_applanix.h5"] {
        let after = 10_000;
        server.route(
            &format!("/dl/{name}"),
            std::fs::read(staged.join(name)).unwrap(),
            Behaviour::DropAfter { after, times: 1 },
        );
    }
    let mut ds = Nsavp::new(common::params(
        serde_json::json!({"mirror": server.url("/dl")}),
    ))
    .unwrap();
    let d = ds.describe().unwrap();
    let s = d.sequences.iter().find(|s| s.name == "R0_FA0").unwrap();
    let dir = raw.path().join("fetched/R0_FA0");
    let opts = FetchOptions {
        retries: 2,
        backoff_initial: std::time::Duration::from_millis(5),
        progress: Progress::Off,
        ..FetchOptions::default()
    };
    for f in &s.files {
        let spec = FileSpec {
            url: f.url.clone(),
            size: f.size,
            sha256: f.sha256.clone(),
            md5: None,
        };
        let r = fetch(&spec, &dir.join(&f.filename), &opts).unwrap();
        assert!(r.resumed, "the second attempt continues the cut transfer");
    }
    ds.prepare(&request(&dir, &raw.path().join("out"), "R0_FA0"))
        .unwrap();
}

#[test]
fn missing_and_damaged_files_are_clear_errors() {
    let raw = tempfile::tempdir().unwrap();
    let mut ds = Nsavp::new(common::params(serde_json::json!({}))).unwrap();
    let e = ds
        .prepare(&request(
            &raw.path().join("x"),
            &raw.path().join("o"),
            "R0_FS0",
        ))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::MISSING_INPUT);
    assert!(
        e.hint()
            .unwrap()
            .contains("https://deepblue.lib.umich.edu/data/downloads/m900nv28c"),
        "{e}"
    );
    let dir = common::write_sequence(raw.path(), "R0_FS0");
    std::fs::write(dir.join("R0_FS0_applanix.h5"), b"not hdf5").unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "R0_FS0"))
        .unwrap_err();
    assert!(e.message().contains("R0_FS0_applanix.h5"), "{e}");
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "R9_XX0"))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::UNKNOWN_NAME);
}
