//! prepare() on stand-ins of the published layout.

mod common;

use eventlab_core::{EventChunk, EventSource, MemorySource, SensorSize, TimeUnit};
use eventlab_dataset_brisbane_event::BrisbaneEvent;
use eventlab_download::loopback::{Behaviour, Server};
use eventlab_download::{fetch, FetchOptions, FileSpec, Progress};
use eventlab_events::{EventReader, LayoutMapping};
use eventlab_plugin_api::types::TimeUnitName;
use eventlab_plugin_api::{Dataset, ErrorCode};
use eventlab_plugin_testkit::dataset::prepare_request as request;

fn count(reader: &mut EventReader) -> (usize, i64) {
    let mut chunk = EventChunk::default();
    let (mut n, mut first) = (0, None);
    while reader.next_chunk(&mut chunk, 1 << 16).unwrap() {
        first.get_or_insert(chunk.t[0]);
        n += chunk.len();
    }
    (n, first.unwrap())
}

#[test]
fn hdf5_is_read_in_place_with_video_offset_and_gps_track() {
    let raw = tempfile::tempdir().unwrap();
    let dir = common::write_sunset1(raw.path());
    let mut ds = BrisbaneEvent::new(common::params(serde_json::json!({}))).unwrap();
    let p = ds
        .prepare(&request(&dir, &raw.path().join("out"), "sunset1"))
        .unwrap();
    assert_eq!(
        p.events_path,
        dir.join("dvs_vpr_2020-04-21-17-03-03.hdf5"),
        "read in place"
    );
    assert_eq!(p.time_unit, TimeUnitName::Ns);
    let layout: LayoutMapping =
        serde_json::from_value(p.layout.clone().expect("a declared layout")).unwrap();
    let mut reader = EventReader::open_with(&p.events_path, &layout).unwrap();
    assert_eq!(
        count(&mut reader),
        (common::SAMPLE_EVENTS, common::FIRST_EVENT_NS)
    );
    // The video (and the first GPS fix) begins one second after the first event.
    let off = p.start_offset.unwrap();
    assert_eq!((off.value, off.unit), (1e9, TimeUnitName::Ns));
    let track_ref = p.track.unwrap();
    assert_eq!(track_ref.options["nmea"]["rmc"], 30);
    assert_eq!(track_ref.options["nmea"]["bad_checksum"], 0);
    let track = eventlab_groundtruth::read_track_csv(&track_ref.path).unwrap();
    assert_eq!(track.time_unit, TimeUnit::Ns);
    assert_eq!(track.len(), 30);
    assert_eq!(track.t[0], common::SUNSET1_VIDEO_NS);
    assert_eq!(
        track.t[29] - track.t[0],
        29_000_000_000,
        "NMEA time differences are kept"
    );
    assert_eq!(
        p.hot_pixels_path.unwrap(),
        dir.join("dvs_vpr_2020-04-21-17-03-03_hot_pixels.txt")
    );
}

#[test]
fn a_zenodo_bag_is_converted_to_the_standard_file() {
    let raw = tempfile::tempdir().unwrap();
    let dir = raw.path().join("sunset1");
    std::fs::create_dir_all(&dir).unwrap();
    let events = common::davis346_events();
    let mut src = MemorySource::new(events, TimeUnit::Ns, Some(SensorSize::new(346, 260)));
    eventlab_formats::write_events_bag(
        &mut src,
        &dir.join("dvs_vpr_2020-04-21-17-03-03.bag"),
        &Default::default(),
    )
    .unwrap();
    std::fs::write(
        dir.join("20200421_170039-sunset1_concat.nmea"),
        common::nmea_log(5),
    )
    .unwrap();
    let mut ds = BrisbaneEvent::new(common::params(serde_json::json!({}))).unwrap();
    let p = ds
        .prepare(&request(&dir, &raw.path().join("out"), "sunset1"))
        .unwrap();
    assert!(p.layout.is_none());
    assert_eq!(p.events_path, raw.path().join("out/events.h5"));
    let mut reader = EventReader::open(&p.events_path).unwrap();
    assert_eq!(
        count(&mut reader),
        (common::SAMPLE_EVENTS, common::FIRST_EVENT_NS)
    );
    assert!(p.hot_pixels_path.is_none());
}

