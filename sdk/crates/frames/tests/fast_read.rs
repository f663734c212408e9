//! The lean standard-file reader returns exactly the events `EventReader` returns, for
//! plain and shuffle+deflate files, whatever the chunk sizes asked for.

mod common;

use common::random_stream;
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventFileMeta, EventReader, StandardWriter, WriteOptions};
use eventlab_frames::FastEventReader;
use rand::{Rng, SeedableRng};

const SENSOR: SensorSize = SensorSize::new(30, 20);

fn read_all<S: EventSource>(s: &mut S, rng: &mut impl Rng, max_hi: usize) -> EventChunk {
    let mut all = EventChunk::default();
    let mut c = EventChunk::default();
    while s.next_chunk(&mut c, rng.gen_range(1..=max_hi)).unwrap() {
        all.extend_from(&c);
    }
    all
}

#[test]
fn fast_reader_equals_the_general_reader() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(77, 25_555, SENSOR, &[]);
    let meta = EventFileMeta {
        time_unit: TimeUnit::Ns,
        sensor: SENSOR,
        camera: String::new(),
        source_file: String::new(),
        source_sha256: String::new(),
    };
    for (i, compression) in [
        Compression::None,
        Compression::Deflate { level: 4 },
        Compression::Deflate { level: 1 },
    ]
    .into_iter()
    .enumerate()
    {
        let p = dir.path().join(format!("e{i}.h5"));
        let mut w = StandardWriter::create_with(
            &p,
            &meta,
            &WriteOptions {
                compression,
                chunk_events: 1000,
            },
        )
        .unwrap();
        w.append(&ev).unwrap();
        w.finish().unwrap();
        let want = read_all(
            &mut EventReader::open(&p).unwrap(),
            &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
            5000,
        );
        assert_eq!(want, ev);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        for max_hi in [700, 3000, 1 << 20] {
            let mut r = FastEventReader::open(&p).unwrap();
            assert!(r.is_fast(), "{compression:?} must take the fast path");
            assert_eq!(r.info().time_unit, TimeUnit::Ns);
            assert_eq!(r.info().sensor, Some(SENSOR));
            let got = read_all(&mut r, &mut rng, max_hi);
            assert!(got == ev, "{compression:?} max {max_hi}: events differ");
            if max_hi == 1 << 20 {
                assert_eq!(
                    r.slow_reads(),
                    0,
                    "whole-chunk reads must not fall back to HDF5 decoding"
                );
            }
        }
    }
}
