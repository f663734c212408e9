//! The parallel path (`generate_frames_parallel_with`) against the sequential builder on
//! plain recordings of several HDF5 chunks: the same frames, places, window indices and
//! statistics for every mode, and bad events named the same way; no hang when a worker or
//! the sink fails.

mod common;

use common::parallel::{
    assert_sink_failures_stop_every_worker, hot_list, mode_matrix, open, options, same_calls,
    write_standard, Calls, HOT, MODES, SENSOR,
};
use common::random_stream;
use eventlab_core::units::Quantity;
use eventlab_core::{EventChunk, FrameAccess, MemoryFrames, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventReader};
use eventlab_frames::{
    build_frames_file, generate_frames, generate_frames_parallel_with, runs_in_parallel, FrameMode,
    FrameParams, FramesFile, HotPixelSet, ParallelOptions, PolarityMode, StartOffset,
};
use std::path::{Path, PathBuf};

/// Writes `ev` as a standard file without compression, `chunk` events per HDF5 chunk.
fn write_plain(dir: &Path, name: &str, ev: &EventChunk, chunk: usize) -> PathBuf {
    write_standard(dir, name, ev, Compression::None, chunk)
}

#[test]
fn parallel_equals_the_sequential_builder_in_every_mode() {
    let dir = tempfile::tempdir().unwrap();
    let n = 300_000;
    let ev = random_stream(11, n, SENSOR, &HOT);
    // HDF5 chunks that are and are not multiples of the workers' reads.
    let files = [
        write_plain(dir.path(), "a.h5", &ev, 65_536),
        write_plain(dir.path(), "b.h5", &ev, 100_003),
    ];
    let list = hot_list(dir.path());
    let offsets = [
        StartOffset::default(),
        StartOffset::AfterFirstEvent(Quantity {
            value: 2.5,
            unit: TimeUnit::S,
        }),
        StartOffset::Absolute(Quantity {
            value: 1.0,
            unit: TimeUnit::S,
        }),
    ];
    let settings = [
        (PolarityMode::Split, false, 0.0),
        (PolarityMode::Summed, false, 0.0),
        (PolarityMode::Split, true, 0.0),
        (PolarityMode::Summed, true, 0.004),
        (PolarityMode::Split, false, 0.5),
    ];
    let (mut cases, mut empty, mut wide, mut narrow) = (0, 0, 0, 0);
    for (fi, params, hot_set) in mode_matrix(files.len(), &MODES, &offsets, &settings, &list) {
        let file = &files[fi];
        let hot = params.hot_pixels.list_file.is_some();
        let mode = params.mode;
        let mut want = Calls::default();
        let want_stats =
            generate_frames(&mut open(file), &params, hot_set.clone(), &mut want).unwrap();
        let counted_with_hot = hot && matches!(mode, FrameMode::EventCount { .. });
        for workers in [2, 3] {
            let mut reader = open(file);
            assert_eq!(
                runs_in_parallel(&mut reader, &params, &hot_set, options(workers)),
                !counted_with_hot,
                "{params:?}"
            );
            let mut got = Calls::default();
            let got_stats = generate_frames_parallel_with(
                &mut reader,
                &params,
                hot_set.clone(),
                &mut got,
                options(workers),
            )
            .unwrap();
            assert_eq!(got_stats, want_stats, "{params:?}, {workers} workers");
            assert!(
                same_calls(&got, &want),
                "frames differ for {params:?}, {workers} workers"
            );
            assert_eq!(reader.position(), reader.len());
            if !counted_with_hot {
                narrow += got.narrow_calls;
                wide += got.places.len() - got.narrow_calls;
            }
        }
        empty += want.places.iter().filter(|p| p.n_events == 0).count();
        cases += 1;
    }
    assert!(cases >= 90, "{cases}");
    assert!(empty >= 100, "empty windows: {empty}");
    assert!(wide >= 4, "frames counted in 32 bits: {wide}");
    assert!(narrow >= 1000, "frames counted in 16 bits: {narrow}");
}

