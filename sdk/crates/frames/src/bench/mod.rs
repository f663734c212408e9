//! The frame benchmark (`eventlab bench frames`, or
//! `cargo run --release -p eventlab-frames --example bench_frames`).
//!
//! Not a test: it measures, once, on one machine, eventlab's frame generation against its
//! peers and against the I/O floor, on the same file in the same run:
//! - **floor**: reading and decompressing the same datasets with the same reader
//!   (`eventlab_events::EventReader`, the one every consumer uses), in the same chunk size,
//!   with its streaming checks off, without framing — no framing over this reader can
//!   beat it;
//! - **floor, pread** (plain files): the same events read by the positioned reads the
//!   parallel workers make, on one thread; the goal's floor is the faster of the two
//!   single-thread reads;
//! - **floor, pread x2** (plain files): the same on two threads, each reading half, shown
//!   for scale: what reading alone costs when it, too, uses both cores;
//! - **floor, large reads** and **floor, chunks x2** (compressed files): the same events
//!   read by the reader in reads of four chunks (its parallel decoding then keeps both
//!   cores busy to the end of each read), and decoded chunk by chunk by two threads as the
//!   compressed framing path decodes them; the goal's floor for a compressed file is the
//!   fastest of its three reads;
//! - **read + checks**: the same read with the reader's checks on (sensor bounds, time
//!   order), what any consumer that needs checked events pays;
//! - **eventlab pipeline**: frames generated in memory by [`generate_frames_prefetched`]
//!   (one thread reads and checks time order, another checks values and counts), the
//!   path for sources other than eventlab's reader and for readers with their own checks
//!   on;
//! - **eventlab**: frames generated in memory as the frames cache generates them
//!   ([`generate_frames_parallel`]: on plain files every worker reads, checks and counts
//!   whole frames; on compressed files every worker decodes whole chunks and frames them
//!   in order), each event checked once;
//! - **eventlab → file**: the same, plus writing the frames HDF5 (compressed);
//! - **numpy**: `bench/numpy_frames.py`, the best honest numpy version (h5py reads the
//!   columns, one `np.bincount` per group of frames), checked to produce the same frames
//!   (same count, same checksum over every count);
//! - **tonic**: `tonic.transforms.ToFrame`, when importable (its own slicing rules).
//!
//! The recording is synthetic, 346x260, written in the standard format twice: without
//! compression and with shuffle + deflate level 4 ("gzip 4"). Every tool reads the same
//! file from a warm page cache (each file is read once before timing). The Rust steps of a
//! (file, mode) are timed round-robin, every step once per round with the first step
//! rotating, so a slow spell on the machine falls on all of them alike (`measure`); each
//! step reports its fastest round. Peak memory is the process's resident high-water mark
//! during each step (reset between steps on Linux).

mod data;
mod measure;
pub mod memory;

use eventlab_core::{EventChunk, EventSource, Place, SensorSize};
use eventlab_events::{Compression, EventReader};

use std::fmt;
use std::path::{Path, PathBuf};

use crate::generate::{generate_frames_prefetched, FrameSink, DEFAULT_CHUNK_EVENTS};
use crate::parallel::generate_frames_parallel;
use crate::{build_frames_file, FrameParams, FramesError, HotPixelSet};
use measure::{measure_round_robin, Step};

/// The peer script, embedded so the benchmark runs from any installed binary.
const NUMPY_SCRIPT: &str = include_str!("../../bench/numpy_frames.py");

/// What to benchmark.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Folder for the recordings and scratch files (reused between runs).
    pub work_dir: PathBuf,
    /// Events in the recording.
    pub n_events: u64,
    /// Duration of the recording in seconds.
    pub duration_s: u64,
    /// Sensor size.
    pub sensor: SensorSize,
    /// Time-window mode to time.
    pub window_ms: f64,
    /// Event-count mode to time.
    pub events_per_frame: u64,
    /// Python interpreter for the peers (`None`: skip them).
    pub python: Option<String>,
    /// Seed of the synthetic recording.
    pub seed: u64,
    /// Runs per step; the fastest is reported (tonic runs once: it is slow).
    pub repeats: usize,
}

