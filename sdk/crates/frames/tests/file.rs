//! Frames files: round trip against in-memory generation, the uint16 → uint32 upgrade,
//! and clear errors for files that are not frames files.

mod common;

use common::random_stream;
use eventlab_core::{EventChunk, FrameAccess, MemorySource, SensorSize, TimeUnit};
use eventlab_frames::{
    build_frames_file, generate_in_memory, FrameParams, FramesFile, HotPixelSet, PolarityMode,
};

const SENSOR: SensorSize = SensorSize::new(9, 6);

#[test]
fn file_round_trips_frames_places_and_metadata() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(3, 20_000, SENSOR, &[]);
    for params in [FrameParams::time_window(0.4), {
        let mut p = FrameParams::event_count(300);
        p.polarity = PolarityMode::Summed;
        p
    }] {
        let dest = dir.path().join("f.h5");
        let (path, stats) = build_frames_file(
            &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR))),
            &params,
            "sha-of-source",
            "key123",
            &dest,
        )
        .unwrap();
        assert_eq!(path, dest);
        let mut src = MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR));
        let (want, want_stats) =
            generate_in_memory(&mut src, &params, HotPixelSet::empty(SENSOR)).unwrap();
        assert_eq!(stats, want_stats);
        let mut f = FramesFile::open(&dest).unwrap();
        assert_eq!(f.len(), want.places.len());
        assert!(f.len() > 10);
        assert_eq!(f.places(), want.places);
        assert_eq!(f.params(), &params);
        assert_eq!(f.sensor(), SENSOR);
        assert_eq!(f.channels(), params.polarity.channels());
        assert_eq!(f.time_unit(), TimeUnit::Us);
        assert_eq!(f.source_checksum(), "sha-of-source");
        assert_eq!(f.cache_key(), "key123");
        assert_eq!(f.dtype(), "uint16");
        assert_eq!(f.stats(), &stats);
        let n = f.channels() * SENSOR.pixels();
        let mut buf = Vec::new();
        for i in 0..f.len() {
            f.read_frame(i, &mut buf).unwrap();
            assert_eq!(buf, want.counts[i * n..(i + 1) * n], "frame {i}");
        }
        assert!(f.read_frame(f.len(), &mut buf).is_err());
        // no temporary files left beside the result
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

#[test]
fn counts_above_u16_are_stored_as_u32() {
    let dir = tempfile::tempdir().unwrap();
    let sensor = SensorSize::new(3, 2);
    let mut ev = EventChunk::default();
    // frame 0: small counts; frame 1: 70_000 events on one pixel; then one event to close it.
    ev.push(0, 0, 0, 1);
    for i in 0..70_000 {
        ev.push(1000 + i / 100, 2, 1, 0);
    }
    ev.push(5000, 1, 1, 1);
    let dest = dir.path().join("big.h5");
    build_frames_file(
        &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(sensor))),
        &FrameParams::time_window(1.0),
        "x",
        "",
        &dest,
    )
    .unwrap();
    let mut f = FramesFile::open(&dest).unwrap();
    assert_eq!(f.dtype(), "uint32");
    assert_eq!(f.len(), 5); // windows [0,1000) .. [4000,5000)
    let mut buf = Vec::new();
    f.read_frame(0, &mut buf).unwrap();
    assert_eq!(buf, vec![0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0]);
    f.read_frame(1, &mut buf).unwrap();
    assert_eq!(buf[5], 70_000);
    assert_eq!(f.place(1).n_events, 70_000);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn not_a_frames_file_is_reported_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("junk.h5");
    std::fs::write(&p, b"not hdf5 at all").unwrap();
    let e = FramesFile::open(&p).unwrap_err().to_string();
    assert!(e.contains("junk.h5") && e.contains("HDF5"), "{e}");
    let p = dir.path().join("other.h5");
    hdf5::File::create(&p)
        .unwrap()
        .create_group("events")
        .unwrap();
    let e = FramesFile::open(&p).unwrap_err().to_string();
    assert!(e.contains("other.h5") && e.contains("/frames"), "{e}");
    let e = FramesFile::open(&dir.path().join("missing.h5"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.h5"), "{e}");
}

#[test]
fn a_recording_shorter_than_one_window_gives_an_empty_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut ev = EventChunk::default();
    ev.push(0, 0, 0, 1);
    ev.push(10, 1, 0, 1);
    let dest = dir.path().join("empty.h5");
    build_frames_file(
        &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Ms, Some(SENSOR))),
        &FrameParams::time_window(33.0),
        "x",
        "",
        &dest,
    )
    .unwrap();
    let f = FramesFile::open(&dest).unwrap();
    assert_eq!(f.len(), 0);
    assert!(f.places().is_empty());
}

#[test]
fn building_twice_gives_byte_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(9, 5000, SENSOR, &[]);
    let params = FrameParams::time_window(0.3);
    let mut bytes = Vec::new();
    for name in ["a.h5", "b.h5"] {
        let dest = dir.path().join(name);
        build_frames_file(
            &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR))),
            &params,
            "s",
            "k",
            &dest,
        )
        .unwrap();
        bytes.push(std::fs::read(&dest).unwrap());
    }
    assert!(
        bytes[0] == bytes[1],
        "frames files must not depend on when they were written"
    );
}