/// A pixel with more than 65,535 events in one frame: counted in 32 bits, stored as
/// uint32, equal to the sequential frames.
#[test]
fn counts_above_65535_in_one_pixel_are_exact_and_stored_as_uint32() {
    let dir = tempfile::tempdir().unwrap();
    let mut ev = EventChunk::default();
    // Long enough for build_frames_file to take the parallel path with default options.
    let n = eventlab_frames::parallel::MIN_PARALLEL_EVENTS as i64 + 1000;
    for i in 0..n {
        let (x, y) = if i % 5 == 0 { (2, 7) } else { (5, 5) };
        ev.push(i, x, y, (i % 2) as u8);
    }
    let file = write_plain(dir.path(), "dense.h5", &ev, 1 << 18);
    let params = FrameParams {
        polarity: PolarityMode::Summed,
        ..FrameParams::event_count(150_000)
    };
    let mut want = MemoryFrames {
        sensor: SENSOR,
        channels: 1,
        places: vec![],
        counts: vec![],
    };
    generate_frames(
        &mut open(&file),
        &params,
        HotPixelSet::empty(SENSOR),
        &mut want,
    )
    .unwrap();
    assert!(want.counts.iter().any(|&c| c > 65_535));
    let mut reader = open(&file);
    assert!(
        runs_in_parallel(
            &mut reader,
            &params,
            &HotPixelSet::empty(SENSOR),
            ParallelOptions::default()
        ) || ParallelOptions::default().workers < 2
    );
    let out = dir.path().join("frames.h5");
    let (path, _) = build_frames_file(&mut || Ok(open(&file)), &params, "x", "", &out).unwrap();
    let mut frames = FramesFile::open(&path).unwrap();
    assert_eq!(frames.dtype(), "uint32");
    assert_eq!(frames.places(), want.places);
    let mut got = Vec::new();
    for i in 0..want.places.len() {
        let mut one = Vec::new();
        frames.read_frame(i, &mut one).unwrap();
        got.extend(one);
    }
    assert!(got == want.counts);
}

/// Byte offset in the (unfiltered) file of event `index` of dataset `name`.
fn byte_offset(path: &Path, name: &str, index: u64) -> u64 {
    let file = hdf5::File::open(path).unwrap();
    let ds = file.dataset(name).unwrap();
    let size = ds.dtype().unwrap().size() as u64;
    let chunk = ds.chunk().unwrap()[0] as u64;
    let info = (0..ds.num_chunks().unwrap())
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

/// Bad events written into the file itself (at a chunk's first event, deep inside one,
/// near the end, before the start tick) give the same error, naming the same event, on
/// both paths, in both modes.
#[test]
fn bad_events_are_named_like_the_sequential_builder_names_them() {
    let dir = tempfile::tempdir().unwrap();
    let n = 200_000;
    let good = random_stream(5, n, SENSOR, &[]);
    let chunk = 65_536;
    type Spoil = fn(&Path, &EventChunk, usize);
    let backwards: Spoil = |f, e, i| {
        let at = byte_offset(f, "/events/t", i as u64);
        patch(f, at, &(e.t[i - 1] - 1).to_le_bytes());
    };
    let cases: [(usize, Spoil, &str); 6] = [
        (chunk * 2, backwards, "backwards at event"),
        (chunk * 2 + 4321, backwards, "backwards at event"),
        (n - 1, backwards, "backwards at event"),
        (
            n - 7,
            |f, _, i| patch(f, byte_offset(f, "/events/p", i as u64), &[2]),
            "polarity",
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
            "outside the 16x8 sensor",
        ),
        (
            3,
            |f, _, i| {
                patch(
                    f,
                    byte_offset(f, "/events/x", i as u64),
                    &99u16.to_le_bytes(),
                )
            },
            "outside the 16x8 sensor",
        ),
    ];
    let late_start = FrameParams {
        start_offset: StartOffset::AfterFirstEvent(Quantity {
            value: 0.5,
            unit: TimeUnit::S,
        }),
        ..FrameParams::time_window(2.0)
    };
    for (ci, (index, spoil, what)) in cases.into_iter().enumerate() {
        let file = write_plain(dir.path(), &format!("bad{ci}.h5"), &good, chunk);
        spoil(&file, &good, index);
        let all_params = [
            FrameParams::event_count(5000),
            FrameParams::time_window(0.5),
            late_start.clone(),
        ];
        for params in all_params {
            let single = generate_frames(
                &mut open(&file),
                &params,
                HotPixelSet::empty(SENSOR),
                &mut Calls::default(),
            )
            .unwrap_err();
            let parallel = generate_frames_parallel_with(
                &mut open(&file),
                &params,
                HotPixelSet::empty(SENSOR),
                &mut Calls::default(),
                options(2),
            )
            .unwrap_err();
            let msg = parallel.to_string();
            assert_eq!(msg, single.to_string(), "{params:?}");
            assert!(msg.contains(what), "{msg}");
            let named = [format!("event {index} "), format!("[{index}]")];
            assert!(named.iter().any(|n| msg.contains(n)), "{msg}");
        }
    }
}

/// The sink's error ends the run with that error, and a panicking sink neither hangs the
/// other workers nor goes unnoticed: the panic reaches the caller, as from the sequential
/// builder.
#[test]
fn a_failing_or_panicking_sink_stops_every_worker() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(9, 100_000, SENSOR, &[]);
    let file = write_plain(dir.path(), "s.h5", &ev, 65_536);
    assert_sink_failures_stop_every_worker(&file);
}

