//! The standard file: bit-exact round trips, libhdf5 compatibility, random access, atomicity.

mod common;

use common::{drain, meta, random_stream};
use eventlab_core::{EventChunk, EventSource, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventReader, EventsError, StandardWriter, WriteOptions};

const SENSOR: SensorSize = SensorSize::new(346, 260);

fn write(path: &std::path::Path, events: &EventChunk, options: &WriteOptions, pieces: usize) {
    let mut w = StandardWriter::create_with(path, &meta(SENSOR, TimeUnit::Ns), options).unwrap();
    let step = events.len().div_ceil(pieces.max(1)).max(1);
    let mut i = 0;
    while i < events.len() {
        let j = (i + step).min(events.len());
        w.append(&events.slice(i..j)).unwrap();
        i = j;
    }
    let s = w.finish().unwrap();
    assert_eq!(s.n_events, events.len() as u64);
    assert_eq!(
        s.t_range,
        events.t.first().copied().zip(events.t.last().copied())
    );
    assert_eq!(s.n_on, events.p.iter().map(|&p| p as u64).sum::<u64>());
}

/// Reads the four columns with libhdf5's own filters (independent of the crate's decoder).
fn read_with_libhdf5(path: &std::path::Path) -> EventChunk {
    let f = hdf5::File::open(path).unwrap();
    EventChunk {
        t: f.dataset("events/t").unwrap().read_raw().unwrap(),
        x: f.dataset("events/x").unwrap().read_raw().unwrap(),
        y: f.dataset("events/y").unwrap().read_raw().unwrap(),
        p: f.dataset("events/p").unwrap().read_raw().unwrap(),
    }
}

#[test]
fn round_trip_is_bit_exact_for_several_chunkings_and_compressions() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (1usize, WriteOptions::default(), 3usize),
        (
            2,
            WriteOptions {
                compression: Compression::None,
                chunk_events: 1000,
            },
            7,
        ),
        (
            3,
            WriteOptions {
                compression: Compression::Deflate { level: 1 },
                chunk_events: 777,
            },
            1,
        ),
        (
            4,
            WriteOptions {
                compression: Compression::Deflate { level: 9 },
                chunk_events: 4096,
            },
            50,
        ),
    ];
    for (seed, options, pieces) in cases {
        let n = 20_000 + seed * 1234;
        let events = random_stream(seed as u64, n, SENSOR);
        let path = dir.path().join(format!("rt{seed}.h5"));
        write(&path, &events, &options, pieces);
        assert_eq!(
            read_with_libhdf5(&path),
            events,
            "libhdf5 reading case {seed}"
        );
        let mut r = EventReader::open(&path).unwrap();
        assert_eq!(r.layout_name(), "standard");
        assert_eq!(r.len(), n as u64);
        assert_eq!(r.meta(), &meta(SENSOR, TimeUnit::Ns));
        assert_eq!(r.t_range(), Some((events.t[0], events.t[n - 1])));
        assert_eq!(r.info().n_events, Some(n as u64));
        for step in [1000usize, 4097, 1 << 20] {
            r.seek_index(0).unwrap();
            assert_eq!(drain(&mut r, step), events, "case {seed}, step {step}");
        }
    }
}

#[test]
fn empty_file_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.h5");
    let w = StandardWriter::create(&path, &meta(SENSOR, TimeUnit::Us)).unwrap();
    let s = w.finish().unwrap();
    assert_eq!(s.n_events, 0);
    assert_eq!(s.t_range, None);
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(r.len(), 0);
    assert_eq!(r.t_range(), None);
    assert_eq!(r.seek_time(5).unwrap(), 0);
    assert!(drain(&mut r, 10).is_empty());
}

#[test]
fn read_range_and_seek_time_match_a_naive_search() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("seek.h5");
    let events = random_stream(9, 50_000, SENSOR);
    write(
        &path,
        &events,
        &WriteOptions {
            compression: Compression::Deflate { level: 4 },
            chunk_events: 1024,
        },
        4,
    );
    let mut r = EventReader::open(&path).unwrap();
    let (t0, t1) = (events.t[0], events.t[events.len() - 1]);
    let probes = [
        t0 - 1,
        t0,
        t0 + 1,
        t1,
        t1 + 1,
        (t0 + t1) / 2,
        events.t[1024],
        events.t[1023] + 1,
        events.t[31_000],
    ];
    for &t in &probes {
        let naive = events
            .t
            .iter()
            .position(|&v| v >= t)
            .unwrap_or(events.len()) as u64;
        assert_eq!(r.seek_time(t).unwrap(), naive, "seek_time({t})");
        assert_eq!(r.position(), naive);
    }
    let mut out = EventChunk::default();
    r.seek_time(events.t[31_000]).unwrap();
    let start = r.position() as usize;
    assert!(r.next_chunk(&mut out, 10).unwrap());
    assert_eq!(out, events.slice(start..start + 10));
    for (a, b) in [
        (0u64, 1u64),
        (1023, 1025),
        (5000, 5000),
        (49_000, 50_000),
        (100, 30_000),
    ] {
        assert_eq!(
            r.read_range(a..b).unwrap(),
            events.slice(a as usize..b as usize),
            "range {a}..{b}"
        );
    }
    let e = r.read_range(49_000..50_001).unwrap_err();
    assert!(matches!(e, EventsError::OutOfRange { .. }), "{e}");
    assert!(r.seek_index(50_001).is_err());
}

