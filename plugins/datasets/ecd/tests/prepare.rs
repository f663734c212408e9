//! prepare() on stand-ins of the published layout: counts and spans against SOURCES.md.

mod common;

use eventlab_core::{EventChunk, EventSource};
use eventlab_dataset_ecd::EcdDataset;
use eventlab_download::loopback::{Behaviour, Server};
use eventlab_download::{fetch, FetchOptions, FileSpec, Progress};
use eventlab_plugin_api::types::TimeUnitName;
use eventlab_plugin_api::{Dataset, ErrorCode};
use eventlab_plugin_testkit::dataset::prepare_request as request;

/// (count, first t, last t, ON count) of a standard event file.
fn summary(path: &std::path::Path) -> (u64, i64, i64, u64) {
    let mut reader = eventlab_events::EventReader::open(path).unwrap();
    let mut chunk = EventChunk::default();
    let (mut n, mut first, mut last, mut on) = (0u64, None, 0i64, 0u64);
    while reader.next_chunk(&mut chunk, 10_000).unwrap() {
        first.get_or_insert(chunk.t[0]);
        last = *chunk.t.last().unwrap();
        on += chunk.p.iter().filter(|&&p| p == 1).count() as u64;
        n += chunk.len() as u64;
    }
    (n, first.unwrap(), last, on)
}

#[test]
fn zip_is_converted_with_the_published_counts_and_track() {
    let raw = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    common::write_slider_depth_zip(raw.path());
    let mut ds = EcdDataset::new(common::params(serde_json::json!({}))).unwrap();
    let req = request(&raw.path().join("slider_depth"), out.path(), "slider_depth");
    let p = ds.prepare(&req).unwrap();
    assert_eq!(p.time_unit, TimeUnitName::Ns);
    assert_eq!(p.sensor, [240, 180]);
    // SOURCES.md: 50,000 events, t = 0.003811 .. 0.174156 s, 21,147 ON.
    assert_eq!(
        summary(&p.events_path),
        (50_000, 3_811_000, 174_156_000, 21_147)
    );
    let track = p.track.expect("slider_depth has motion capture");
    assert_eq!(track.format, "standard_csv");
    let t = eventlab_groundtruth::read_track_csv(&track.path).unwrap();
    assert_eq!(t.len(), 339);
    assert_eq!(t.t[0], 22_291_582); // 0.022291582 s
    assert_eq!(t.time_unit, eventlab_core::TimeUnit::Ns);
}

#[test]
fn unpacked_folder_gives_the_same_events_as_the_zip() {
    let raw = tempfile::tempdir().unwrap();
    common::write_slider_depth_zip(raw.path());
    let unpacked = raw.path().join("unpacked");
    std::fs::create_dir_all(&unpacked).unwrap();
    for (name, bytes) in common::slider_depth_members() {
        std::fs::write(unpacked.join(name), bytes).unwrap();
    }
    let mut ds = EcdDataset::new(common::params(serde_json::json!({}))).unwrap();
    let a = ds
        .prepare(&request(
            &raw.path().join("slider_depth"),
            &raw.path().join("o1"),
            "slider_depth",
        ))
        .unwrap();
    let b = ds
        .prepare(&request(&unpacked, &raw.path().join("o2"), "slider_depth"))
        .unwrap();
    assert_eq!(summary(&a.events_path), summary(&b.events_path));
    let ta = std::fs::read(a.track.unwrap().path).unwrap();
    let tb = std::fs::read(b.track.unwrap().path).unwrap();
    assert_eq!(ta, tb);
}

#[test]
fn fetched_over_http_with_eventlab_download_then_prepared() {
    let raw = tempfile::tempdir().unwrap();
    let zip = common::zip_bytes(&common::slider_depth_members());
    let server = Server::start().unwrap();
    server.route(
        "/mirror/slider_depth.zip",
        zip.clone(),
        Behaviour::DropAfter {
            after: 4096,
            times: 1,
        },
    );
    let mut ds = EcdDataset::new(common::params(
        serde_json::json!({"mirror": server.url("/mirror/")}),
    ))
    .unwrap();
    let facts = ds.describe().unwrap();
    let seq = facts
        .sequences
        .iter()
        .find(|s| s.name == "slider_depth")
        .unwrap();
    let raw_dir = raw.path().join("slider_depth");
    let opts = FetchOptions {
        retries: 2,
        backoff_initial: std::time::Duration::from_millis(5),
        progress: Progress::Off,
        ..FetchOptions::default()
    };
    for f in &seq.files {
        let spec = FileSpec {
            url: f.url.clone(),
            size: f.size,
            sha256: f.sha256.clone(),
            md5: f.md5.clone(),
        };
        let r = fetch(&spec, &raw_dir.join(&f.filename), &opts).unwrap();
        assert_eq!(r.bytes, zip.len() as u64);
        assert_eq!(r.attempts, 2, "the first attempt is cut after 4096 bytes");
    }
    let p = ds
        .prepare(&request(&raw_dir, &raw.path().join("out"), "slider_depth"))
        .unwrap();
    assert_eq!(summary(&p.events_path).0, 50_000);
}

#[test]
fn damaged_and_missing_inputs_are_clear_errors() {
    let raw = tempfile::tempdir().unwrap();
    let zip = common::write_slider_depth_zip(raw.path());
    let mut ds = EcdDataset::new(common::params(serde_json::json!({}))).unwrap();
    let dir = raw.path().join("slider_depth");

    // Truncated download: the central directory is gone.
    let bytes = std::fs::read(&zip).unwrap();
    std::fs::write(&zip, &bytes[..bytes.len() / 2]).unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o"), "slider_depth"))
        .unwrap_err();
    assert!(e.message().contains("slider_depth.zip"), "{e}");

    // A zip without groundtruth.txt for a sequence that has motion capture.
    let members: Vec<_> = common::slider_depth_members()
        .into_iter()
        .filter(|(n, _)| n != "groundtruth.txt")
        .collect();
    std::fs::write(&zip, common::zip_bytes(&members)).unwrap();
    let e = ds
        .prepare(&request(&dir, &raw.path().join("o2"), "slider_depth"))
        .unwrap_err();
    assert!(e.message().contains("groundtruth.txt"), "{e}");

    // Nothing downloaded: the error names the expected file and the URL.
    let e = ds
        .prepare(&request(
            &raw.path().join("empty"),
            &raw.path().join("o3"),
            "slider_far",
        ))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::MISSING_INPUT);
    assert!(e.hint().unwrap_or("").contains("slider_far.zip"), "{e}");

    let e = ds
        .prepare(&request(&dir, &raw.path().join("o4"), "slider_nowhere"))
        .unwrap_err();
    assert_eq!(e.code, ErrorCode::UNKNOWN_NAME);
}

#[test]
fn describe_lists_every_sequence_with_its_zip() {
    let ds = EcdDataset::new(common::params(serde_json::json!({}))).unwrap();
    let d = ds.describe().unwrap();
    assert_eq!(d.sensor, [240, 180]);
    assert_eq!(d.sequences.len(), 25);
    let s = d.sequences.iter().find(|s| s.name == "urban").unwrap();
    assert_eq!(
        s.files[0].url,
        "http://rpg.ifi.uzh.ch/datasets/davis/urban.zip"
    );
    assert_eq!(s.position_source, "none");
}
