//! Shared helpers for the integration tests: seeded random streams and file builders.
#![allow(dead_code)]

use eventlab_core::{EventChunk, SensorSize, TimeUnit};
use eventlab_events::EventFileMeta;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded random stream of `n` events on `sensor`, non-decreasing in time with ties.
pub fn random_stream(seed: u64, n: usize, sensor: SensorSize) -> EventChunk {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut c = EventChunk::with_capacity(n);
    let mut t: i64 = rng.gen_range(-1_000_000..1_000_000_000_000);
    for _ in 0..n {
        t += if rng.gen_bool(0.2) {
            0
        } else {
            rng.gen_range(1..5000)
        };
        c.push(
            t,
            rng.gen_range(0..sensor.width),
            rng.gen_range(0..sensor.height),
            rng.gen_range(0..2),
        );
    }
    c
}

/// Metadata for a test file.
pub fn meta(sensor: SensorSize, unit: TimeUnit) -> EventFileMeta {
    EventFileMeta {
        time_unit: unit,
        sensor,
        camera: "DAVIS346".to_string(),
        source_file: "synthetic.bag".to_string(),
        source_sha256: "ab".repeat(32),
    }
}

/// Writes a dataset `name` of `file` with optional chunking/gzip (test-side, plain hdf5 crate).
pub fn write_ds<T: hdf5::H5Type>(
    file: &hdf5::File,
    name: &str,
    data: &[T],
    chunk: Option<usize>,
    gzip: bool,
) {
    let b = file.new_dataset_builder();
    let b = match chunk {
        Some(c) => b.chunk(c),
        None => b,
    };
    let b = if gzip { b.shuffle().deflate(6) } else { b };
    b.with_data(data).create(name).unwrap();
}

/// Reads every event of a reader by streaming it in pieces of `step`.
pub fn drain(reader: &mut eventlab_events::EventReader, step: usize) -> EventChunk {
    use eventlab_core::EventSource;
    let mut all = EventChunk::default();
    let mut buf = EventChunk::default();
    while reader.next_chunk(&mut buf, step).unwrap() {
        all.extend_from(&buf);
    }
    all
}