#[test]
fn writer_refuses_bad_events_and_names_the_index() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.h5");
    let mut w = StandardWriter::create(&path, &meta(SENSOR, TimeUnit::Us)).unwrap();
    let good = random_stream(1, 100, SENSOR);
    w.append(&good).unwrap();
    let mut outside = random_stream(2, 10, SENSOR);
    outside.t = vec![good.t[99]; 10];
    outside.x[4] = 346;
    let e = w.append(&outside).unwrap_err();
    assert!(
        matches!(
            e,
            EventsError::OutOfSensor {
                index: 104,
                x: 346,
                ..
            }
        ),
        "{e}"
    );
    let mut earlier = random_stream(3, 5, SENSOR);
    earlier.t = vec![good.t[99], good.t[99], good.t[99] - 1, 0, 0];
    let e = w.append(&earlier).unwrap_err();
    assert!(
        matches!(e, EventsError::TimeBackwards { index: 102, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("bad.h5"), "{e}");
    let mut pol = random_stream(4, 3, SENSOR);
    pol.t = vec![good.t[99]; 3];
    pol.p[2] = 2;
    assert!(matches!(
        w.append(&pol).unwrap_err(),
        EventsError::BadValue { index: 102, .. }
    ));
    let mut ragged = good.clone();
    ragged.x.pop();
    assert!(w.append(&ragged).is_err());
    // Rejected chunks left nothing behind.
    assert_eq!(w.len(), 100);
    assert_eq!(w.finish().unwrap().n_events, 100);
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(drain(&mut r, 7), good);
}

#[test]
fn dropped_writer_leaves_no_file_and_keeps_an_old_one() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("atomic.h5");
    {
        let mut w = StandardWriter::create_with(
            &path,
            &meta(SENSOR, TimeUnit::Ns),
            &WriteOptions {
                compression: Compression::Deflate { level: 4 },
                chunk_events: 100,
            },
        )
        .unwrap();
        w.append(&random_stream(5, 5000, SENSOR)).unwrap();
    }
    assert!(!path.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "temporary file left behind"
    );
    // An existing file is replaced only by a finished writer.
    let old = random_stream(6, 300, SENSOR);
    write(&path, &old, &WriteOptions::default(), 1);
    {
        let mut w = StandardWriter::create(&path, &meta(SENSOR, TimeUnit::Ns)).unwrap();
        w.append(&random_stream(7, 1000, SENSOR)).unwrap();
    }
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(drain(&mut r, 1000), old);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn attributes_live_on_the_events_group() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("attrs.h5");
    write(
        &path,
        &random_stream(8, 10, SENSOR),
        &WriteOptions::default(),
        1,
    );
    let f = hdf5::File::open(&path).unwrap();
    let g = f.group("events").unwrap();
    let unit: hdf5::types::VarLenUnicode = g.attr("time_unit").unwrap().read_scalar().unwrap();
    assert_eq!(unit.as_str(), "ns");
    assert_eq!(g.attr("width").unwrap().read_scalar::<i64>().unwrap(), 346);
    assert_eq!(
        g.attr("eventlab_format")
            .unwrap()
            .read_scalar::<i64>()
            .unwrap(),
        1
    );
    let t = g.dataset("t").unwrap();
    assert_eq!(t.chunk(), Some(vec![1 << 18]));
    assert_eq!(
        t.filters(),
        vec![
            hdf5::filters::Filter::Shuffle,
            hdf5::filters::Filter::Deflate(4)
        ]
    );
    assert!(t.dtype().unwrap().is::<i64>());
    assert!(g.dataset("p").unwrap().dtype().unwrap().is::<u8>());
}

#[test]
fn reader_and_writer_can_move_between_threads() {
    fn assert_send<T: Send>() {}
    assert_send::<EventReader>();
    assert_send::<StandardWriter>();
}

#[test]
fn huge_max_and_newer_format_versions() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("v.h5");
    let events = random_stream(10, 100, SENSOR);
    write(&path, &events, &WriteOptions::default(), 1);
    let mut r = EventReader::open(&path).unwrap();
    assert_eq!(drain(&mut r, usize::MAX), events);
    drop(r);
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        let g = f.group("events").unwrap();
        g.delete_attr("eventlab_format").unwrap();
        g.new_attr::<i64>()
            .shape(())
            .create("eventlab_format")
            .unwrap()
            .write_scalar(&99i64)
            .unwrap();
    }
    let e = EventReader::open(&path).unwrap_err();
    assert!(e.to_string().contains("newer eventlab"), "{e}");
}

/// Streaming recycles the caller's buffers without clearing them first: whatever the
/// caller's chunk held before (longer or shorter than the next read, any values), every
/// read returns exactly the stored events, for plain and compressed files.
#[test]
fn streaming_into_recycled_buffers_of_any_size_returns_the_stored_events() {
    use rand::{Rng, SeedableRng};
    let dir = tempfile::tempdir().unwrap();
    let events = random_stream(77, 25_555, SENSOR);
    let compressions = [
        Compression::None,
        Compression::Deflate { level: 4 },
        Compression::Deflate { level: 1 },
    ];
    for (i, compression) in compressions.into_iter().enumerate() {
        let path = dir.path().join(format!("recycle{i}.h5"));
        let options = WriteOptions {
            compression,
            chunk_events: 1000,
        };
        write(&path, &events, &options, 3);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(i as u64);
        for max_hi in [700usize, 3000, 1 << 20] {
            let mut r = EventReader::open(&path).unwrap();
            // A recycled buffer full of values that are no events of this file.
            let mut buf = EventChunk::default();
            for k in 0..rng.gen_range(1..5000) {
                buf.push(-7 - k, u16::MAX, u16::MAX, 9);
            }
            let mut all = EventChunk::default();
            while r.next_chunk(&mut buf, rng.gen_range(1..=max_hi)).unwrap() {
                all.extend_from(&buf);
            }
            assert!(
                buf.is_empty(),
                "the end of the stream leaves an empty chunk"
            );
            assert!(
                all == events,
                "{compression:?}, reads of up to {max_hi}: events differ"
            );
        }
    }
}
