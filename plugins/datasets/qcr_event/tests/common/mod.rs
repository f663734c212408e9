//! Stand-ins in QCR-Event-VPR's published layout, built from the real DAVIS346 sample.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use eventlab_core::EventChunk;
use eventlab_dataset_qcr_event::Params;
use eventlab_plugin_testkit::{samples, stand_ins};

/// The stand-in's first event (ns): normal1's recording start, 2021-08-19 08:25:42 AEST.
pub const FIRST_EVENT_NS: i64 = 1_629_325_542_000_000_000;
/// Events in the DAVIS346 sample (SOURCES.md).
pub const SAMPLE_EVENTS: usize = samples::DAVIS346_AEDAT4.events;

/// The real DAVIS346 recording in ns from FIRST_EVENT_NS.
pub fn davis346_events() -> EventChunk {
    let mut all = samples::read(&samples::DAVIS346_AEDAT4, |p| {
        eventlab_formats::open(p, &eventlab_formats::OpenOptions::new())
    });
    samples::retime(&mut all, FIRST_EVENT_NS, samples::US_TO_NS);
    all
}

/// `<raw_root>/<seq>/<stamp>.hdf5`, in the layout /events/{t u64 ns, x, y u16, p bool}.
pub fn write_sequence(raw_root: &Path, seq: &str, stamp: &str) -> PathBuf {
    let dir = raw_root.join(seq);
    std::fs::create_dir_all(&dir).unwrap();
    stand_ins::write_qvpr_events_hdf5(&dir.join(format!("{stamp}.hdf5")), &davis346_events())
        .unwrap();
    dir
}

/// The plugin's defaults with top-level `overrides`, as the host merges them.
pub fn params(overrides: serde_json::Value) -> Params {
    eventlab_plugin_testkit::params_from_yaml(include_str!("../../qcr_event.yaml"), &overrides)
        .unwrap()
}