impl Default for BenchOptions {
    /// 50 million events, 60 s, 346x260, 33 ms windows and 25,000-event frames.
    fn default() -> Self {
        Self {
            work_dir: std::env::temp_dir().join("eventlab-bench-frames"),
            n_events: 50_000_000,
            duration_s: 60,
            sensor: SensorSize::new(346, 260),
            window_ms: 33.0,
            events_per_frame: 25_000,
            python: Some("python3".into()),
            seed: 2026,
            repeats: 3,
        }
    }
}

/// One measured step.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BenchRow {
    /// `plain` or `gzip4`.
    pub file: String,
    /// `33 ms windows` or `25000 events`.
    pub mode: String,
    /// `floor`, `eventlab`, `eventlab -> file`, `numpy`, `tonic`.
    pub tool: String,
    /// Wall time, seconds (`None`: skipped).
    pub seconds: Option<f64>,
    /// CPU time of the same run, all threads, seconds (Linux).
    pub cpu_s: Option<f64>,
    /// Peak resident memory during the step, MiB.
    pub peak_rss_mib: Option<f64>,
    /// Frames produced.
    pub frames: Option<u64>,
    /// Why skipped, or what was checked.
    pub note: String,
}

/// Everything the benchmark measured.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BenchReport {
    /// Events in the recording.
    pub n_events: u64,
    /// Recording files and their sizes in bytes.
    pub files: Vec<(String, u64)>,
    /// All measured steps.
    pub rows: Vec<BenchRow>,
    /// Seed of the recording.
    pub seed: u64,
    /// Threads rayon used for decompression.
    pub threads: usize,
    /// Runs per step (the fastest is reported).
    pub repeats: usize,
    /// `/proc/loadavg` when the benchmark started (other load makes wall times noisy).
    pub load_average: String,
}

/// Counts frames; touches each so no work can be skipped.
#[derive(Default)]
struct CountingSink {
    frames: u64,
    touched: u64,
}

impl FrameSink for CountingSink {
    fn frame(&mut self, place: Place, _: u64, counts: &[u32]) -> Result<(), FramesError> {
        self.frames += 1;
        self.touched = self.touched.wrapping_add(counts[0] as u64 + place.n_events);
        Ok(())
    }

    fn frame_u16(&mut self, place: Place, _: u64, counts: &[u16]) -> Result<(), FramesError> {
        self.frames += 1;
        self.touched = self.touched.wrapping_add(counts[0] as u64 + place.n_events);
        Ok(())
    }
}

/// The checksum numpy computes: sum of count * ((frame * 7919 + cell) % 65521).
#[derive(Default)]
struct ChecksumSink {
    frames: u64,
    events: u64,
    sum: u64,
}

impl FrameSink for ChecksumSink {
    fn frame(&mut self, place: Place, _: u64, counts: &[u32]) -> Result<(), FramesError> {
        let k = place.id as u64;
        for (j, &c) in counts.iter().enumerate() {
            if c != 0 {
                self.sum += c as u64 * ((k * 7919 + j as u64) % 65521);
            }
        }
        self.frames += 1;
        self.events += place.n_events;
        Ok(())
    }
}

/// The reader as the frames cache opens it: the frame builder checks every chunk, so the
/// reader's own streaming checks are off (see `EventReader::set_stream_checks`).
fn open(path: &Path) -> Result<EventReader, FramesError> {
    let mut reader = EventReader::open(path).map_err(FramesError::source)?;
    reader.set_stream_checks(false);
    Ok(reader)
}

fn read_all<S: EventSource>(r: S) -> Result<u64, FramesError> {
    read_all_in(r, DEFAULT_CHUNK_EVENTS)
}

