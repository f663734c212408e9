//! Decoding speed of every reader on the real samples, against the I/O floor (reading the
//! same bytes from the page cache) and, for ECD text, against numpy's `loadtxt` when a
//! `python3` with numpy is on PATH. AEDAT 2.0 has no real sample: a synthetic file (the
//! DAVIS346 sample's events 25 times over, jAER layout, an APS word after every fifth event)
//! is written to a temporary folder and timed against numpy's `frombuffer` + bit masks
//! (what tonic's `read_davis_346` does; it neither unwraps time nor checks anything).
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

/// Writes the DAVIS346 sample as a jAER AEDAT 2.0 file, `repeat` times end to end;
/// returns its path and header length.
fn synthetic_aedat2(dir: &Path, sample: &Path, repeat: i64) -> (PathBuf, usize) {
    let mut r = open(sample, &OpenOptions::new()).expect("sample opens");
    let mut all = EventChunk::default();
    let mut c = EventChunk::default();
    while r.next_chunk(&mut c, 65_536).expect("sample decodes") {
        all.extend_from(&c);
    }
    let header = b"#!AER-DAT2.0\r\n# AEChip: eu.seebetter.ini.chips.davis.Davis346red\r\n".to_vec();
    let header_len = header.len();
    let mut bytes = header;
    let (t0, span) = (all.t[0], all.t[all.len() - 1] - all.t[0] + 1);
    for k in 0..repeat {
        for i in 0..all.len() {
            let (rx, ry) = (345 - u32::from(all.x[i]), 259 - u32::from(all.y[i]));
            let a = (ry << 22) | (rx << 12) | (u32::from(all.p[i]) << 11);
            let t = (all.t[i] - t0 + k * span) as i32;
            bytes.extend_from_slice(&a.to_be_bytes());
            bytes.extend_from_slice(&t.to_be_bytes());
            if i % 5 == 4 {
                bytes.extend_from_slice(&(a | 0x8000_0000).to_be_bytes());
                bytes.extend_from_slice(&t.to_be_bytes());
            }
        }
    }
    let path = dir.join("synthetic_davis346.aedat");
    std::fs::write(&path, bytes).expect("temporary file");
    (path, header_len)
}

fn numpy_aedat2_seconds(path: &Path, header_len: usize) -> Option<f64> {
    let script = format!(
        "import time, numpy as np\nb=1e9\nfor _ in range(5):\n    t=time.perf_counter(); raw=open({:?},'rb').read(); d=np.frombuffer(raw, dtype='>u4', offset={header_len}); a=d[0::2]; ts=d[1::2]; m=(a>>31)==0; a=a[m]; ts=ts[m]; x=345-((a>>12)&0x3FF); y=259-((a>>22)&0x1FF); p=(a>>11)&1; b=min(b, time.perf_counter()-t)\nprint(b)",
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
    let tmp = tempfile::tempdir().expect("temporary folder");
    let (aedat2, aedat2_header) =
        synthetic_aedat2(tmp.path(), &samples.join("aedat4/davis346.aedat4"), 25);
    for rel in [
        aedat2.to_str().expect("utf-8 temporary path"),
        "ecd_slider_depth/events.txt",
        "prophesee/evt2_gen3_640x480.raw",
        "rosbag/event_camera_msgs_evt3_640x480.bag",
        "aedat4/davis346.aedat4",
        "aedat4/dvxplorer_320x240.aedat4",
    ] {
        let path = samples.join(rel);
        let label = Path::new(rel)
            .strip_prefix(tmp.path())
            .map(|p| format!("(synthetic) {}", p.display()))
            .unwrap_or_else(|_| rel.to_string());
        let mib = std::fs::metadata(&path)
            .map(|m| m.len() as f64 / (1 << 20) as f64)
            .unwrap_or(0.0);
        let (floor, _) = best_of(|| std::fs::read(&path).map(|b| b.len()).unwrap_or(0));
        let (secs, n) = best_of(|| decode(&path));
        println!(
            "{:<42} {:>7.2} {:>9} {:>9.2} {:>9.1} {:>10.1}",
            label,
            mib,
            n,
            secs * 1e3,
            n as f64 / secs / 1e6,
            secs / floor
        );
        if rel.ends_with(".aedat") {
            match numpy_aedat2_seconds(&path, aedat2_header) {
                Some(np) => println!(
                    "    numpy frombuffer + masks on the same file: {:.2} ms → eventlab is {:.1}x faster",
                    np * 1e3,
                    np / secs
                ),
                None => println!("    (numpy not available: no peer timing)"),
            }
        }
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
