//! The compressed path of `generate_frames_parallel_with` (workers decoding whole chunks,
//! framing them in order with the sequential builder) against the sequential builder: the
//! same frames, places, window indices and statistics for every mode, bad events and
//! corrupt chunks reported alike, no hang when the sink fails, foreign compressed layouts
//! converted alike.

mod common;

use common::parallel::{
    assert_sink_failures_stop_every_worker, hot_list, mode_matrix, open, options, same_calls,
    write_standard, Calls, HOT, MODES, SENSOR,
};
use common::random_stream;
use eventlab_core::units::Quantity;
use eventlab_core::{EventChunk, TimeUnit};
use eventlab_events::{Compression, EventReader, LayoutMapping};
use eventlab_frames::{
    generate_frames, generate_frames_parallel_with, runs_in_parallel, FrameParams, HotPixelSet,
    PolarityMode, StartOffset,
};
use std::path::{Path, PathBuf};

/// Writes `ev` as a standard file with shuffle + deflate, `chunk` events per HDF5 chunk.
fn write_gzip(dir: &Path, name: &str, ev: &EventChunk, chunk: usize) -> PathBuf {
    write_standard(dir, name, ev, Compression::Deflate { level: 1 }, chunk)
}

#[test]
fn compressed_files_give_the_sequential_frames_in_every_mode() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(31, 250_000, SENSOR, &HOT);
    // Many small chunks (frames spanning dozens of them), and chunks that do not divide
    // the stream (a short last chunk).
    let files = [
        write_gzip(dir.path(), "a.h5", &ev, 4_096),
        write_gzip(dir.path(), "b.h5", &ev, 100_003),
    ];
    let list = hot_list(dir.path());
    let offsets = [
        StartOffset::default(),
        StartOffset::AfterFirstEvent(Quantity {
            value: 2.5,
            unit: TimeUnit::S,
        }),
    ];
    let settings = [
        (PolarityMode::Split, false, 0.0),
        (PolarityMode::Summed, true, 0.0),
        (PolarityMode::Split, true, 0.004),
    ];
    let (mut cases, mut empty) = (0, 0);
    for (fi, params, hot_set) in mode_matrix(files.len(), &MODES, &offsets, &settings, &list) {
        let file = &files[fi];
        let mut want = Calls::default();
        let want_stats =
            generate_frames(&mut open(file), &params, hot_set.clone(), &mut want).unwrap();
        for workers in [2, 3] {
            let mut reader = open(file);
            // Event counts with hot pixels too: the builder frames every chunk.
            assert!(
                runs_in_parallel(&mut reader, &params, &hot_set, options(workers)),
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
        }
        empty += want.places.iter().filter(|p| p.n_events == 0).count();
        cases += 1;
    }
    assert!(cases >= 40, "{cases}");
    assert!(empty >= 100, "empty windows: {empty}");
}

/// Writes an Event-LAB-layout file (`t` u64 ns, `p` bool) whose columns are compressed
/// with `filters` (deflate or LZF, with shuffle), `chunk` events per chunk. Written with
/// libhdf5 directly, so the events may be bad.
fn write_v0(path: &Path, ev: &EventChunk, chunk: usize, lzf: bool) {
    let f = hdf5::File::create(path).unwrap();
    f.create_group("events").unwrap();
    let t0 = ev.t.iter().copied().min().unwrap_or(0);
    let t_ns: Vec<u64> = ev.t.iter().map(|&t| (t - t0) as u64 * 1000 + 7).collect();
    let p: Vec<bool> = ev.p.iter().map(|&p| p == 1).collect();
    let compressed = || {
        let b = f.new_dataset_builder().chunk(chunk).shuffle();
        if lzf {
            b.lzf()
        } else {
            b.deflate(3)
        }
    };
    compressed().with_data(&ev.x).create("events/x").unwrap();
    compressed().with_data(&ev.y).create("events/y").unwrap();
    compressed().with_data(&t_ns).create("events/t").unwrap();
    compressed().with_data(&p).create("events/p").unwrap();
}

/// Writes `ev` in the standard layout with shuffle + deflate, `chunk` events per chunk,
/// through libhdf5 directly (the standard writer refuses bad events).
fn write_standard_unchecked(path: &Path, ev: &EventChunk, chunk: usize) {
    use hdf5::types::VarLenUnicode;
    let f = hdf5::File::create(path).unwrap();
    let g = f.create_group("events").unwrap();
    let text = |name: &str, value: &str| {
        let v: VarLenUnicode = value.parse().unwrap();
        let a = g
            .new_attr::<VarLenUnicode>()
            .shape(())
            .create(name)
            .unwrap();
        a.write_scalar(&v).unwrap();
    };
    let int = |name: &str, value: i64| {
        let a = g.new_attr::<i64>().shape(()).create(name).unwrap();
        a.write_scalar(&value).unwrap();
    };
    int("eventlab_format", eventlab_events::FORMAT_VERSION);
    text("time_unit", "us");
    int("width", i64::from(SENSOR.width));
    int("height", i64::from(SENSOR.height));
    text("camera", "test");
    text("source_file", "");
    text("source_sha256", "");
    let gz = || f.new_dataset_builder().chunk(chunk).shuffle().deflate(1);
    gz().with_data(&ev.t).create("events/t").unwrap();
    gz().with_data(&ev.x).create("events/x").unwrap();
    gz().with_data(&ev.y).create("events/y").unwrap();
    gz().with_data(&ev.p).create("events/p").unwrap();
}