/// Several bad events in one file: every path (sequential, prefetching, parallel on 2 and
/// 3 workers) names the first one in the stream, whatever is wrong with it and whatever
/// their chunking.
#[test]
fn the_first_of_several_bad_events_is_named_by_every_path() {
    let dir = tempfile::tempdir().unwrap();
    let n = 300_000;
    let good = random_stream(21, n, SENSOR, &[]);
    let x_at = |f: &Path, i: usize| {
        patch(
            f,
            byte_offset(f, "/events/x", i as u64),
            &99u16.to_le_bytes(),
        )
    };
    let y_at = |f: &Path, i: usize| {
        patch(
            f,
            byte_offset(f, "/events/y", i as u64),
            &8u16.to_le_bytes(),
        )
    };
    let t_at = |f: &Path, i: usize| {
        let at = byte_offset(f, "/events/t", i as u64);
        patch(f, at, &(good.t[i - 1] - 1).to_le_bytes());
    };
    type Spoil<'a> = Box<dyn Fn(&Path) + 'a>;
    // (spoil, the event to be named, what the message says)
    let cases: Vec<(Spoil<'_>, usize, &str)> = vec![
        (
            Box::new(|f| {
                y_at(f, 70_005);
                x_at(f, 70_000);
            }),
            70_000,
            "outside",
        ),
        (
            Box::new(|f| {
                x_at(f, 150_000);
                t_at(f, 150_100);
            }),
            150_000,
            "outside",
        ),
        (
            Box::new(|f| {
                t_at(f, 150_000);
                x_at(f, 150_050);
            }),
            150_000,
            "backwards",
        ),
        (
            Box::new(|f| {
                t_at(f, 200_000);
                x_at(f, 200_000);
            }),
            200_000,
            "outside",
        ),
        (
            Box::new(|f| {
                x_at(f, 1_000);
                y_at(f, 290_000);
                t_at(f, 5_000);
            }),
            1_000,
            "outside",
        ),
        (
            Box::new(|f| {
                t_at(f, 262_144);
                y_at(f, 262_200);
            }),
            262_144,
            "backwards",
        ),
    ];
    for (ci, (spoil, index, what)) in cases.iter().enumerate() {
        let file = write_plain(dir.path(), &format!("multi{ci}.h5"), &good, 65_536);
        spoil(&file);
        for params in [
            FrameParams::time_window(20.0),
            FrameParams::time_window(4000.0),
            FrameParams::event_count(7_000),
        ] {
            let hot = || HotPixelSet::empty(SENSOR);
            let sequential =
                generate_frames(&mut open(&file), &params, hot(), &mut Calls::default())
                    .unwrap_err()
                    .to_string();
            let prefetched = eventlab_frames::generate_frames_prefetched(
                &mut open(&file),
                &params,
                hot(),
                &mut Calls::default(),
            )
            .unwrap_err()
            .to_string();
            assert_eq!(prefetched, sequential, "case {ci}, {params:?}");
            assert!(
                sequential.contains(&format!("event {index} ")),
                "{sequential}"
            );
            assert!(sequential.contains(what), "{sequential}");
            for workers in [2, 3] {
                let mut sink = Calls::default();
                let parallel = generate_frames_parallel_with(
                    &mut open(&file),
                    &params,
                    hot(),
                    &mut sink,
                    options(workers),
                )
                .unwrap_err()
                .to_string();
                assert_eq!(
                    parallel, sequential,
                    "case {ci}, {params:?}, {workers} workers"
                );
            }
        }
    }
}

