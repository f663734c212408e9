//! Stand-ins in Fast-and-Slow's published layout, built from the real DAVIS346 sample.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use eventlab_core::EventChunk;
use eventlab_dataset_fast_slow::Params;
use eventlab_plugin_testkit::{samples, stand_ins};
use parquet::data_type::DoubleType;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::parser::parse_message_type;

/// Events in the DAVIS346 sample (SOURCES.md).
pub const SAMPLE_EVENTS: usize = samples::DAVIS346_AEDAT4.events;

/// The real DAVIS346 recording (absolute µs, as jAER/DV stamp it).
pub fn davis346_events() -> EventChunk {
    samples::read(&samples::DAVIS346_AEDAT4, |p| {
        eventlab_formats::open(p, &eventlab_formats::OpenOptions::new())
    })
}

/// An odometry parquet `{t (s), x, y}` with one repeated stamp.
pub fn write_odometry(path: &Path, t_s: &[f64], x: &[f64], y: &[f64]) {
    let schema = Arc::new(
        parse_message_type(
            "message odom { REQUIRED DOUBLE t; REQUIRED DOUBLE x; REQUIRED DOUBLE y; }",
        )
        .unwrap(),
    );
    let file = std::fs::File::create(path).unwrap();
    let mut writer =
        SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build()))
            .unwrap();
    let mut rg = writer.next_row_group().unwrap();
    for values in [t_s, x, y] {
        let mut col = rg.next_column().unwrap().unwrap();
        col.typed::<DoubleType>()
            .write_batch(values, None, None)
            .unwrap();
        col.close().unwrap();
    }
    rg.close().unwrap();
    writer.close().unwrap();
}

/// Odometry over the events' span: 25 rows at 10 Hz along x at 0.5 m/s, row 5 repeated.
pub fn odometry_for(ev: &EventChunk) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t0 = ev.t[0] as f64 / 1e6;
    let mut t: Vec<f64> = (0..25).map(|i| t0 + 0.1 * i as f64).collect();
    t[5] = t[4];
    let x = (0..25).map(|i| 0.05 * i as f64).collect();
    let y = vec![1.5; 25];
    (t, x, y)
}

/// `<raw_root>/<seq>/` with the event HDF5 and the odometry of `stem` (`c_h_qry`, ...).
pub fn write_sequence(raw_root: &Path, seq: &str, stem: &str) -> PathBuf {
    let dir = raw_root.join(seq);
    std::fs::create_dir_all(&dir).unwrap();
    let ev = davis346_events();
    // `c_<b>_<role>.hdf5` as inferred: /events/{t u64 µs, x, y u16, p bool}.
    stand_ins::write_qvpr_events_hdf5(&dir.join(format!("{stem}.hdf5")), &ev).unwrap();
    let (t, x, y) = odometry_for(&ev);
    write_odometry(&dir.join(format!("{stem}_odom.parquet")), &t, &x, &y);
    dir
}

/// The plugin's defaults with top-level `overrides`, as the host merges them.
pub fn params(overrides: serde_json::Value) -> Params {
    eventlab_plugin_testkit::params_from_yaml(include_str!("../../fast_slow.yaml"), &overrides)
        .unwrap()
}

/// A parquet event table `{t INT64 µs, x INT32, y INT32, p INT32}`, in row groups of 20000.
pub fn write_events_parquet(path: &Path, ev: &EventChunk) {
    use parquet::data_type::{Int32Type, Int64Type};
    let schema = Arc::new(
        parse_message_type(
            "message events { REQUIRED INT64 t; REQUIRED INT32 x; REQUIRED INT32 y; REQUIRED INT32 p; }",
        )
        .unwrap(),
    );
    let file = std::fs::File::create(path).unwrap();
    let mut writer =
        SerializedFileWriter::new(file, schema, Arc::new(WriterProperties::builder().build()))
            .unwrap();
    for start in (0..ev.len()).step_by(20_000) {
        let end = (start + 20_000).min(ev.len());
        let mut rg = writer.next_row_group().unwrap();
        let mut col = rg.next_column().unwrap().unwrap();
        col.typed::<Int64Type>()
            .write_batch(&ev.t[start..end], None, None)
            .unwrap();
        col.close().unwrap();
        let ints = [
            ev.x[start..end]
                .iter()
                .map(|&v| i32::from(v))
                .collect::<Vec<_>>(),
            ev.y[start..end].iter().map(|&v| i32::from(v)).collect(),
            ev.p[start..end].iter().map(|&v| i32::from(v)).collect(),
        ];
        for values in ints {
            let mut col = rg.next_column().unwrap().unwrap();
            col.typed::<Int32Type>()
                .write_batch(&values, None, None)
                .unwrap();
            col.close().unwrap();
        }
        rg.close().unwrap();
    }
    writer.close().unwrap();
}

/// The stand-in's camera clock starts here (µs), as jAER's does shortly after a reset.
pub const AEDAT_T0_US: i64 = 1_000;

/// The events of `ev` on the camera clock: shifted so the first is at [`AEDAT_T0_US`].
pub fn on_camera_clock(ev: &EventChunk) -> EventChunk {
    let mut out = ev.clone();
    let shift = ev.t[0] - AEDAT_T0_US;
    for t in &mut out.t {
        *t -= shift;
    }
    out
}

/// `c_<b>_<role>.aedat` as jAER 1.9.5 writes it for a DAVIS346Red, from the format
/// description (not from eventlab's reader): `#` header, then big-endian (address, µs)
/// records with jAER's raw pixel (both axes mirrored), an APS sample word after every
/// fifth event and an IMU word after every 50th. `ev` must already be on the camera clock.
pub fn write_events_aedat2(path: &Path, ev: &EventChunk) {
    let mut bytes = b"#!AER-DAT2.0\r\n# This is a raw AE data file - do not edit\r\n\
# Data format is int32 address, int32 timestamp (8 bytes total), repeated for each event\r\n\
# Timestamps tick is 1 us\r\n# AEChip: eu.seebetter.ini.chips.davis.Davis346red\r\n"
        .to_vec();
    let mut record = |a: u32, t: i64| {
        bytes.extend_from_slice(&a.to_be_bytes());
        bytes.extend_from_slice(&(t as i32).to_be_bytes());
    };
    for i in 0..ev.len() {
        let (rx, ry) = (345 - u32::from(ev.x[i]), 259 - u32::from(ev.y[i]));
        record(
            (ry << 22) | (rx << 12) | (u32::from(ev.p[i]) << 11),
            ev.t[i],
        );
        if i % 5 == 4 {
            record(0x8000_0000 | (ry << 22) | (rx << 12) | 0x155, ev.t[i]);
        }
        if i % 50 == 49 {
            record(0x8000_0C00, ev.t[i]);
        }
    }
    std::fs::write(path, bytes).unwrap();
}
