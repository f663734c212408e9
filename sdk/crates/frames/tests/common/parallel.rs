//! Helpers of the parallel-path tests (`parallel.rs`, `parallel_compressed.rs`): files in
//! the standard layout, readers as the frames cache opens them, a sink that records every
//! call, and sinks that fail or panic.

use eventlab_core::{EventChunk, Place, SensorSize, TimeUnit};
use eventlab_events::{Compression, EventFileMeta, EventReader, StandardWriter, WriteOptions};
use eventlab_frames::{
    generate_frames_parallel_with, FrameMode, FrameParams, FrameSink, FramesError, HotPixelParams,
    HotPixelSet, ParallelOptions, PolarityMode, StartOffset,
};
use std::path::{Path, PathBuf};

pub const SENSOR: SensorSize = SensorSize::new(16, 8);
pub const HOT: [(u16, u16); 2] = [(3, 1), (15, 7)];

/// The modes of the equality tests (for streams of a few hundred thousand events).
pub const MODES: [FrameMode; 6] = [
    // Many empty windows in the silences.
    FrameMode::TimeWindow { window_ms: 0.05 },
    FrameMode::TimeWindow { window_ms: 1.0 },
    // Frames of more than 65,535 events (counted in 32 bits) and of several reads.
    FrameMode::TimeWindow { window_ms: 3000.0 },
    FrameMode::EventCount {
        events_per_frame: 999,
    },
    FrameMode::EventCount {
        events_per_frame: 70_000,
    },
    // Longer than the stream: only the partial frame, nothing emitted.
    FrameMode::EventCount {
        events_per_frame: 400_000,
    },
];

/// Writes the hot-pixel list file of [`HOT`] into `dir`.
pub fn hot_list(dir: &Path) -> PathBuf {
    let list = dir.join("hot.txt");
    std::fs::write(&list, "3, 1\n15, 7\n").unwrap();
    list
}

/// Writes `ev` as a standard file (sensor [`SENSOR`], microseconds), `chunk` events per
/// HDF5 chunk.
pub fn write_standard(
    dir: &Path,
    name: &str,
    ev: &EventChunk,
    compression: Compression,
    chunk: usize,
) -> PathBuf {
    let path = dir.join(name);
    let meta = EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor: SENSOR,
        camera: "test".into(),
        source_file: String::new(),
        source_sha256: String::new(),
    };
    let options = WriteOptions {
        compression,
        chunk_events: chunk,
    };
    let mut w = StandardWriter::create_with(&path, &meta, &options).unwrap();
    w.append(ev).unwrap();
    w.finish().unwrap();
    path
}

/// The reader as the frames cache opens it: its own streaming checks off.
pub fn open(path: &Path) -> EventReader {
    let mut r = EventReader::open(path).unwrap();
    r.set_stream_checks(false);
    r
}

/// `workers` workers, whatever the recording's length.
pub fn options(workers: usize) -> ParallelOptions {
    ParallelOptions {
        workers,
        min_events: 1,
    }
}

/// Records every call a sink gets, window index included.
#[derive(Debug, Default, PartialEq)]
pub struct Calls {
    pub places: Vec<Place>,
    pub window_index: Vec<u64>,
    pub counts: Vec<u32>,
    /// Frames given in 16 bits.
    pub narrow_calls: usize,
}

impl FrameSink for Calls {
    fn frame(&mut self, place: Place, k: u64, counts: &[u32]) -> Result<(), FramesError> {
        self.places.push(place);
        self.window_index.push(k);
        self.counts.extend_from_slice(counts);
        Ok(())
    }

    fn frame_u16(&mut self, place: Place, k: u64, counts: &[u16]) -> Result<(), FramesError> {
        self.narrow_calls += 1;
        self.places.push(place);
        self.window_index.push(k);
        self.counts.extend(counts.iter().map(|&c| u32::from(c)));
        Ok(())
    }
}

/// The same frames, places and window indices, in whatever width they were given.
pub fn same_calls(got: &Calls, want: &Calls) -> bool {
    got.places == want.places && got.window_index == want.window_index && got.counts == want.counts
}

/// A sink that fails, or panics, at frame 40.
pub struct Failing {
    pub seen: usize,
    pub panic: bool,
}

impl FrameSink for Failing {
    fn frame(&mut self, _: Place, _: u64, _: &[u32]) -> Result<(), FramesError> {
        self.seen += 1;
        if self.seen == 40 {
            if self.panic {
                panic!("sink panics on purpose");
            }
            return Err(FramesError::InvalidParams("the sink is full".into()));
        }
        Ok(())
    }

    fn frame_u16(&mut self, p: Place, k: u64, _: &[u16]) -> Result<(), FramesError> {
        self.frame(p, k, &[])
    }
}

/// On `file` (sensor [`SENSOR`], at least 40 frames of 1 ms and of 500 events), on three
/// workers: the sink's error ends the run with that error and no frame after it, and a
/// panicking sink neither hangs the other workers nor goes unnoticed (the panic reaches
/// the caller, as from the sequential builder).
pub fn assert_sink_failures_stop_every_worker(file: &Path) {
    for params in [FrameParams::time_window(1.0), FrameParams::event_count(500)] {
        let mut sink = Failing {
            seen: 0,
            panic: false,
        };
        let e = generate_frames_parallel_with(
            &mut open(file),
            &params,
            HotPixelSet::empty(SENSOR),
            &mut sink,
            options(3),
        )
        .unwrap_err();
        assert!(e.to_string().contains("the sink is full"), "{e}");
        assert_eq!(sink.seen, 40, "frames after the failure were given");
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut sink = Failing {
                seen: 0,
                panic: true,
            };
            generate_frames_parallel_with(
                &mut open(file),
                &params,
                HotPixelSet::empty(SENSOR),
                &mut sink,
                options(3),
            )
        }));
        let panic = outcome.expect_err("the sink's panic must reach the caller");
        let text = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        assert!(text.contains("on purpose"), "{text}");
    }
}

/// The mode matrix of the equality tests: every (mode, offset, setting) on file 0, and on
/// the other files the default offset with the first setting (they check chunk placement).
/// A setting is (polarity, hot pixels [`HOT`] listed in `list`, place subsampling in s).
/// Returns (file index, parameters, the hot-pixel set the builder is given).
pub fn mode_matrix(
    files: usize,
    modes: &[FrameMode],
    offsets: &[StartOffset],
    settings: &[(PolarityMode, bool, f64)],
    list: &Path,
) -> Vec<(usize, FrameParams, HotPixelSet)> {
    let mut cases = Vec::new();
    for fi in 0..files {
        for &mode in modes {
            for &start_offset in offsets {
                for (si, &(polarity, hot, filter)) in settings.iter().enumerate() {
                    if fi > 0 && (si > 0 || start_offset != StartOffset::default()) {
                        continue;
                    }
                    let params = FrameParams {
                        mode,
                        start_offset,
                        polarity,
                        hot_pixels: HotPixelParams {
                            list_file: hot.then(|| list.to_path_buf()),
                            detect: None,
                        },
                        filter_places_sec: filter,
                    };
                    let hot_set = if hot {
                        HotPixelSet::from_pixels(SENSOR, &HOT).unwrap()
                    } else {
                        HotPixelSet::empty(SENSOR)
                    };
                    cases.push((fi, params, hot_set));
                }
            }
        }
    }
    cases
}
