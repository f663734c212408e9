//! Stand-ins in NSAVP's published layout, built from the real DVXplorer sample.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use eventlab_core::EventChunk;
use eventlab_dataset_nsavp::Params;
use eventlab_plugin_testkit::samples;

/// TAI nanoseconds of the stand-in's first event.
pub const FIRST_EVENT_NS: i64 = 1_683_000_000_000_000_000;
/// Events in the DVXplorer sample (SOURCES.md).
pub const SAMPLE_EVENTS: usize = samples::DVXPLORER_AEDAT4.events;
/// The place-recognition tutorial's route endpoints (ECEF metres).
pub const START_ECEF: [f64; 3] = [512123.256980, -4698109.353169, 4269242.045445];
pub const END_ECEF: [f64; 3] = [517731.144315, -4699324.549431, 4267227.657290];

/// The real DVXplorer recording on a TAI nanosecond clock.
pub fn dvxplorer_events() -> EventChunk {
    let mut all = samples::read(&samples::DVXPLORER_AEDAT4, |p| {
        eventlab_formats::open(p, &eventlab_formats::OpenOptions::new())
    });
    samples::retime(&mut all, FIRST_EVENT_NS, samples::US_TO_NS);
    all
}

/// `<seq>_dvxplorer_left.h5` as RosEventsToH5Writer writes it (gzip 6 + shuffle, 32768 chunks).
pub fn write_events_h5(path: &Path, ev: &EventChunk) {
    let file = hdf5::File::create(path).unwrap();
    let g = file.create_group("events").unwrap();
    let t: Vec<u64> = ev.t.iter().map(|&t| t as u64).collect();
    let b = || g.new_dataset_builder().chunk(32768).shuffle().deflate(6);
    b().with_data(&ev.x).create("x_coordinates").unwrap();
    b().with_data(&ev.y).create("y_coordinates").unwrap();
    b().with_data(&t).create("timestamps").unwrap();
    b().with_data(&ev.p).create("polarities").unwrap();
    g.new_attr::<u32>()
        .create("width")
        .unwrap()
        .write_scalar(&640u32)
        .unwrap();
    g.new_attr::<u32>()
        .create("height")
        .unwrap()
        .write_scalar(&480u32)
        .unwrap();
}

/// `<seq>_applanix.h5`: `n` poses over the events' span, driving straight from START to END.
pub fn write_applanix_h5(path: &Path, n: usize, t0: i64, t1: i64) {
    let file = hdf5::File::create(path).unwrap();
    let g = file.create_group("pose_base_link").unwrap();
    let mut ts = Vec::with_capacity(n);
    let mut pos = Vec::with_capacity(n * 3);
    for i in 0..n {
        let f = i as f64 / (n - 1) as f64;
        ts.push((t0 + ((t1 - t0) as f64 * f) as i64) as u64);
        for k in 0..3 {
            pos.push(START_ECEF[k] + f * (END_ECEF[k] - START_ECEF[k]));
        }
    }
    g.new_dataset_builder()
        .chunk(n.min(2000))
        .deflate(6)
        .with_data(&ts)
        .create("timestamps")
        .unwrap();
    g.new_dataset::<f64>()
        .shape((n, 3))
        .create("positions")
        .unwrap()
        .write_raw(&pos)
        .unwrap();
    let quats: Vec<f64> = (0..n).flat_map(|_| [0.0, 0.0, 0.0, 1.0]).collect();
    g.new_dataset::<f64>()
        .shape((n, 4))
        .create("quaternions")
        .unwrap()
        .write_raw(&quats)
        .unwrap();
}

/// `<raw_root>/<seq>/` with the event and pose files.
pub fn write_sequence(raw_root: &Path, seq: &str) -> PathBuf {
    let dir = raw_root.join(seq);
    std::fs::create_dir_all(&dir).unwrap();
    let ev = dvxplorer_events();
    write_events_h5(&dir.join(format!("{seq}_dvxplorer_left.h5")), &ev);
    write_applanix_h5(
        &dir.join(format!("{seq}_applanix.h5")),
        120,
        ev.t[0],
        *ev.t.last().unwrap(),
    );
    dir
}

/// The plugin's defaults with top-level `overrides`, as the host merges them.
pub fn params(overrides: serde_json::Value) -> Params {
    eventlab_plugin_testkit::params_from_yaml(include_str!("../../nsavp.yaml"), &overrides).unwrap()
}