#[test]
fn fetched_over_http_with_eventlab_download_then_prepared() {
    let raw = tempfile::tempdir().unwrap();
    let staged = common::write_sunset1(&raw.path().join("staged"));
    let server = Server::start().unwrap();
    for entry in std::fs::read_dir(&staged).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        server.route(
            &format!("/m/{name}"),
            std::fs::read(&path).unwrap(),
            Behaviour::IgnoreRange,
        );
    }
    let mut ds = BrisbaneEvent::new(common::params(
        serde_json::json!({"mirror": server.url("/m")}),
    ))
    .unwrap();
    let d = ds.describe().unwrap();
    let s = d.sequences.iter().find(|s| s.name == "sunset1").unwrap();
    assert_eq!(s.files.len(), 3);
    let dir = raw.path().join("fetched/sunset1");
    let opts = FetchOptions {
        retries: 1,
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
        fetch(&spec, &dir.join(&f.filename), &opts).unwrap();
    }
    let p = ds
        .prepare(&request(&dir, &raw.path().join("out"), "sunset1"))
        .unwrap();
    assert!(p.track.is_some());
}

#[test]
fn wrong_layout_and_missing_files_are_clear_errors() {
    let raw = tempfile::tempdir().unwrap();
    let dir = raw.path().join("sunset1");
    std::fs::create_dir_all(&dir).unwrap();
    let mut ds = BrisbaneEvent::new(common::params(serde_json::json!({}))).unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "sunset1"))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::MISSING_INPUT);
    assert!(
        e.hint()
            .unwrap()
            .contains("dvs_vpr_2020-04-21-17-03-03.hdf5?download=true"),
        "{e}"
    );

    // An HDF5 without an events group.
    let f = hdf5::File::create(dir.join("dvs_vpr_2020-04-21-17-03-03.hdf5")).unwrap();
    f.new_dataset_builder()
        .with_data(&[1u8, 2, 3])
        .create("junk")
        .unwrap();
    drop(f);
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "sunset1"))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::BAD_DATA);
    assert!(e.message().contains("declared layout"), "{e}");
    assert!(e.hint().unwrap().contains("events_layout"), "{e}");

    // Events whose clock is not the bag's: the video would begin after the last event.
    let mut ev = common::davis346_events();
    for t in &mut ev.t {
        *t -= 1_000_000_000_000;
    }
    std::fs::remove_file(dir.join("dvs_vpr_2020-04-21-17-03-03.hdf5")).unwrap();
    common::write_events_hdf5(&dir.join("dvs_vpr_2020-04-21-17-03-03.hdf5"), &ev);
    std::fs::write(
        dir.join("20200421_170039-sunset1_concat.nmea"),
        common::nmea_log(3),
    )
    .unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "sunset1"))
        .unwrap_err();
    assert!(e.message().contains("after the last event"), "{e}");

    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "sunset9"))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::UNKNOWN_NAME);
}

#[test]
fn describe_lists_six_traverses_with_zenodo_gps() {
    let ds = BrisbaneEvent::new(common::params(serde_json::json!({}))).unwrap();
    let d = ds.describe().unwrap();
    assert_eq!(d.sensor, [346, 260]);
    let names: Vec<&str> = d.sequences.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        names,
        ["daytime", "morning", "night", "sunrise", "sunset1", "sunset2"]
    );
    let night = d.sequences.iter().find(|s| s.name == "night").unwrap();
    let gps = night.files.iter().find(|f| f.role == "positions").unwrap();
    assert_eq!(
        gps.url,
        "https://zenodo.org/records/4302805/files/20200427_181204-night_concat.nmea?download=1"
    );
    assert_eq!(gps.md5.as_deref(), Some("441e6673e0dfc8746f76cd646c4aba8d"));
}