/// A reader whose own streaming checks are on goes through the pipeline, so its errors
/// (with file indices and the reader's words) are the ones reported.
#[test]
fn a_reader_with_its_own_checks_on_is_framed_by_the_pipeline() {
    let dir = tempfile::tempdir().unwrap();
    let good = random_stream(3, 50_000, SENSOR, &[]);
    let file = write_plain(dir.path(), "c.h5", &good, 65_536);
    patch(
        &file,
        byte_offset(&file, "/events/y", 777),
        &8u16.to_le_bytes(),
    );
    let params = FrameParams::time_window(1.0);
    let mut checked = EventReader::open(&file).unwrap();
    assert!(checked.stream_checks());
    assert!(!runs_in_parallel(
        &mut checked,
        &params,
        &HotPixelSet::empty(SENSOR),
        options(2)
    ));
    assert!(runs_in_parallel(
        &mut open(&file),
        &params,
        &HotPixelSet::empty(SENSOR),
        options(2)
    ));
    let want = generate_frames(
        &mut EventReader::open(&file).unwrap(),
        &params,
        HotPixelSet::empty(SENSOR),
        &mut Calls::default(),
    )
    .unwrap_err()
    .to_string();
    let got = generate_frames_parallel_with(
        &mut checked,
        &params,
        HotPixelSet::empty(SENSOR),
        &mut Calls::default(),
        options(2),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(got, want);
    assert!(got.contains("777"), "{got}");
}

/// Plain files in foreign layouts, read in place: Event-LAB's (`t` u64 nanoseconds, `p`
/// bool, chunked) and DSEC's (`t` u32 microseconds plus `/t_offset`, contiguous), whose
/// values go through the reader's conversions on the parallel path too.
#[test]
fn foreign_plain_layouts_give_the_sequential_frames() {
    use eventlab_events::LayoutMapping;
    let dir = tempfile::tempdir().unwrap();
    let sensor = SensorSize::new(640, 480);
    let ev = random_stream(17, 120_000, sensor, &[]);
    let t0 = ev.t[0];
    let v0 = dir.path().join("eventlab_v0.h5");
    let dsec = dir.path().join("dsec.h5");
    {
        let f = hdf5::File::create(&v0).unwrap();
        f.create_group("events").unwrap();
        let t_ns: Vec<u64> = ev.t.iter().map(|&t| (t - t0) as u64 * 1000 + 7).collect();
        let p: Vec<bool> = ev.p.iter().map(|&p| p == 1).collect();
        let chunked = || f.new_dataset_builder().chunk(30_000);
        chunked().with_data(&ev.x).create("events/x").unwrap();
        chunked().with_data(&ev.y).create("events/y").unwrap();
        chunked().with_data(&t_ns).create("events/t").unwrap();
        chunked().with_data(&p).create("events/p").unwrap();
    }
    {
        let f = hdf5::File::create(&dsec).unwrap();
        f.create_group("events").unwrap();
        let t_us: Vec<u32> = ev.t.iter().map(|&t| (t - t0) as u32).collect();
        let plain = || f.new_dataset_builder();
        plain().with_data(&ev.x).create("events/x").unwrap();
        plain().with_data(&ev.y).create("events/y").unwrap();
        plain().with_data(&t_us).create("events/t").unwrap();
        plain().with_data(&ev.p).create("events/p").unwrap();
        f.new_dataset::<i64>()
            .create("t_offset")
            .unwrap()
            .write_scalar(&1_000_000_123i64)
            .unwrap();
    }
    let mut v0_mapping = LayoutMapping::eventlab_v0();
    v0_mapping.sensor = Some(sensor);
    let files = [(v0, v0_mapping), (dsec, LayoutMapping::dsec())];
    for (file, mapping) in &files {
        let open = || {
            let mut r = EventReader::open_with(file, mapping).unwrap();
            r.set_stream_checks(false);
            r
        };
        for params in [
            FrameParams::time_window(3.0),
            FrameParams {
                polarity: PolarityMode::Summed,
                ..FrameParams::event_count(4_000)
            },
        ] {
            let hot = || HotPixelSet::empty(sensor);
            let mut want = Calls::default();
            let want_stats = generate_frames(&mut open(), &params, hot(), &mut want).unwrap();
            let mut reader = open();
            assert!(
                runs_in_parallel(&mut reader, &params, &hot(), options(2)),
                "{}",
                file.display()
            );
            let mut got = Calls::default();
            let got_stats =
                generate_frames_parallel_with(&mut reader, &params, hot(), &mut got, options(2))
                    .unwrap();
            assert_eq!(got_stats, want_stats, "{}", file.display());
            assert!(same_calls(&got, &want), "{}: frames differ", file.display());
            assert!(want.places.len() > 20);
        }
    }
}
