//! Stand-ins in QCR-Event-VPR's published layout, built from the real DAVIS346 sample.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use eventlab_core::{EventChunk, EventSource};
use eventlab_dataset_qcr_event::Params;

/// The stand-in's first event (ns): normal1's recording start, 2021-08-19 08:25:42 AEST.
pub const FIRST_EVENT_NS: i64 = 1_629_325_542_000_000_000;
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

/// The real DAVIS346 recording in ns from FIRST_EVENT_NS.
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
        *t = FIRST_EVENT_NS + (*t - t0) * 1000;
    }
    all
}

/// `<stamp>.hdf5` as inferred: /events/{t u64 ns, x, y u16, p bool}.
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

/// `<raw_root>/<seq>/<stamp>.hdf5`.
pub fn write_sequence(raw_root: &Path, seq: &str, stamp: &str) -> PathBuf {
    let dir = raw_root.join(seq);
    std::fs::create_dir_all(&dir).unwrap();
    write_events_hdf5(&dir.join(format!("{stamp}.hdf5")), &davis346_events());
    dir
}

/// The plugin's defaults with top-level `overrides`, as the host merges them.
pub fn params(overrides: serde_json::Value) -> Params {
    let yaml = include_str!("../../qcr_event.yaml");
    let json = eventlab_plugin_testkit::params_from_defaults(yaml, &overrides).unwrap();
    serde_json::from_value(json).unwrap()
}