/// Reads every event of `r`, `per_read` events per `next_chunk`.
fn read_all_in<S: EventSource>(mut r: S, per_read: usize) -> Result<u64, FramesError> {
    let mut chunk = EventChunk::with_capacity(per_read);
    let mut n = 0u64;
    while r
        .next_chunk(&mut chunk, per_read)
        .map_err(FramesError::source)?
    {
        n += chunk.len() as u64;
    }
    Ok(n)
}

/// Reads every event of a plain file through `DirectColumns` (positioned reads of
/// [`crate::parallel::READ_EVENTS`] events), the events split into `threads` contiguous
/// shares read at once.
fn read_all_direct(path: &Path, threads: usize) -> Result<u64, FramesError> {
    let direct = open(path)?.direct_columns().ok_or_else(|| {
        FramesError::InvalidParams(format!("{}: not a plain file", path.display()))
    })?;
    let all = direct.events();
    let share = (all.end - all.start).div_ceil(threads.max(1) as u64);
    let read_share = |lo: u64| -> Result<u64, FramesError> {
        let hi = lo.saturating_add(share).min(all.end);
        let mut chunk = EventChunk::default();
        let mut at = lo;
        while at < hi {
            let to = (at + crate::parallel::READ_EVENTS).min(hi);
            direct
                .read(at..to, &mut chunk)
                .map_err(FramesError::source)?;
            at = to;
        }
        Ok(hi.saturating_sub(lo))
    };
    sum_on_threads(threads, |i| read_share(all.start + i * share))
}

/// Runs `work(i)` on `threads` threads (`i` = 0, 1, ...) at once; the sum of what they
/// return, or the first error.
fn sum_on_threads(
    threads: usize,
    work: impl Fn(u64) -> Result<u64, FramesError> + Sync,
) -> Result<u64, FramesError> {
    std::thread::scope(|scope| {
        let work = &work;
        let handles: Vec<_> = (0..threads.max(1) as u64)
            .map(|i| scope.spawn(move || work(i)))
            .collect();
        let mut n = 0;
        for h in handles {
            n += h
                .join()
                .map_err(|_| FramesError::BadEvents("a reading thread panicked".into()))??;
        }
        Ok(n)
    })
}

/// Reads every event of a compressed file through `DirectColumns`: `threads` threads each
/// claim the next chunk (all four columns), read its stored bytes and decode it, as the
/// compressed framing path does, without framing.
fn read_all_chunks(path: &Path, threads: usize) -> Result<u64, FramesError> {
    use std::sync::atomic::{AtomicU64, Ordering};
    let direct = open(path)?.direct_compressed_columns().ok_or_else(|| {
        FramesError::InvalidParams(format!("{}: not a compressed file", path.display()))
    })?;
    let all = direct.events();
    let l = direct.chunk_len().unwrap_or(1).max(1);
    let (next, end) = (AtomicU64::new(all.start / l), all.end.div_ceil(l));
    let work = || -> Result<u64, FramesError> {
        let mut chunk = EventChunk::default();
        let mut n = 0;
        loop {
            let c = next.fetch_add(1, Ordering::Relaxed);
            if c >= end {
                return Ok(n);
            }
            let range = (c * l).max(all.start)..((c + 1) * l).min(all.end);
            direct
                .read(range.clone(), &mut chunk)
                .map_err(FramesError::source)?;
            n += range.end - range.start;
        }
    };
    sum_on_threads(threads, |_| work())
}

/// Events per read of the "floor, large reads" row: four of the benchmark file's chunks
/// per column, so the reader's parallel decoding has work for every core to the end of
/// each read.
const LARGE_READ_EVENTS: usize = 1 << 20;

/// What a timed Rust step produced.
enum Outcome {
    /// Events read.
    Events(u64),
    /// Frames generated in memory.
    Frames(CountingSink),
    /// Size of the frames file written.
    FileBytes(u64),
}

