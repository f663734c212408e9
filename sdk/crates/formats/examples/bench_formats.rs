//! Decoding speed of every reader on the real samples, against the I/O floor (reading the
//! same bytes from the page cache) and, for ECD text, against numpy's `loadtxt` when a
//! `python3` with numpy is on PATH.
//!
//! Run optimised: `cargo run --release -p eventlab-formats --example bench_formats`
//! (`EVENTLAB_SAMPLES` points at the samples; default `../shared/data/samples`).
//! Each figure is the best of `RUNS` runs, so page-cache warm-up does not count.

use eventlab_core::{EventChunk, EventSource};
use eventlab_formats::{open, OpenOptions};
use std::path::{Path, PathBuf};
use std::time::Instant;

const RUNS: usize = 7;

fn best_of<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..RUNS {
        let t0 = Instant::now();
        let v = f();
        best = best.min(t0.elapsed().as_secs_f64());
        last = Some(v);
    }
    (best, last.expect("RUNS > 0"))
}

fn decode(path: &Path) -> u64 {
    let mut r = open(path, &OpenOptions::new()).expect("sample opens");
    let mut c = EventChunk::default();
    let mut n = 0;
    while r.next_chunk(&mut c, 65_536).expect("sample decodes") {
        n += c.len() as u64;
    }
    n
}

fn numpy_loadtxt_seconds(path: &Path) -> Option<f64> {
    let script = format!(
        "import time, numpy as np\nb=1e9\nfor _ in range(3):\n    t=time.perf_counter(); np.loadtxt({:?}); b=min(b, time.perf_counter()-t)\nprint(b)",
        path.display().to_string()
    );
    let out = std::process::Command::new("python3")
        .args(["-c", &script])
        .output()
        .ok()?;
    String::from_utf8_lossy(&out.stdout).trim().parse().ok()
}

fn main() {
    let samples = std::env::var_os("EVENTLAB_SAMPLES")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../../shared/data/samples")
        });
    println!(
        "{:<42} {:>7} {:>9} {:>9} {:>9} {:>10}",
        "file", "MiB", "events", "ms", "Mev/s", "x I/O floor"
    );
    for rel in [
        "ecd_slider_depth/events.txt",
        "prophesee/evt2_gen3_640x480.raw",
        "rosbag/event_camera_msgs_evt3_640x480.bag",
        "aedat4/davis346.aedat4",
        "aedat4/dvxplorer_320x240.aedat4",
    ] {
        let path = samples.join(rel);
        let mib = std::fs::metadata(&path)
            .map(|m| m.len() as f64 / (1 << 20) as f64)
            .unwrap_or(0.0);
        let (floor, _) = best_of(|| std::fs::read(&path).map(|b| b.len()).unwrap_or(0));
        let (secs, n) = best_of(|| decode(&path));
        println!(
            "{:<42} {:>7.2} {:>9} {:>9.2} {:>9.1} {:>10.1}",
            rel,
            mib,
            n,
            secs * 1e3,
            n as f64 / secs / 1e6,
            secs / floor
        );
        if rel.ends_with(".txt") {
            match numpy_loadtxt_seconds(&path) {
                Some(np) => println!(
                    "    numpy.loadtxt on the same file: {:.2} ms → eventlab is {:.1}x faster",
                    np * 1e3,
                    np / secs
                ),
                None => println!("    (numpy not available: no peer timing)"),
            }
        }
    }
}