fn v0_mapping() -> LayoutMapping {
    let mut m = LayoutMapping::eventlab_v0();
    m.sensor = Some(SENSOR);
    m
}

fn open_v0(path: &Path) -> EventReader {
    let mut r = EventReader::open_with(path, &v0_mapping()).unwrap();
    r.set_stream_checks(false);
    r
}

/// Foreign compressed layouts, read in place: the values go through the reader's
/// conversions (nanoseconds to the stream's ticks, bool polarity) on the compressed path
/// too.
#[test]
fn foreign_compressed_layouts_give_the_sequential_frames() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(41, 120_000, SENSOR, &[]);
    for lzf in [false, true] {
        let file = dir.path().join(format!("v0-{lzf}.h5"));
        write_v0(&file, &ev, 7_000, lzf);
        for params in [
            FrameParams::time_window(3.0),
            FrameParams {
                polarity: PolarityMode::Summed,
                ..FrameParams::event_count(4_000)
            },
        ] {
            let hot = || HotPixelSet::empty(SENSOR);
            let mut want = Calls::default();
            let want_stats =
                generate_frames(&mut open_v0(&file), &params, hot(), &mut want).unwrap();
            let mut reader = open_v0(&file);
            assert!(runs_in_parallel(&mut reader, &params, &hot(), options(2)));
            let mut got = Calls::default();
            let got_stats =
                generate_frames_parallel_with(&mut reader, &params, hot(), &mut got, options(2))
                    .unwrap();
            assert_eq!(got_stats, want_stats, "lzf {lzf}");
            assert!(same_calls(&got, &want), "lzf {lzf}: frames differ");
            assert!(want.places.len() > 20);
        }
    }
}