/// The Rust steps of one (file, mode), timed together round-robin (see `measure`), with
/// their row names: the floors, the checked read, the pipeline, eventlab in memory and
/// eventlab writing its frames file to `out`. The events are read as the frames cache
/// reads them (`open`).
fn rust_steps<'a>(
    file: &'a Path,
    params: &'a FrameParams,
    hot: &'a HotPixelSet,
    out: &'a Path,
) -> Result<(Vec<&'static str>, Vec<Step<'a, Outcome>>), FramesError> {
    let mut tools = vec!["floor"];
    let mut steps: Vec<Step<'a, Outcome>> =
        vec![Box::new(move || read_all(open(file)?).map(Outcome::Events))];
    if open(file)?.direct_columns().is_some() {
        for (threads, tool) in [(1, "floor, pread"), (2, "floor, pread x2")] {
            tools.push(tool);
            steps.push(Box::new(move || {
                read_all_direct(file, threads).map(Outcome::Events)
            }));
        }
    }
    if open(file)?.direct_compressed_columns().is_some() {
        tools.push("floor, large reads");
        steps.push(Box::new(move || {
            read_all_in(open(file)?, LARGE_READ_EVENTS).map(Outcome::Events)
        }));
        tools.push("floor, chunks x2");
        steps.push(Box::new(move || {
            read_all_chunks(file, 2).map(Outcome::Events)
        }));
    }
    tools.push("read + checks");
    steps.push(Box::new(move || {
        read_all(EventReader::open(file).map_err(FramesError::source)?).map(Outcome::Events)
    }));
    tools.push("eventlab pipeline");
    steps.push(Box::new(move || {
        let mut sink = CountingSink::default();
        generate_frames_prefetched(&mut open(file)?, params, hot.clone(), &mut sink)?;
        Ok(Outcome::Frames(sink))
    }));
    tools.push("eventlab");
    steps.push(Box::new(move || {
        let mut sink = CountingSink::default();
        generate_frames_parallel(&mut open(file)?, params, hot.clone(), &mut sink)?;
        Ok(Outcome::Frames(sink))
    }));
    tools.push("eventlab -> file");
    steps.push(Box::new(move || {
        build_frames_file(&mut || open(file), params, "bench", "", out)?;
        let size = std::fs::metadata(out).map_err(|e| FramesError::io(out, e))?;
        Ok(Outcome::FileBytes(size.len()))
    }));
    Ok((tools, steps))
}

#[derive(serde::Deserialize)]
struct PeerOutput {
    #[serde(default)]
    skipped: Option<String>,
    #[serde(default)]
    total_s: Option<f64>,
    #[serde(default)]
    read_s: Option<f64>,
    #[serde(default)]
    frames: Option<u64>,
    #[serde(default)]
    checksum: Option<u64>,
    #[serde(default)]
    peak_rss_mb: Option<f64>,
    #[serde(default)]
    cpu_s: Option<f64>,
}

fn run_peer(
    python: &str,
    script: &Path,
    file: &Path,
    opts: &BenchOptions,
    window_ticks: Option<i64>,
    tool: &str,
) -> Result<PeerOutput, String> {
    let mut cmd = std::process::Command::new(python);
    cmd.arg(script).arg("--file").arg(file).args([
        "--width",
        &opts.sensor.width.to_string(),
        "--height",
        &opts.sensor.height.to_string(),
        "--tool",
        tool,
    ]);
    match window_ticks {
        Some(w) => cmd.args(["--window-ticks", &w.to_string()]),
        None => cmd.args(["--events-per-frame", &opts.events_per_frame.to_string()]),
    };
    let out = cmd
        .output()
        .map_err(|e| format!("cannot run {python}: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "{tool} failed: {}",
            err.lines().last().unwrap_or("")
        ));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().unwrap_or("");
    serde_json::from_str(line).map_err(|e| format!("{tool} printed no result ({e}): {line}"))
}

