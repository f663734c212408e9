//! prepare() on stand-ins of the published layout; the knot track against hand computation.

mod common;

use eventlab_dataset_qcr_event::QcrEvent;
use eventlab_download::loopback::{Behaviour, Server};
use eventlab_download::{fetch, FetchOptions, FileSpec, Progress};
use eventlab_events::{EventReader, LayoutMapping};
use eventlab_groundtruth::TrackPositions;
use eventlab_plugin_api::types::TimeUnitName;
use eventlab_plugin_api::{Dataset, ErrorCode};
use eventlab_plugin_testkit::dataset::prepare_request as request;

#[test]
fn hdf5_in_place_with_offset_in_seconds_and_knot_track() {
    let raw = tempfile::tempdir().unwrap();
    let dir = common::write_sequence(raw.path(), "normal3", "2021-08-19-09-45-28");
    let mut ds = QcrEvent::new(common::params(serde_json::json!({}))).unwrap();
    let p = ds
        .prepare(&request(&dir, &raw.path().join("out"), "normal3"))
        .unwrap();
    assert_eq!(p.events_path, dir.join("2021-08-19-09-45-28.hdf5"));
    let layout: LayoutMapping = serde_json::from_value(p.layout.unwrap()).unwrap();
    let reader = EventReader::open_with(&p.events_path, &layout).unwrap();
    assert_eq!(reader.len(), common::SAMPLE_EVENTS as u64);
    let off = p.start_offset.unwrap();
    assert_eq!((off.value, off.unit), (2.0, TimeUnitName::S));

    let track_ref = p.track.unwrap();
    assert_eq!(track_ref.options["tolerance_route_pct"], 2.0);
    let track = eventlab_groundtruth::read_track_csv(&track_ref.path).unwrap();
    // normal3's knots [0, 6.5, ..., 165] s from the cut (first event + 2 s); each landmark at
    // normal1's constant-speed percentage: 100 * [0, 6, 13, ..., 163] / 163.
    let origin = common::FIRST_EVENT_NS + 2_000_000_000;
    assert_eq!(track.t[0], origin);
    assert_eq!(track.t[1], origin + 6_500_000_000);
    assert_eq!(*track.t.last().unwrap(), origin + 165_000_000_000);
    let TrackPositions::RoutePercent { pct } = &track.pos else {
        panic!("a route-percent track")
    };
    let normal1 = [
        0.0, 6.0, 13.0, 31.0, 58.0, 77.0, 101.5, 124.0, 148.0, 157.7, 163.0,
    ];
    for (got, t) in pct.iter().zip(normal1) {
        assert!(
            (got - 100.0 * t / 163.0).abs() < 1e-9,
            "{got} vs {}",
            100.0 * t / 163.0
        );
    }
}

#[test]
fn a_traverse_without_published_offset_starts_at_the_first_event() {
    let raw = tempfile::tempdir().unwrap();
    let dir = common::write_sequence(raw.path(), "normal2", "2021-08-19-08-28-43");
    let mut ds = QcrEvent::new(common::params(serde_json::json!({}))).unwrap();
    let p = ds
        .prepare(&request(&dir, &raw.path().join("out"), "normal2"))
        .unwrap();
    assert!(p.start_offset.is_none());
    let track = eventlab_groundtruth::read_track_csv(&p.track.unwrap().path).unwrap();
    assert_eq!(track.t[0], common::FIRST_EVENT_NS);
    let d = ds.describe().unwrap();
    let n2 = d.sequences.iter().find(|s| s.name == "normal2").unwrap();
    assert!(n2.notes.iter().any(|n| n.contains("no start offset")));
}

#[test]
fn fetched_over_http_with_eventlab_download_then_prepared() {
    let raw = tempfile::tempdir().unwrap();
    let staged =
        common::write_sequence(&raw.path().join("staged"), "normal1", "2021-08-19-08-25-42");
    let bytes = std::fs::read(staged.join("2021-08-19-08-25-42.hdf5")).unwrap();
    let server = Server::start().unwrap();
    server.route(
        "/hf/2021-08-19-08-25-42.hdf5",
        bytes,
        Behaviour::FailWith {
            status: 503,
            times: 1,
        },
    );
    let mut ds = QcrEvent::new(common::params(
        serde_json::json!({"mirror": server.url("/hf")}),
    ))
    .unwrap();
    let d = ds.describe().unwrap();
    let f = &d
        .sequences
        .iter()
        .find(|s| s.name == "normal1")
        .unwrap()
        .files[0];
    let dir = raw.path().join("fetched/normal1");
    let opts = FetchOptions {
        retries: 2,
        backoff_initial: std::time::Duration::from_millis(5),
        progress: Progress::Off,
        ..FetchOptions::default()
    };
    let spec = FileSpec {
        url: f.url.clone(),
        size: f.size,
        sha256: f.sha256.clone(),
        md5: None,
    };
    assert_eq!(
        fetch(&spec, &dir.join(&f.filename), &opts)
            .unwrap()
            .attempts,
        2
    );
    ds.prepare(&request(&dir, &raw.path().join("out"), "normal1"))
        .unwrap();
}

#[test]
fn bad_inputs_are_clear_errors() {
    let raw = tempfile::tempdir().unwrap();
    let mut ds = QcrEvent::new(common::params(serde_json::json!({}))).unwrap();
    let e = ds
        .prepare(&request(
            &raw.path().join("x"),
            &raw.path().join("o"),
            "fast1",
        ))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::MISSING_INPUT);
    assert!(
        e.hint()
            .unwrap()
            .contains("2022-03-28-12-01-42.hdf5?download=true"),
        "{e}"
    );
    // slow1 is cut at 12 s, but the stand-in lasts 2.36 s.
    let dir = common::write_sequence(raw.path(), "slow1", "2022-03-28-12-03-44");
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "slow1"))
        .unwrap_err();
    assert!(e.message().contains("after the last event"), "{e}");
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "fast9"))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::UNKNOWN_NAME);
    // A reference traverse that does not exist is refused up front.
    let bad = common::params(serde_json::json!({"knot_percents_reference": "nowhere"}));
    assert!(QcrEvent::new(bad).is_err());
}
