//! The two-worker path (`generate_frames_two_workers`, taken by `generate_frames_prefetched`
//! on plain event files) against the single-threaded path on multi-block recordings: same
//! frames, same statistics, and bad events named the same way.

mod common;

use common::random_stream;
use eventlab_core::units::Quantity;
use eventlab_core::{EventChunk, MemoryFrames, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventFileMeta, EventReader, StandardWriter, WriteOptions};
use eventlab_frames::generate::DEFAULT_CHUNK_EVENTS;
use eventlab_frames::{
    generate_frames, generate_frames_prefetched, generate_frames_two_workers, FrameMode,
    FrameParams, HotPixelParams, HotPixelSet, PolarityMode, StartOffset,
};
use std::path::{Path, PathBuf};

const SENSOR: SensorSize = SensorSize::new(16, 8);
const HOT: [(u16, u16); 2] = [(3, 1), (15, 7)];

/// Writes `ev` as a standard file without compression, `chunk` events per HDF5 chunk.
fn write_plain(dir: &Path, name: &str, ev: &EventChunk, chunk: usize) -> PathBuf {
    let path = dir.join(name);
    let meta = EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor: SENSOR,
        camera: "test".into(),
        source_file: String::new(),
        source_sha256: String::new(),
    };
    let options = WriteOptions {
        compression: Compression::None,
        chunk_events: chunk,
    };
    let mut w = StandardWriter::create_with(&path, &meta, &options).unwrap();
    w.append(ev).unwrap();
    w.finish().unwrap();
    path
}

fn open(path: &Path, checks: bool) -> EventReader {
    let mut r = EventReader::open(path).unwrap();
    r.set_stream_checks(checks);
    r
}

fn sink(channels: usize) -> MemoryFrames {
    MemoryFrames {
        sensor: SENSOR,
        channels,
        places: vec![],
        counts: vec![],
    }
}

#[test]
fn two_workers_equal_the_single_threaded_path_on_multi_block_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let n = 2 * DEFAULT_CHUNK_EVENTS + 77_777;
    let ev = random_stream(11, n, SENSOR, &HOT);
    // The HDF5 chunk size need not match the blocks the workers read.
    let files = [
        write_plain(dir.path(), "a.h5", &ev, DEFAULT_CHUNK_EVENTS),
        write_plain(dir.path(), "b.h5", &ev, 100_003),
    ];
    let list = dir.path().join("hot.txt");
    std::fs::write(&list, "3, 1\n15, 7\n").unwrap();
    let edge = DEFAULT_CHUNK_EVENTS;
    let modes = [
        FrameMode::TimeWindow { window_ms: 0.05 },
        FrameMode::TimeWindow { window_ms: 1.0 },
        FrameMode::TimeWindow { window_ms: 3000.0 },
        FrameMode::EventCount {
            events_per_frame: 999,
        },
        FrameMode::EventCount {
            events_per_frame: 300_000,
        },
    ];
    let offsets = [
        StartOffset::default(),
        StartOffset::AfterFirstEvent(Quantity {
            value: 2.5,
            unit: TimeUnit::S,
        }),
    ];
    let (mut straddling, mut empty, mut cases) = (0, 0, 0);
    for (fi, file) in files.iter().enumerate() {
        for mode in modes {
            for offset in offsets {
                let settings = [
                    (PolarityMode::Split, false, 0.0),
                    (PolarityMode::Summed, false, 0.0),
                    (PolarityMode::Split, true, 0.0),
                    (PolarityMode::Summed, true, 0.004),
                ];
                for (si, (polarity, hot, filter)) in settings.into_iter().enumerate() {
                    {
                        if fi == 1 && (si > 0 || offset != StartOffset::default()) {
                            continue; // the second file checks placement; one setting is enough
                        }
                        let params = FrameParams {
                            mode,
                            start_offset: offset,
                            polarity,
                            hot_pixels: HotPixelParams {
                                list_file: hot.then(|| list.clone()),
                                detect: None,
                            },
                            filter_places_sec: filter,
                        };
                        let hot_set = if hot {
                            HotPixelSet::from_pixels(SENSOR, &HOT).unwrap()
                        } else {
                            HotPixelSet::empty(SENSOR)
                        };
                        let mut want = sink(polarity.channels());
                        let want_stats = generate_frames(
                            &mut open(file, false),
                            &params,
                            hot_set.clone(),
                            &mut want,
                        )
                        .unwrap();
                        let mut got = sink(polarity.channels());
                        let mut reader = open(file, false);
                        let got_stats = generate_frames_two_workers(
                            &mut reader,
                            &params,
                            hot_set.clone(),
                            &mut got,
                        )
                        .unwrap();
                        let counted_with_hot = hot && matches!(mode, FrameMode::EventCount { .. });
                        if counted_with_hot {
                            assert!(got_stats.is_none(), "{params:?} is sequential only");
                            continue;
                        }
                        let got_stats = got_stats.unwrap_or_else(|| panic!("{params:?}: declined"));
                        assert_eq!(got_stats, want_stats, "{params:?}");
                        assert_eq!(got.places, want.places, "{params:?}");
                        assert!(got.counts == want.counts, "counts differ for {params:?}");
                        assert_eq!(reader.position(), reader.len());
                        if fi == 1 {
                            // And through the public entry point, reader checks on.
                            let mut again = sink(polarity.channels());
                            generate_frames_prefetched(
                                &mut open(file, true),
                                &params,
                                hot_set,
                                &mut again,
                            )
                            .unwrap();
                            assert_eq!(again, want, "{params:?}");
                        }
                        straddling += want
                            .places
                            .iter()
                            .filter(|p| p.t_start <= ev.t[edge - 1] && ev.t[edge] < p.t_end)
                            .filter(|p| p.n_events > 0)
                            .count();
                        empty += want.places.iter().filter(|p| p.n_events == 0).count();
                        cases += 1;
                    }
                }
            }
        }
    }
    assert!(cases >= 30, "{cases}");
    assert!(straddling >= 20, "frames across a block edge: {straddling}");
    assert!(empty >= 100, "empty windows: {empty}");
}