/// Runs the whole benchmark (see the module doc). Takes minutes for 50 million events.
pub fn run_frames_benchmark(opts: &BenchOptions) -> Result<BenchReport, FramesError> {
    std::fs::create_dir_all(&opts.work_dir).map_err(|e| FramesError::io(&opts.work_dir, e))?;
    let script = opts.work_dir.join("numpy_frames.py");
    eventlab_core::atomic::write_bytes(&script, NUMPY_SCRIPT.as_bytes())?;
    let mut report = BenchReport {
        n_events: opts.n_events,
        files: vec![],
        rows: vec![],
        seed: opts.seed,
        threads: rayon::current_num_threads(),
        repeats: opts.repeats,
        load_average: std::fs::read_to_string("/proc/loadavg")
            .unwrap_or_default()
            .trim()
            .to_string(),
    };
    let recordings = [
        ("plain", Compression::None),
        ("gzip4", Compression::Deflate { level: 4 }),
    ];
    for (name, compression) in recordings {
        let file = data::make_recording(
            &opts.work_dir,
            opts.n_events,
            opts.duration_s,
            opts.sensor,
            opts.seed,
            compression,
        )?;
        let size = std::fs::metadata(&file)
            .map_err(|e| FramesError::io(&file, e))?
            .len();
        report
            .files
            .push((format!("{name}: {}", file.display()), size));
        read_all(open(&file)?)?; // warm the page cache for every tool alike
        let unit = open(&file)?.info().time_unit;
        let modes = [
            (
                format!("{} ms windows", opts.window_ms),
                FrameParams::time_window(opts.window_ms),
            ),
            (
                format!("{} events", opts.events_per_frame),
                FrameParams::event_count(opts.events_per_frame),
            ),
        ];
        for (mode, params) in modes {
            let row = |tool: &str, seconds, cpu_s, rss, frames, note: String| BenchRow {
                file: name.into(),
                mode: mode.clone(),
                tool: tool.into(),
                seconds,
                cpu_s,
                peak_rss_mib: rss,
                frames,
                note,
            };
            let hot = HotPixelSet::empty(opts.sensor);
            let out = opts.work_dir.join("bench-frames-out.h5");
            let (tools, mut steps) = rust_steps(&file, &params, &hot, &out)?;
            let measured = measure_round_robin(opts.repeats, &mut steps)?;
            drop(steps);
            let _ = std::fs::remove_file(&out);
            let mut eventlab_frames = None;
            for (tool, m) in tools.into_iter().zip(measured) {
                let (frames, note) = match (tool, m.out) {
                    ("floor", Outcome::Events(n)) => (
                        None,
                        format!("{n} events read + decompressed (EventReader)"),
                    ),
                    (_, Outcome::Events(n)) if tool.starts_with("floor, pread") => (
                        None,
                        format!(
                            "{n} events by positioned reads of {} events, as the parallel \
                             workers read them, on {} thread(s)",
                            crate::parallel::READ_EVENTS,
                            if tool.ends_with("x2") { 2 } else { 1 }
                        ),
                    ),
                    ("floor, large reads", Outcome::Events(n)) => (
                        None,
                        format!(
                            "{n} events read + decompressed (EventReader), \
                             {LARGE_READ_EVENTS} per read"
                        ),
                    ),
                    ("floor, chunks x2", Outcome::Events(n)) => (
                        None,
                        format!(
                            "{n} events, each of 2 threads decoding whole chunks, \
                             as the compressed framing path does"
                        ),
                    ),
                    (_, Outcome::Events(n)) => (None, format!("{n} events, reader checks on")),
                    ("eventlab pipeline", Outcome::Frames(sink)) => (
                        Some(sink.frames),
                        "one reads and checks time order, one checks values and counts".into(),
                    ),
                    (_, Outcome::Frames(sink)) => {
                        eventlab_frames = Some(sink.frames);
                        (
                            Some(sink.frames),
                            format!(
                                "{} workers, {} (touch {})",
                                crate::ParallelOptions::default().workers,
                                if compression == Compression::None {
                                    "each reading, checking and counting whole frames"
                                } else {
                                    "each decoding whole chunks and framing them in order"
                                },
                                sink.touched % 10
                            ),
                        )
                    }
                    (_, Outcome::FileBytes(size)) => (
                        eventlab_frames,
                        format!("frames file {:.1} MB", size as f64 / 1e6),
                    ),
                };
                report
                    .rows
                    .push(row(tool, Some(m.seconds), m.cpu_s, m.rss, frames, note));
            }

            let Some(python) = &opts.python else {
                report.rows.push(row(
                    "numpy",
                    None,
                    None,
                    None,
                    None,
                    "skipped (no python)".into(),
                ));
                continue;
            };
            let mut check = ChecksumSink::default();
            generate_frames_parallel(&mut open(&file)?, &params, hot.clone(), &mut check)?;
            let window_ticks = params.window_ticks(unit)?;
            for tool in ["numpy", "tonic"] {
                let runs = if tool == "numpy" {
                    opts.repeats.max(1)
                } else {
                    1
                };
                let mut result = run_peer(python, &script, &file, opts, window_ticks, tool);
                for _ in 1..runs {
                    if let (Ok(best), Ok(next)) = (
                        &mut result,
                        run_peer(python, &script, &file, opts, window_ticks, tool),
                    ) {
                        if next.total_s < best.total_s {
                            *best = next;
                        }
                    }
                }
                match result {
                    Ok(p) if p.skipped.is_some() => report.rows.push(row(
                        tool,
                        None,
                        None,
                        None,
                        None,
                        format!("skipped: {}", p.skipped.unwrap_or_default()),
                    )),
                    Ok(p) => {
                        let note = match (tool, p.checksum) {
                            ("numpy", Some(c)) if c == check.sum && p.frames == Some(check.frames) => {
                                format!("same frames as eventlab (checksum {c}); h5py read {:.2} s", p.read_s.unwrap_or(0.0))
                            }
                            ("numpy", c) => format!("FRAMES DIFFER: numpy {:?} frames checksum {c:?}, eventlab {} frames checksum {}", p.frames, check.frames, check.sum),
                            _ => format!("own slicing rules; read + structured array {:.2} s", p.read_s.unwrap_or(0.0)),
                        };
                        report.rows.push(row(
                            tool,
                            p.total_s,
                            p.cpu_s,
                            p.peak_rss_mb,
                            p.frames,
                            note,
                        ));
                    }
                    Err(e) => report.rows.push(row(tool, None, None, None, None, e)),
                }
            }
        }
    }
    Ok(report)
}

