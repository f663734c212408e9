//! Stand-ins in Brisbane-Event-VPR's published layout, built from the real DAVIS346 sample.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use eventlab_core::EventChunk;
use eventlab_dataset_brisbane_event::Params;
use eventlab_plugin_testkit::{samples, stand_ins};

/// sunset1's `video_beginning` in ns (1587452582.35 s).
pub const SUNSET1_VIDEO_NS: i64 = 1_587_452_582_350_000_000;
/// The stand-in's first event: one second before the video begins.
pub const FIRST_EVENT_NS: i64 = SUNSET1_VIDEO_NS - 1_000_000_000;
/// Events in the DAVIS346 sample (SOURCES.md).
pub const SAMPLE_EVENTS: usize = samples::DAVIS346_AEDAT4.events;

/// The real DAVIS346 recording, moved onto sunset1's ROS clock (ns).
pub fn davis346_events() -> EventChunk {
    let mut all = samples::read(&samples::DAVIS346_AEDAT4, |p| {
        eventlab_formats::open(p, &eventlab_formats::OpenOptions::new())
    });
    samples::retime(&mut all, FIRST_EVENT_NS, samples::US_TO_NS);
    all
}

/// `dvs_vpr_<stamp>.hdf5` as Event-LAB lays it out: /events/{t u64 ns, x, y u16, p bool}.
pub fn write_events_hdf5(path: &Path, ev: &EventChunk) {
    stand_ins::write_qvpr_events_hdf5(path, ev).unwrap();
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
    eventlab_plugin_testkit::params_from_yaml(include_str!("../../brisbane_event.yaml"), &overrides)
        .unwrap()
}
