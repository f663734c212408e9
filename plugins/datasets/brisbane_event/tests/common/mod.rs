//! Stand-ins in Brisbane-Event-VPR's published layout, built from the real DAVIS346 sample.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use eventlab_core::{EventChunk, EventSource};
use eventlab_dataset_brisbane_event::Params;

/// sunset1's `video_beginning` in ns (1587452582.35 s).
pub const SUNSET1_VIDEO_NS: i64 = 1_587_452_582_350_000_000;
/// The stand-in's first event: one second before the video begins.
pub const FIRST_EVENT_NS: i64 = SUNSET1_VIDEO_NS - 1_000_000_000;
/// Events in the DAVIS346 sample (SOURCES.md).
pub const SAMPLE_EVENTS: usize = 78_830;

pub fn samples_dir() -> PathBuf {
    let dir = match std::env::var_os("EVENTLAB_SAMPLES") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../../shared/data/samples"),
    };
    assert!(
        dir.is_dir(),
        "sample recordings not found at {} (set EVENTLAB_SAMPLES to the samples folder)",
        dir.display()
    );
    dir
}

/// The real DAVIS346 recording, moved onto sunset1's ROS clock (ns).
pub fn davis346_events() -> EventChunk {
    let path = samples_dir().join("aedat4/davis346.aedat4");
    let mut reader = eventlab_formats::open(&path, &eventlab_formats::OpenOptions::new()).unwrap();
    let mut all = EventChunk::default();
    let mut chunk = EventChunk::default();
    while reader.next_chunk(&mut chunk, 1 << 16).unwrap() {
        all.t.extend_from_slice(&chunk.t);
        all.x.extend_from_slice(&chunk.x);
        all.y.extend_from_slice(&chunk.y);
        all.p.extend_from_slice(&chunk.p);
    }
    assert_eq!(all.len(), SAMPLE_EVENTS);
    let t0 = all.t[0];
    for t in &mut all.t {
        *t = FIRST_EVENT_NS + (*t - t0) * 1000; // µs → ns
    }
    all
}

/// `dvs_vpr_<stamp>.hdf5` as Event-LAB lays it out: /events/{t u64 ns, x, y u16, p bool}.
pub fn write_events_hdf5(path: &Path, ev: &EventChunk) {
    let file = hdf5::File::create(path).unwrap();
    let g = file.create_group("events").unwrap();
    let t: Vec<u64> = ev.t.iter().map(|&t| t as u64).collect();
    let p: Vec<bool> = ev.p.iter().map(|&p| p == 1).collect();
    g.new_dataset_builder().with_data(&t).create("t").unwrap();
    g.new_dataset_builder()
        .with_data(&ev.x)
        .create("x")
        .unwrap();
    g.new_dataset_builder()
        .with_data(&ev.y)
        .create("y")
        .unwrap();
    g.new_dataset_builder().with_data(&p).create("p").unwrap();
}

fn nmea_sentence(body: &str) -> String {
    let sum = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("${body}*{sum:02X}\r\n")
}

/// A consumer-camera style NMEA log: `n` RMC fixes at 1 Hz from 07:03:00 UTC on 2020-04-21,
/// driving north-east from central Brisbane.
pub fn nmea_log(n: usize) -> String {
    let mut out = String::new();
    for i in 0..n {
        let lat_min = 28.0 + i as f64 * 0.01; // 27°28' S, growing south
        let lon_min = 1.0 + i as f64 * 0.01; // 153°01' E
        out.push_str(&nmea_sentence(&format!(
            "GPRMC,0703{:02}.00,A,27{:07.4},S,153{:07.4},E,10.0,45.0,210420,,,A",
            i, lat_min, lon_min
        )));
    }
    out
}

/// `<raw_root>/sunset1/` with the three files Brisbane-Event-VPR publishes for a traverse.
pub fn write_sunset1(raw_root: &Path) -> PathBuf {
    let dir = raw_root.join("sunset1");
    std::fs::create_dir_all(&dir).unwrap();
    write_events_hdf5(
        &dir.join("dvs_vpr_2020-04-21-17-03-03.hdf5"),
        &davis346_events(),
    );
    std::fs::write(
        dir.join("20200421_170039-sunset1_concat.nmea"),
        nmea_log(30),
    )
    .unwrap();
    std::fs::write(
        dir.join("dvs_vpr_2020-04-21-17-03-03_hot_pixels.txt"),
        "10, 20\n300, 5\n",
    )
    .unwrap();
    dir
}

/// The plugin's defaults with top-level `overrides`, as the host merges them.
pub fn params(overrides: serde_json::Value) -> Params {
    let yaml = include_str!("../../brisbane_event.yaml");
    let json = eventlab_plugin_testkit::params_from_defaults(yaml, &overrides).unwrap();
    serde_json::from_value(json).unwrap()
}