impl BenchReport {
    fn seconds(&self, file: &str, mode: &str, tool: &str) -> Option<f64> {
        self.rows
            .iter()
            .find(|r| r.file == file && r.mode == mode && r.tool == tool)
            .and_then(|r| r.seconds)
    }

    fn cpu(&self, file: &str, mode: &str, tool: &str) -> Option<f64> {
        self.rows
            .iter()
            .find(|r| r.file == file && r.mode == mode && r.tool == tool)
            .and_then(|r| r.cpu_s)
    }
}

/// The rows the goal's floor is the fastest of.
const FLOOR_ROWS: [&str; 4] = [
    "floor",
    "floor, pread",
    "floor, large reads",
    "floor, chunks x2",
];

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "eventlab frame benchmark: {} events, seed {}, {} rayon threads, best of {} runs",
            self.n_events, self.seed, self.threads, self.repeats
        )?;
        writeln!(f, "  load average at start: {} (wall times include waiting for a core; cpu s is all threads)", self.load_average)?;
        for (name, size) in &self.files {
            writeln!(f, "  {name} ({:.1} MB)", *size as f64 / 1e6)?;
        }
        let mut groups: Vec<(String, String)> = Vec::new();
        for r in &self.rows {
            let g = (r.file.clone(), r.mode.clone());
            if !groups.contains(&g) {
                groups.push(g);
            }
        }
        for (file, mode) in &groups {
            writeln!(f, "\n[{file}, {mode}]")?;
            writeln!(
                f,
                "  {:<18} {:>9} {:>8} {:>12} {:>10} {:>7}  note",
                "tool", "seconds", "cpu s", "x eventlab", "peak MiB", "frames"
            )?;
            let base = self.seconds(file, mode, "eventlab");
            for r in self
                .rows
                .iter()
                .filter(|r| &r.file == file && &r.mode == mode)
            {
                let secs = r
                    .seconds
                    .map(|s| format!("{s:.3}"))
                    .unwrap_or_else(|| "-".into());
                let cpu = r
                    .cpu_s
                    .map(|s| format!("{s:.2}"))
                    .unwrap_or_else(|| "-".into());
                let ratio = match (r.seconds, base) {
                    (Some(s), Some(b)) if b > 0.0 => format!("{:.2}", s / b),
                    _ => "-".into(),
                };
                let rss = r
                    .peak_rss_mib
                    .map(|m| format!("{m:.0}"))
                    .unwrap_or_else(|| "-".into());
                let frames = r
                    .frames
                    .map(|n| n.to_string())
                    .unwrap_or_else(|| "-".into());
                writeln!(
                    f,
                    "  {:<18} {secs:>9} {cpu:>8} {ratio:>12} {rss:>10} {frames:>7}  {}",
                    r.tool, r.note
                )?;
            }
        }
        writeln!(f, "\ngoals (x eventlab = tool time / eventlab time):")?;
        for (file, mode) in &groups {
            // The floor is the fastest read: of a plain file, on one thread (the two-thread
            // read is shown for scale); of a compressed file, whichever way decodes fastest
            // on every core.
            let floor_row = FLOOR_ROWS
                .into_iter()
                .filter_map(|tool| Some((tool, self.seconds(file, mode, tool)?)))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let floor = floor_row.map(|(_, s)| s);
            let Some(e) = self.seconds(file, mode, "eventlab") else {
                continue;
            };
            let numpy = self.seconds(file, mode, "numpy");
            let want = if file == "plain" { 5.0 } else { 2.0 };
            let np = numpy
                .map(|n| {
                    format!(
                        "numpy/eventlab {:.1}x (goal >= {want}x: {})",
                        n / e,
                        if n / e >= want { "met" } else { "MISSED" }
                    )
                })
                .unwrap_or_else(|| "numpy skipped".into());
            let fl = floor
                .map(|fl| {
                    format!(
                        "eventlab/floor {:.2}x (goal <= 1.3x: {}; floor: {})",
                        e / fl,
                        if e / fl <= 1.3 { "met" } else { "MISSED" },
                        floor_row.map_or("-", |(tool, _)| tool)
                    )
                })
                .unwrap_or_default();
            writeln!(f, "  [{file}, {mode}] {np}; {fl}")?;
            if let Some(two) = self.seconds(file, mode, "floor, pread x2") {
                writeln!(
                    f,
                    "      for scale: reading alone on 2 threads takes {:.2}x eventlab's time",
                    two / e
                )?;
            }
            if let (Some(ce), Some(cf), Some(cn)) = (
                self.cpu(file, mode, "eventlab"),
                floor_row.and_then(|(tool, _)| self.cpu(file, mode, tool)),
                self.cpu(file, mode, "numpy"),
            ) {
                if ce > 0.0 && cf > 0.0 {
                    writeln!(
                        f,
                        "      cpu time instead of wall: numpy/eventlab {:.1}x, eventlab/floor {:.2}x",
                        cn / ce,
                        ce / cf
                    )?;
                }
            }
        }
        let peak = self
            .rows
            .iter()
            .filter(|r| r.tool.starts_with("eventlab") || r.tool == "floor")
            .filter_map(|r| r.peak_rss_mib)
            .fold(0.0f64, f64::max);
        writeln!(
            f,
            "  eventlab peak resident memory {peak:.0} MiB (goal < 256 MiB: {})",
            if peak < 256.0 { "met" } else { "MISSED" }
        )
    }
}
