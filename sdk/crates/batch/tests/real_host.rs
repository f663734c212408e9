//! Real batches through the real `eventlab` binary on the built-in synthetic dataset:
//! a 2 methods x 2 queries x 3 windows batch completes and resumes, and a batch killed with
//! SIGKILL at several moments ends, after reruns, with every run complete exactly once.
//!
//! Needs the host and the plugins built in the same target dir (see `common::eventlab_bin`).
//! `EVENTLAB_BATCH_SOAK=1` kills far more often (every 200 ms of progress, up to 100 times)
//! (until the batch completes); by default the moments are 700 ms apart, at most 6 rounds.

mod common;

use std::path::PathBuf;
use std::process::Command;
use std::time::{Duration, Instant};

use eventlab_batch::{run_local, Batch, LocalOptions};

/// Environment variable that turns this test binary into a batch driver process (the
/// kill -9 test needs the batch in a process it can kill).
const DRIVER_ENV: &str = "EVENTLAB_BATCH_TEST_DRIVER";

fn options(results: PathBuf, jobs: usize) -> LocalOptions {
    LocalOptions {
        eventlab: common::eventlab_bin(),
        jobs: Some(jobs),
        timeout: Some(Duration::from_secs(600)),
        results: Some(results),
        report: true,
        progress: true,
    }
}

#[test]
fn synthetic_batch_completes_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let file = common::synthetic_batch(
        dir.path(),
        &["sad", "sparse_event"],
        &["day2", "fast"],
        &[250, 500, 1000],
    );
    let batch = Batch::load(&file).unwrap();
    assert_eq!(batch.runs.len(), 12);
    let results = dir.path().join("results");
    let s = run_local(&batch, &options(results.clone(), 2)).unwrap();
    assert_eq!((s.ok, s.failed.len(), s.skipped), (12, 0, 0), "{s}");
    let runs = common::runs(&results);
    assert_eq!(runs.len(), 12, "{runs:?}");
    let combos: std::collections::BTreeSet<_> = runs
        .iter()
        .map(|r| (r.0.clone(), r.1.clone(), r.2.clone()))
        .collect();
    assert_eq!(
        combos.len(),
        12,
        "every (method, query, window) once: {combos:?}"
    );
    // Each run's marker points at its run directory.
    for run in &batch.runs {
        let (_, marker) = eventlab_batch::completed(&results, &run.key).unwrap();
        assert_eq!(marker.records.as_ref().map(Vec::len), Some(1), "{marker:?}");
    }
    assert!(
        s.report
            .as_deref()
            .unwrap_or("")
            .starts_with("written under"),
        "{s}"
    );
    // Resume: nothing to do, nothing rewritten.
    let again = run_local(&batch, &options(results.clone(), 2)).unwrap();
    assert_eq!((again.ok, again.skipped), (0, 12), "{again}");
    assert_eq!(common::runs(&results), runs);
    // A run directory deleted by hand makes exactly that run incomplete again.
    let listing = eventlab_results::list_runs(&results).unwrap();
    std::fs::remove_dir_all(&listing.runs[0].0).unwrap();
    let redo = run_local(&batch, &options(results.clone(), 2)).unwrap();
    assert_eq!((redo.ok, redo.skipped), (1, 11), "{redo}");
    assert_eq!(common::runs(&results).len(), 12);
}

#[test]
fn kill_9_at_any_moment_loses_and_duplicates_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = common::synthetic_batch(
        dir.path(),
        &["sad", "sparse_event"],
        &["day2", "fast"],
        &[250, 500, 1000],
    );
    let batch = Batch::load(&file).unwrap();
    let results = dir.path().join("results");
    let soak = std::env::var("EVENTLAB_BATCH_SOAK").is_ok_and(|v| v == "1");
    let (rounds, step_ms) = if soak { (100, 200) } else { (6, 700) };
    let exe = std::env::current_exe().unwrap();
    let driver = |kill_after: Option<Duration>| -> Option<i32> {
        let mut child = Command::new(&exe)
            .args([
                "--exact",
                "batch_driver_process",
                "--ignored",
                "--nocapture",
                "--test-threads=1",
            ])
            .env(
                DRIVER_ENV,
                format!("{}\n{}", file.display(), results.display()),
            )
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        loop {
            if let Some(st) = child.try_wait().unwrap() {
                return st.code();
            }
            if kill_after.is_some_and(|k| t0.elapsed() >= k) {
                child.kill().unwrap(); // SIGKILL
                child.wait().unwrap();
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    };
    let mut kills = 0;
    for round in 0..rounds {
        // Moments spread over a run's life: start-up, frame building, method, writing.
        let after = Duration::from_millis(150 + step_ms * (round as u64 % 12));
        match driver(Some(after)) {
            None => kills += 1,
            Some(code) => {
                assert_eq!(code, 0, "the batch failed in round {round}");
                break;
            }
        }
        // PR_SET_PDEATHSIG: the killed batch's children die with it.
        std::thread::sleep(Duration::from_millis(300));
        let left = common::processes_mentioning(&results.display().to_string());
        assert!(left.is_empty(), "orphans after kill -9: {left:?}");
        // Whatever is complete so far is complete exactly once.
        let runs = common::runs(&results);
        let combos: std::collections::BTreeSet<_> = runs
            .iter()
            .map(|r| (r.0.clone(), r.1.clone(), r.2.clone()))
            .collect();
        assert_eq!(
            combos.len(),
            runs.len(),
            "duplicated runs after kill {kills}: {runs:?}"
        );
    }
    assert!(
        kills >= 2,
        "the batch was killed only {kills} times: make the moments earlier"
    );
    assert_eq!(driver(None), Some(0), "the final rerun failed");
    let runs = common::runs(&results);
    assert_eq!(runs.len(), 12, "{runs:?}");
    let combos: std::collections::BTreeSet<_> = runs
        .iter()
        .map(|r| (r.0.clone(), r.1.clone(), r.2.clone()))
        .collect();
    assert_eq!(combos.len(), 12);
    let markers = std::fs::read_dir(batch.dir(&results).join("done"))
        .unwrap()
        .flatten()
        .filter(|e| {
            e.file_name().to_string_lossy().ends_with(".json")
                && !e.file_name().to_string_lossy().starts_with('.')
        })
        .count();
    assert_eq!(markers, 12);
    for run in &batch.runs {
        assert!(
            eventlab_batch::completed(&results, &run.key).is_some(),
            "{} incomplete",
            run.label()
        );
    }
    eprintln!("kill -9 test: {kills} kills, then complete");
}

/// Not a test: the batch process the kill -9 test starts and kills (skipped otherwise).
#[test]
#[ignore = "helper process of kill_9_at_any_moment_loses_and_duplicates_nothing"]
fn batch_driver_process() {
    let Ok(spec) = std::env::var(DRIVER_ENV) else {
        return;
    };
    let (file, results) = spec.split_once('\n').unwrap();
    let batch = Batch::load(std::path::Path::new(file)).unwrap();
    let mut opts = options(PathBuf::from(results), 2);
    opts.report = false;
    let s = run_local(&batch, &opts).unwrap();
    std::process::exit(s.exit_code());
}
