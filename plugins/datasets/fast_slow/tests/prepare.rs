//! prepare() on stand-ins of the published layout.

mod common;

use eventlab_dataset_fast_slow::FastSlow;
use eventlab_download::loopback::{Behaviour, Server};
use eventlab_download::{fetch, FetchOptions, FileSpec, Progress};
use eventlab_events::{EventReader, LayoutMapping};
use eventlab_groundtruth::TrackPositions;
use eventlab_plugin_api::types::{PrepareRequest, TimeUnitName};
use eventlab_plugin_api::{Dataset, ErrorCode};
use eventlab_plugin_testkit::dataset::prepare_request as request;

/// Prepares `req` again and checks that the converted `events` file was reused, not
/// rewritten (its modification time is unchanged).
fn assert_reused(ds: &mut FastSlow, req: &PrepareRequest, events: &std::path::Path) {
    let modified = || std::fs::metadata(events).unwrap().modified().unwrap();
    let before = modified();
    ds.prepare(req).unwrap();
    assert_eq!(
        modified(),
        before,
        "{} was converted again",
        events.display()
    );
}

#[test]
fn each_brightness_has_its_own_file() {
    let ds = FastSlow::new(common::params(serde_json::json!({}))).unwrap();
    let d = ds.describe().unwrap();
    assert_eq!(d.sequences.len(), 30);
    let url = |name: &str| {
        d.sequences.iter().find(|s| s.name == name).unwrap().files[0]
            .url
            .clone()
    };
    let base = "https://huggingface.co/datasets/QVPR/QCR-Fast-Slow-Event-Dataset-Raw-Parquets/resolve/main/main_experiments/Fast_Slow";
    assert_eq!(url("q_high1"), format!("{base}/1/dvs/h5/c_h_qry.hdf5"));
    assert_eq!(url("q_med1"), format!("{base}/1/dvs/h5/c_m_qry.hdf5"));
    assert_eq!(url("r_low3"), format!("{base}/3/dvs/h5/c_l_ref.hdf5"));
    let mut all: Vec<String> = d.sequences.iter().map(|s| s.files[0].url.clone()).collect();
    all.sort();
    all.dedup();
    assert_eq!(all.len(), 30, "no two sequences share a file");
    // Pointing two sequences at one file (the original's bug) is refused.
    let dup = serde_json::json!({"sequences": {
        "q_high1": {"iteration": 1, "brightness": "h", "role": "qry", "start_offset": null},
        "q_low1": {"iteration": 1, "brightness": "h", "role": "qry", "start_offset": null}}});
    let e = FastSlow::new(common::params(dup)).err().unwrap();
    assert!(e.message().contains("same file"), "{e}");
}

#[test]
fn hdf5_in_place_and_odometry_on_the_event_clock() {
    let raw = tempfile::tempdir().unwrap();
    let dir = common::write_sequence(raw.path(), "r_med2", "c_m_ref");
    let mut ds = FastSlow::new(common::params(serde_json::json!({}))).unwrap();
    let p = ds
        .prepare(&request(&dir, &raw.path().join("out"), "r_med2"))
        .unwrap();
    assert_eq!(p.events_path, dir.join("c_m_ref.hdf5"));
    assert_eq!(p.time_unit, TimeUnitName::Us);
    let layout: LayoutMapping = serde_json::from_value(p.layout.unwrap()).unwrap();
    let reader = EventReader::open_with(&p.events_path, &layout).unwrap();
    assert_eq!(reader.len(), common::SAMPLE_EVENTS as u64);
    let e0 = reader.t_range().unwrap().0;
    let track_ref = p.track.unwrap();
    assert_eq!(track_ref.options["dropped_repeated_times"], 1);
    let track = eventlab_groundtruth::read_track_csv(&track_ref.path).unwrap();
    assert_eq!(track.len(), 24);
    let (t0_s, _, _) = common::odometry_for(&common::davis346_events());
    assert_eq!(track.t[0], (t0_s[0] * 1e6).round() as i64);
    assert!(
        (track.t[0] - e0).abs() <= 1,
        "the first pose is at the first event"
    );
    let TrackPositions::Metric { x, y, .. } = &track.pos else {
        panic!("metric")
    };
    assert_eq!((x[1], y[1]), (0.05, 1.5));
}

