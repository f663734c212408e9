//! The local executor: a pool of `--jobs N` child processes over the pending runs.
//!
//! Resumable: runs already complete (see [`crate::marker`]) are skipped; a run that was
//! interrupted has no marker and is redone (the host replaces its run directory atomically,
//! so a redo never leaves two copies). A lock file keeps two batch processes from running the
//! same batch on the same results folder at once.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::child::{run_child, ChildOutcome};
use crate::error::BatchError;
use crate::layout;
use crate::marker::{self, DoneMarker};
use crate::plan::{Batch, PlannedRun};
use crate::summary::{BatchSummary, FailedRun};

/// Settings of a local batch.
#[derive(Debug, Clone)]
pub struct LocalOptions {
    /// The `eventlab` binary each run calls (the CLI passes `std::env::current_exe()`).
    pub eventlab: PathBuf,
    /// Runs at a time (`None`: the batch file's `local.jobs`, else 1).
    pub jobs: Option<usize>,
    /// Per-run timeout (`None`: the batch file's `local.timeout_s`, else none).
    pub timeout: Option<Duration>,
    /// The results root (`None`: the batch file's `results_path`, else `results`).
    pub results: Option<PathBuf>,
    /// Run `eventlab report <results>` at the end.
    pub report: bool,
    /// Print a progress line per finished run on stderr.
    pub progress: bool,
}

