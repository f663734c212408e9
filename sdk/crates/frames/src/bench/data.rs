//! The benchmark's recording: a deterministic synthetic traverse in the standard format.
//!
//! Shape of the data: most events lie on a vertical edge that sweeps the sensor every two
//! seconds (with ±3 px jitter, polarity by side), the rest is uniform noise — so chunks
//! compress like real recordings rather than like white noise. Timestamps are microseconds,
//! evenly spread over the duration. The generator is SplitMix64 with a recorded seed.

use eventlab_core::{EventChunk, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventFileMeta, StandardWriter, WriteOptions};
use std::path::{Path, PathBuf};

use crate::FramesError;

/// SplitMix64: tiny, fast, and the same on every platform.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        ((self.next() >> 32) * n) >> 32
    }
}

/// Writes (or reuses, when a previous run left it: files are only ever renamed into place
/// complete) the benchmark recording with `compression`. Returns its path.
pub fn make_recording(
    dir: &Path,
    n_events: u64,
    duration_s: u64,
    sensor: SensorSize,
    seed: u64,
    compression: Compression,
) -> Result<PathBuf, FramesError> {
    let tag = match compression {
        Compression::None => "plain".to_string(),
        Compression::Deflate { level } => format!("gzip{level}"),
    };
    let path = dir.join(format!(
        "bench-{n_events}ev-{duration_s}s-{}x{}-seed{seed}-{tag}.h5",
        sensor.width, sensor.height
    ));
    if path.is_file() {
        return Ok(path);
    }
    let meta = EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor,
        camera: "synthetic (eventlab frame benchmark)".into(),
        source_file: String::new(),
        source_sha256: String::new(),
    };
    let options = WriteOptions {
        compression,
        ..WriteOptions::default()
    };
    let mut w = StandardWriter::create_with(&path, &meta, &options).map_err(FramesError::source)?;
    let mut rng = SplitMix64(seed);
    let dur_us = duration_s as u128 * 1_000_000;
    let (width, height) = (sensor.width as u64, sensor.height as u64);
    let mut chunk = EventChunk::with_capacity(1 << 20);
    let mut i: u64 = 0;
    while i < n_events {
        chunk.clear();
        let end = (i + (1 << 20)).min(n_events);
        for k in i..end {
            let t = (k as u128 * dur_us / n_events as u128) as i64;
            let edge = (t as u64 * width / 2_000_000) % width;
            let r = rng.next();
            if r % 10 < 7 {
                let jitter = rng.below(7) as i64 - 3;
                let x = (edge as i64 + jitter).rem_euclid(width as i64) as u16;
                let y = rng.below(height) as u16;
                chunk.push(t, x, y, u8::from(jitter >= 0));
            } else {
                let x = rng.below(width) as u16;
                let y = rng.below(height) as u16;
                chunk.push(t, x, y, (r >> 40) as u8 & 1);
            }
        }
        w.append(&chunk).map_err(FramesError::source)?;
        i = end;
    }
    w.finish().map_err(FramesError::source)?;
    Ok(path)
}