#[test]
fn odometry_on_another_clock_is_refused_with_a_hint() {
    let raw = tempfile::tempdir().unwrap();
    let dir = common::write_sequence(raw.path(), "q_high1", "c_h_qry");
    let (t, x, y) = common::odometry_for(&common::davis346_events());
    let t: Vec<f64> = t.iter().map(|t| t - 1e6).collect();
    common::write_odometry(&dir.join("c_h_qry_odom.parquet"), &t, &x, &y);
    let mut ds = FastSlow::new(common::params(serde_json::json!({}))).unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("out"), "q_high1"))
        .unwrap_err();
    assert!(e.message().contains("not on one clock"), "{e}");
    // The stated offset fixes it.
    let mut ds = FastSlow::new(common::params(
        serde_json::json!({"odometry_time_offset": {"value": 1e6, "unit": "s"}}),
    ))
    .unwrap();
    ds.prepare(&request(&dir, &raw.path().join("out"), "q_high1"))
        .unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("out"), "x_high1"))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::UNKNOWN_NAME);
    std::fs::write(dir.join("c_h_qry_odom.parquet"), b"PAR1 not really").unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("out"), "q_high1"))
        .unwrap_err();
    assert!(e.message().contains("c_h_qry_odom.parquet"), "{e}");
}

#[test]
fn fetched_over_http_with_eventlab_download_then_prepared() {
    let raw = tempfile::tempdir().unwrap();
    let staged = common::write_sequence(&raw.path().join("staged"), "q_low1", "c_l_qry");
    let server = Server::start().unwrap();
    for name in ["c_l_qry.hdf5", "c_l_qry_odom.parquet"] {
        server.route(
            &format!("/m/{name}"),
            std::fs::read(staged.join(name)).unwrap(),
            Behaviour::Normal,
        );
    }
    let mut ds = FastSlow::new(common::params(
        serde_json::json!({"mirror": server.url("/m")}),
    ))
    .unwrap();
    let d = ds.describe().unwrap();
    let s = d.sequences.iter().find(|s| s.name == "q_low1").unwrap();
    let dir = raw.path().join("fetched/q_low1");
    let opts = FetchOptions {
        retries: 1,
        progress: Progress::Off,
        ..FetchOptions::default()
    };
    for f in &s.files {
        fetch(
            &FileSpec {
                url: f.url.clone(),
                ..Default::default()
            },
            &dir.join(&f.filename),
            &opts,
        )
        .unwrap();
    }
    ds.prepare(&request(&dir, &raw.path().join("out"), "q_low1"))
        .unwrap();
}

#[test]
fn a_parquet_event_table_is_converted_and_reused() {
    let raw = tempfile::tempdir().unwrap();
    let dir = raw.path().join("q_med4");
    std::fs::create_dir_all(&dir).unwrap();
    let ev = common::davis346_events();
    common::write_events_parquet(&dir.join("c_m_qry_events.parquet"), &ev);
    let (t, x, y) = common::odometry_for(&ev);
    common::write_odometry(&dir.join("c_m_qry_odom.parquet"), &t, &x, &y);
    let mut ds = FastSlow::new(common::params(serde_json::json!({}))).unwrap();
    let out = raw.path().join("out");
    let p = ds.prepare(&request(&dir, &out, "q_med4")).unwrap();
    assert!(p.layout.is_none(), "the standard layout");
    assert_eq!(p.events_path, out.join("events.h5"));
    let mut reader = EventReader::open(&p.events_path).unwrap();
    assert_eq!(reader.len(), common::SAMPLE_EVENTS as u64);
    let all = reader.read_range(0..reader.len()).unwrap();
    assert_eq!(
        (all.t, all.x, all.y, all.p),
        (ev.t.clone(), ev.x.clone(), ev.y.clone(), ev.p.clone())
    );
    // A second prepare reuses the conversion (same bytes, same modification time).
    assert_reused(&mut ds, &request(&dir, &out, "q_med4"), &p.events_path);
}