/// Runs `batch` locally; returns its summary (also written to `summary.json`). SIGINT and
/// SIGTERM stop it: running children are killed and left to be redone on the next call.
pub fn run_local(batch: &Batch, opts: &LocalOptions) -> Result<BatchSummary, BatchError> {
    crate::signals::install();
    let t0 = Instant::now();
    let root = batch.results_root(opts.results.as_deref());
    let dir = batch.dir(&root);
    let _lock = lock(&dir)?;
    write_plan(batch, &root, &dir)?;
    let (done, pending): (Vec<&PlannedRun>, Vec<&PlannedRun>) = batch
        .runs
        .iter()
        .partition(|r| marker::completed(&root, &r.key).is_some());
    let jobs = opts
        .jobs
        .or(batch.file.local.jobs)
        .unwrap_or(1)
        .max(1)
        .min(pending.len().max(1));
    let timeout = opts
        .timeout
        .or(batch.file.local.timeout_s.map(Duration::from_secs));
    let total = batch.runs.len();
    if opts.progress {
        eprintln!(
            "batch {}: {total} runs, {} already complete, {} to run with {jobs} job(s); logs in {}",
            batch.key,
            done.len(),
            pending.len(),
            dir.join("logs").display()
        );
    }
    let next = AtomicUsize::new(0);
    let (tx, rx) = mpsc::channel::<(usize, Result<ChildOutcome, BatchError>, f64)>();
    let mut summary = BatchSummary {
        batch_key: batch.key.clone(),
        batch_dir: dir.clone(),
        total,
        ok: 0,
        skipped: done.len(),
        failed: Vec::new(),
        not_run: 0,
        interrupted_by: None,
        report: None,
        elapsed_s: 0.0,
    };
    let mut finished = done.len();
    let cancelled = || crate::signals::received().is_some();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let (next, pending, root, dir) = (&next, &pending, &root, &dir);
            s.spawn(move || loop {
                if cancelled() {
                    break;
                }
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some(run) = pending.get(i) else { break };
                let t = Instant::now();
                let result = execute_one(run, &opts.eventlab, root, dir, timeout, &cancelled);
                if tx.send((i, result, t.elapsed().as_secs_f64())).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for (i, result, secs) in rx {
            let run = pending[i];
            let log = layout::log_path(&dir, &run.key);
            finished += 1;
            let status = match result {
                Ok(ChildOutcome::Cancelled) => {
                    summary.not_run += 1;
                    finished -= 1;
                    "stopped".to_string()
                }
                Ok(o) if o.is_ok() => {
                    summary.ok += 1;
                    "ok".to_string()
                }
                Ok(o) => {
                    summary.failed.push(FailedRun {
                        key: run.key.clone(),
                        label: run.label(),
                        reason: o.describe(),
                        log: log.clone(),
                    });
                    format!("FAILED ({}; log: {})", o.describe(), log.display())
                }
                Err(e) => {
                    summary.failed.push(FailedRun {
                        key: run.key.clone(),
                        label: run.label(),
                        reason: e.to_string(),
                        log: log.clone(),
                    });
                    format!("FAILED ({e})")
                }
            };
            if opts.progress {
                eprintln!(
                    "[{finished}/{total}] {status} {} ({secs:.1} s)",
                    run.label()
                );
            }
        }
    });
    let attempted = summary.ok + summary.failed.len() + summary.not_run;
    summary.not_run += pending.len() - attempted;
    summary.interrupted_by = crate::signals::received();
    if opts.report && summary.interrupted_by.is_none() {
        summary.report = Some(run_report(&opts.eventlab, &root, &dir));
    }
    summary.elapsed_s = t0.elapsed().as_secs_f64();
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    eventlab_core::atomic::write_bytes(&dir.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

/// Runs one planned run as a child; on success writes its marker.
fn execute_one(
    run: &PlannedRun,
    eventlab: &Path,
    root: &Path,
    dir: &Path,
    timeout: Option<Duration>,
    cancel: &dyn Fn() -> bool,
) -> Result<ChildOutcome, BatchError> {
    marker::remove_marker(dir, &run.key)?;
    let log = layout::log_path(dir, &run.key);
    let outcome = run_child(eventlab, &run.argv(root), &log, timeout, cancel)?;
    if outcome.is_ok() {
        let text =
            std::fs::read_to_string(&log).map_err(|e| BatchError::io("cannot read", &log, e))?;
        let m = DoneMarker {
            run_key: run.key.clone(),
            exit_code: 0,
            finished_utc: eventlab_results::utc_rfc3339(std::time::SystemTime::now()),
            executor: "local".into(),
            records: Some(marker::records_in_output(&text)),
        };
        marker::write_marker(dir, &m)?;
    }
    Ok(outcome)
}

/// `plan.json`: every run with its key and argv (what Slurm tasks and `status` read).
pub fn write_plan(batch: &Batch, root: &Path, dir: &Path) -> Result<(), BatchError> {
    let runs: Vec<serde_json::Value> = batch
        .runs
        .iter()
        .map(|r| serde_json::json!({"key": r.key, "label": r.label(), "run": r, "argv": r.argv(root)}))
        .collect();
    let doc = serde_json::json!({"batch_key": batch.key, "batch_file": batch.path, "results_root": root, "runs": runs});
    eventlab_core::atomic::write_bytes(
        &dir.join("plan.json"),
        serde_json::to_string_pretty(&doc)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    Ok(())
}

/// Runs `eventlab report <root>`, output in `<dir>/report.log`; returns a one-line outcome.
fn run_report(eventlab: &Path, root: &Path, dir: &Path) -> String {
    let log = dir.join("report.log");
    let args = vec!["report".to_string(), root.display().to_string()];
    match run_child(
        eventlab,
        &args,
        &log,
        Some(Duration::from_secs(3600)),
        &|| false,
    ) {
        Ok(o) if o.is_ok() => format!(
            "written under {} (log: {})",
            root.join("report").display(),
            log.display()
        ),
        Ok(o) => format!("eventlab report {}; log: {}", o.describe(), log.display()),
        Err(e) => format!("eventlab report could not run: {e}"),
    }
}

/// Whether another process holds the lock of the batch folder `dir` (read-only check).
pub fn lock_is_held(dir: &Path) -> bool {
    use std::os::fd::AsRawFd;
    let Ok(file) = std::fs::File::open(dir.join("lock")) else {
        return false;
    };
    // SAFETY: flock on a descriptor we own; released when `file` is dropped.
    unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) != 0 }
}

/// An exclusive lock on `<dir>/lock`, held while the returned file lives. The kernel drops
/// it when the process dies, so a killed batch never leaves a stale lock.
fn lock(dir: &Path) -> Result<std::fs::File, BatchError> {
    use std::os::fd::AsRawFd;
    std::fs::create_dir_all(dir).map_err(|e| BatchError::io("cannot create", dir, e))?;
    let path = dir.join("lock");
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(|e| BatchError::io("cannot open", &path, e))?;
    // SAFETY: flock on a descriptor we own.
    let rc = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
    if rc != 0 {
        return Err(BatchError::Locked { path });
    }
    Ok(file)
}
