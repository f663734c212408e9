//! Helpers shared by the tests that run the real `eventlab` binary.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// The `eventlab` binary: `EVENTLAB_BIN`, else `<target>/debug/eventlab` beside this test's
/// own `deps/` folder. Fails with the build command when it is missing (these tests must not
/// pass without running the real host).
pub fn eventlab_bin() -> PathBuf {
    if let Some(p) = std::env::var_os("EVENTLAB_BIN") {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().expect("current_exe");
    let bin = exe
        .parent()
        .and_then(Path::parent)
        .map(|d| d.join("eventlab"))
        .expect("target dir");
    assert!(
        bin.is_file(),
        "{} is missing: build the host and the test plugins first with `cargo build -p eventlab-host -p eventlab-dataset-synthetic -p eventlab-baseline-sad -p eventlab-baseline-sparse-event` (same CARGO_TARGET_DIR), or set EVENTLAB_BIN",
        bin.display()
    );
    bin
}

/// A batch over the built-in synthetic dataset, small enough for tests (a 250 m route: a
/// run takes about 2 s).
pub fn synthetic_batch(
    dir: &Path,
    baselines: &[&str],
    queries: &[&str],
    windows_ms: &[u32],
) -> PathBuf {
    let data = dir.join("data");
    let text = format!(
        "batch_experiments:\n  - dataset: synthetic\n    reference: day\n    queries: [{}]\n    baselines: [{}]\n    config: {{frame_accumulator: count, timewindows: [{}], data_path: {}, threads: 1, datasets: {{synthetic: {{defaults: {{route_length_m: 250.0}}}}}}}}\n",
        queries.join(", "),
        baselines.join(", "),
        windows_ms.iter().map(|w| w.to_string()).collect::<Vec<_>>().join(", "),
        data.display()
    );
    let path = dir.join("batch.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Every complete run under `results`, as (baseline, query, frames label, run key).
pub fn runs(results: &Path) -> Vec<(String, String, String, String)> {
    let listing = eventlab_results::list_runs(results).unwrap();
    assert!(
        listing.unreadable.is_empty(),
        "unreadable runs: {:?}",
        listing.unreadable
    );
    listing
        .runs
        .iter()
        .map(|(_, r)| {
            (
                r.identity.baseline.clone(),
                r.identity.query.clone(),
                r.identity.frames.label.clone(),
                r.identity.run_key.clone(),
            )
        })
        .collect()
}

/// Processes whose command line mentions `needle` (zombies excluded).
pub fn processes_mentioning(needle: &str) -> Vec<String> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let p = entry.path();
        let Ok(cmd) = std::fs::read(p.join("cmdline")) else {
            continue;
        };
        let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
        let stat = std::fs::read_to_string(p.join("stat")).unwrap_or_default();
        if cmd.contains(needle) && !stat.contains(") Z ") {
            out.push(format!("{}: {cmd}", p.display()));
        }
    }
    out
}