/// Several bad events in a compressed file: the compressed path names the first one in
/// the stream, in the sequential builder's words, whatever is wrong with it.
#[test]
fn bad_events_in_compressed_files_are_named_like_the_sequential_builder_names_them() {
    let dir = tempfile::tempdir().unwrap();
    let good = random_stream(43, 100_000, SENSOR, &[]);
    type Spoil = fn(&mut EventChunk);
    // (spoil, the event to be named, what the message says)
    let cases: [(Spoil, usize, &str); 6] = [
        (
            |e| {
                e.y[70_005] = 8;
                e.x[70_000] = 99;
            },
            70_000,
            "outside",
        ),
        (
            |e| {
                e.t[50_000] = e.t[49_999] - 1;
                e.x[50_050] = 99;
            },
            50_000,
            "backwards",
        ),
        // At a chunk's first event (chunks of 7,000), both wrong: values win.
        (
            |e| {
                e.t[21_000] = e.t[20_999] - 1;
                e.x[21_000] = 99;
            },
            21_000,
            "outside",
        ),
        // Backwards at a chunk's first event, a bad value later in the same chunk.
        (
            |e| {
                e.t[28_000] = e.t[27_999] - 1;
                e.y[28_003] = 9;
            },
            28_000,
            "backwards",
        ),
        // Found by the reader's conversion (named by its dataset and index).
        (|e| e.p[99_990] = 2, 99_990, "polarity"),
        (|e| e.t[99_999] = e.t[99_998] - 1, 99_999, "backwards"),
    ];
    for (ci, (spoil, index, what)) in cases.into_iter().enumerate() {
        let mut bad = good.clone();
        spoil(&mut bad);
        let file = dir.path().join(format!("bad{ci}.h5"));
        write_standard_unchecked(&file, &bad, 7_000);
        for params in [
            FrameParams::time_window(20.0),
            FrameParams::time_window(4000.0),
            FrameParams::event_count(3_000),
        ] {
            let hot = || HotPixelSet::empty(SENSOR);
            let sequential =
                generate_frames(&mut open(&file), &params, hot(), &mut Calls::default())
                    .unwrap_err()
                    .to_string();
            let named = [format!("event {index} "), format!("[{index}]")];
            assert!(named.iter().any(|n| sequential.contains(n)), "{sequential}");
            assert!(sequential.contains(what), "{sequential}");
            for workers in [2, 3] {
                let mut reader = open(&file);
                assert!(runs_in_parallel(
                    &mut reader,
                    &params,
                    &hot(),
                    options(workers)
                ));
                let parallel = generate_frames_parallel_with(
                    &mut reader,
                    &params,
                    hot(),
                    &mut Calls::default(),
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

/// A chunk whose stored bytes are garbage: the run fails with the reader's error for that
/// chunk (file, dataset, chunk, byte offset), after frames before it were given.
#[test]
fn a_corrupt_chunk_is_reported_like_the_reader_reports_it() {
    use std::os::unix::fs::FileExt;
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(47, 100_000, SENSOR, &[]);
    let file = write_gzip(dir.path(), "corrupt.h5", &ev, 8_192);
    let chunk = 10u64;
    let info = {
        let f = hdf5::File::open(&file).unwrap();
        let ds = f.dataset("events/x").unwrap();
        (0..ds.num_chunks().unwrap())
            .map(|i| ds.chunk_info(i).unwrap())
            .find(|c| c.offset[0] == chunk * 8_192)
            .unwrap()
    };
    let garbage: Vec<u8> = (0..info.size).map(|i| (i * 37 % 251) as u8).collect();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&file)
        .unwrap()
        .write_all_at(&garbage, info.addr)
        .unwrap();
    let params = FrameParams::event_count(1_000);
    let hot = || HotPixelSet::empty(SENSOR);
    let sequential = generate_frames(&mut open(&file), &params, hot(), &mut Calls::default())
        .unwrap_err()
        .to_string();
    assert!(sequential.contains("corrupt.h5"), "{sequential}");
    assert!(sequential.contains(&info.addr.to_string()), "{sequential}");
    for workers in [2, 3] {
        let mut reader = open(&file);
        assert!(runs_in_parallel(
            &mut reader,
            &params,
            &hot(),
            options(workers)
        ));
        let mut sink = Calls::default();
        let parallel =
            generate_frames_parallel_with(&mut reader, &params, hot(), &mut sink, options(workers))
                .unwrap_err()
                .to_string();
        assert_eq!(parallel, sequential, "{workers} workers");
        // Frames before the corrupt chunk's claim were given, none reaching into the chunk.
        assert!(!sink.places.is_empty());
        let corrupt_t = ev.t[(chunk * 8_192) as usize];
        assert!(sink.places.iter().all(|p| p.t_end <= corrupt_t));
    }
}

/// The sink's error ends the run with that error and no frame after it; a panicking sink
/// neither hangs the other workers nor goes unnoticed.
#[test]
fn a_failing_or_panicking_sink_stops_every_worker_on_compressed_files() {
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(49, 100_000, SENSOR, &[]);
    let file = write_gzip(dir.path(), "s.h5", &ev, 4_096);
    assert_sink_failures_stop_every_worker(&file);
}

/// A reader that has handed out some events (the stream starts inside a chunk), files of
/// one chunk (left to the pipeline) and of fewer chunks than workers.
#[test]
fn partial_streams_and_few_chunks_give_the_sequential_frames() {
    use eventlab_core::EventSource;
    let dir = tempfile::tempdir().unwrap();
    let ev = random_stream(53, 60_000, SENSOR, &[]);
    let params = FrameParams::time_window(2.0);
    let hot = || HotPixelSet::empty(SENSOR);
    let frames = |file: &Path, skip: usize, workers: usize| {
        let advanced = || {
            let mut r = open(file);
            let mut c = EventChunk::default();
            if skip > 0 {
                r.next_chunk(&mut c, skip).unwrap();
            }
            r
        };
        let mut want = Calls::default();
        let want_stats = generate_frames(&mut advanced(), &params, hot(), &mut want).unwrap();
        let mut reader = advanced();
        let parallel = runs_in_parallel(&mut reader, &params, &hot(), options(workers));
        let mut got = Calls::default();
        let got_stats =
            generate_frames_parallel_with(&mut reader, &params, hot(), &mut got, options(workers))
                .unwrap();
        assert_eq!(got_stats, want_stats);
        assert!(same_calls(&got, &want));
        assert!(want.places.len() > 10);
        parallel
    };
    let small = write_gzip(dir.path(), "small.h5", &ev, 1_000);
    assert!(frames(&small, 2_345, 2), "from inside a chunk");
    let three_left = write_gzip(dir.path(), "left.h5", &ev, 20_000);
    assert!(
        !frames(&three_left, 41_000, 2),
        "one chunk left: the pipeline"
    );
    let one = write_gzip(dir.path(), "one.h5", &ev, 60_000);
    assert!(!frames(&one, 0, 2), "a single chunk goes to the pipeline");
    let three = write_gzip(dir.path(), "three.h5", &ev, 20_000);
    assert!(frames(&three, 0, 4), "three chunks, four workers");
}