/// Bytes of dataset `name` in the (unfiltered) file hold event `index` at this offset.
fn byte_offset(path: &Path, name: &str, index: u64) -> u64 {
    let file = hdf5::File::open(path).unwrap();
    let ds = file.dataset(name).unwrap();
    let size = ds.dtype().unwrap().size() as u64;
    let chunk = ds.chunk().unwrap()[0] as u64;
    let n_chunks = ds.num_chunks().unwrap();
    let info = (0..n_chunks)
        .map(|i| ds.chunk_info(i).unwrap())
        .find(|c| c.offset[0] == index / chunk * chunk)
        .unwrap();
    info.addr + (index % chunk) * size
}

fn patch(path: &Path, at: u64, bytes: &[u8]) {
    use std::os::unix::fs::FileExt;
    let f = std::fs::OpenOptions::new().write(true).open(path).unwrap();
    f.write_all_at(bytes, at).unwrap();
}

/// Bad events written into the file itself (first event of a later block, deep inside
/// one, near the end) give the same error, naming the same event, on both paths, with the
/// reader's streaming checks on and off.
#[test]
fn two_workers_reject_bad_events_like_the_single_threaded_path() {
    let dir = tempfile::tempdir().unwrap();
    let n = 3 * DEFAULT_CHUNK_EVENTS + 1000;
    let good = random_stream(5, n, SENSOR, &[]);
    let edge = DEFAULT_CHUNK_EVENTS * 2;
    type Spoil = fn(&Path, &EventChunk, usize);
    let cases: [(usize, Spoil, &str); 4] = [
        (
            edge,
            |f, e, i| {
                let at = byte_offset(f, "/events/t", i as u64);
                patch(f, at, &(e.t[i - 1] - 1).to_le_bytes());
            },
            "backwards at event",
        ),
        (
            edge + 4321,
            |f, e, i| {
                let at = byte_offset(f, "/events/t", i as u64);
                patch(f, at, &(e.t[i - 1] - 1).to_le_bytes());
            },
            "backwards at event",
        ),
        (
            n - 7,
            |f, _, i| patch(f, byte_offset(f, "/events/p", i as u64), &[2]),
            "2",
        ),
        (
            12_345,
            |f, _, i| {
                patch(
                    f,
                    byte_offset(f, "/events/y", i as u64),
                    &8u16.to_le_bytes(),
                )
            },
            "16x8",
        ),
    ];
    for (ci, (index, spoil, what)) in cases.into_iter().enumerate() {
        let file = write_plain(
            dir.path(),
            &format!("bad{ci}.h5"),
            &good,
            DEFAULT_CHUNK_EVENTS,
        );
        spoil(&file, &good, index);
        for checks in [false, true] {
            let params = if (ci + usize::from(checks)) % 2 == 0 {
                FrameParams::event_count(5000)
            } else {
                FrameParams::time_window(0.5)
            };
            {
                let mut s = sink(2);
                let single = generate_frames(
                    &mut open(&file, checks),
                    &params,
                    HotPixelSet::empty(SENSOR),
                    &mut s,
                )
                .unwrap_err();
                let mut s = sink(2);
                let two = generate_frames_two_workers(
                    &mut open(&file, checks),
                    &params,
                    HotPixelSet::empty(SENSOR),
                    &mut s,
                )
                .unwrap_err();
                let msg = two.to_string();
                assert_eq!(msg, single.to_string(), "checks {checks}");
                assert!(msg.contains(what), "{msg}");
                assert!(msg.contains(&index.to_string()), "{msg}");
            }
        }
    }
}