/// The original archives' AEDAT 2.0 recording, in the published name `c_<b>_<role>.aedat`,
/// fetched over loopback like the other stand-ins, then converted.
#[test]
fn an_aedat2_recording_is_converted_on_the_camera_clock_and_reused() {
    let raw = tempfile::tempdir().unwrap();
    let staged = raw.path().join("staged");
    std::fs::create_dir_all(&staged).unwrap();
    let sample = common::davis346_events();
    let ev = common::on_camera_clock(&sample);
    common::write_events_aedat2(&staged.join("c_h_ref.aedat"), &ev);
    // The odometry stays on ROS time (the sample's absolute clock), as in the bag.
    let (t, x, y) = common::odometry_for(&sample);
    common::write_odometry(&staged.join("c_h_ref_odom.parquet"), &t, &x, &y);
    let server = Server::start().unwrap();
    for name in ["c_h_ref.aedat", "c_h_ref_odom.parquet"] {
        server.route(
            &format!("/m/{name}"),
            std::fs::read(staged.join(name)).unwrap(),
            Behaviour::Normal,
        );
    }
    let dir = raw.path().join("r_high3");
    let opts = FetchOptions {
        retries: 1,
        progress: Progress::Off,
        ..FetchOptions::default()
    };
    for name in ["c_h_ref.aedat", "c_h_ref_odom.parquet"] {
        let spec = FileSpec {
            url: server.url(&format!("/m/{name}")),
            ..Default::default()
        };
        fetch(&spec, &dir.join(name), &opts).unwrap();
    }
    let out = raw.path().join("out");
    let shift = sample.t[0] - common::AEDAT_T0_US;

    // The camera clock is not the odometry's: refused with the hint, not silently misaligned.
    let mut ds = FastSlow::new(common::params(serde_json::json!({}))).unwrap();
    let e = ds.prepare(&request(&dir, &out, "r_high3")).unwrap_err();
    assert!(e.message().contains("not on one clock"), "{e}");
    assert!(format!("{e:?}").contains("camera"), "{e:?}");

    // With the offset stated, it prepares: every DVS event back, APS/IMU words dropped.
    let offset =
        serde_json::json!({"odometry_time_offset": {"value": -(shift as f64), "unit": "us"}});
    let mut ds = FastSlow::new(common::params(offset)).unwrap();
    let p = ds.prepare(&request(&dir, &out, "r_high3")).unwrap();
    assert!(p.layout.is_none(), "the standard layout");
    assert_eq!(p.events_path, out.join("events.h5"));
    assert_eq!(p.time_unit, TimeUnitName::Us);
    let mut reader = EventReader::open(&p.events_path).unwrap();
    assert_eq!(reader.len(), common::SAMPLE_EVENTS as u64);
    assert_eq!(
        reader.t_range(),
        Some((common::AEDAT_T0_US, *ev.t.last().unwrap()))
    );
    let all = reader.read_range(0..reader.len()).unwrap();
    assert_eq!(
        (all.t, all.x, all.y, all.p),
        (
            ev.t.clone(),
            sample.x.clone(),
            sample.y.clone(),
            sample.p.clone()
        ),
        "same pixels and polarities as the sample, times on the camera clock"
    );
    let track = eventlab_groundtruth::read_track_csv(&p.track.unwrap().path).unwrap();
    assert!(
        (track.t[0] - common::AEDAT_T0_US).abs() <= 1,
        "{}",
        track.t[0]
    );

    // Reused while the source is unchanged; a replaced source converts again.
    assert_reused(&mut ds, &request(&dir, &out, "r_high3"), &p.events_path);
    let half = ev.slice(0..ev.len() / 2);
    common::write_events_aedat2(&dir.join("c_h_ref.aedat"), &half);
    ds.prepare(&request(&dir, &out, "r_high3")).unwrap();
    assert_eq!(
        EventReader::open(&p.events_path).unwrap().len(),
        half.len() as u64
    );
}

#[test]
fn a_damaged_or_foreign_aedat2_recording_is_refused_clearly() {
    let raw = tempfile::tempdir().unwrap();
    let dir = raw.path().join("q_low2");
    std::fs::create_dir_all(&dir).unwrap();
    let ev = common::on_camera_clock(&common::davis346_events().slice(0..1000));
    let path = dir.join("c_l_qry.aedat");
    common::write_events_aedat2(&path, &ev);
    let mut bytes = std::fs::read(&path).unwrap();
    bytes.truncate(bytes.len() - 2);
    std::fs::write(&path, &bytes).unwrap();
    let (t, x, y) = common::odometry_for(&ev);
    common::write_odometry(&dir.join("c_l_qry_odom.parquet"), &t, &x, &y);
    let out = raw.path().join("out");
    let mut ds = FastSlow::new(common::params(serde_json::json!({}))).unwrap();
    let e = ds.prepare(&request(&dir, &out, "q_low2")).unwrap_err();
    assert_eq!(e.code, ErrorCode::BAD_DATA, "{e}");
    let last = bytes.len() as u64 - 6;
    assert!(
        e.message().contains("c_l_qry.aedat")
            && e.message().contains(&format!("byte offset {last}")),
        "{e}"
    );
    assert!(
        !out.join("events.h5").exists(),
        "nothing left under the final name"
    );
    // A recording of another chip is not decoded as a DAVIS346.
    std::fs::write(
        &path,
        b"#!AER-DAT2.0\r\n# AEChip: ch.unizh.ini.jaer.chip.retina.DVS128\r\n\0\0\0\0\0\0\0\x01",
    )
    .unwrap();
    let e = ds.prepare(&request(&dir, &out, "q_low2")).unwrap_err();
    assert!(e.message().contains("DVS128"), "{e}");
    // Nothing at all: the error lists what was looked for.
    std::fs::remove_file(&path).unwrap();
    let e = ds.prepare(&request(&dir, &out, "q_low2")).unwrap_err();
    assert!(e.message().contains("c_l_qry.aedat"), "{e}");
}
