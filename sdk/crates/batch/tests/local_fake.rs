//! The local pool against a tiny fake `eventlab` (a bash script): crashes, failures and
//! hangs are recorded as failed runs with their logs while the batch goes on, and resume
//! redoes exactly the runs that are not complete. (The real-host batches are in
//! `tests/real_host.rs`.)

use std::path::{Path, PathBuf};
use std::time::Duration;

use eventlab_batch::{run_local, Batch, LocalOptions};

fn fake_eventlab(dir: &Path) -> (PathBuf, PathBuf) {
    let pids = dir.join("pids");
    let calls = dir.join("calls");
    let script = dir.join("eventlab");
    let text = format!(
        r#"#!/bin/bash
ulimit -c 0
echo "$*" >> {calls}
echo "fake eventlab $*"
[ "$1" = report ] && exit 0
case "$5" in
  crash) kill -SEGV $$ ;;
  oom) kill -KILL $$ ;;
  fail) echo "error: unknown traverse" >&2; exit 3 ;;
  hang) echo $$ >> {pids}; sleep 60 & echo $! >> {pids}; wait ;;
  *) exit 0 ;;
esac
"#,
        calls = calls.display(),
        pids = pids.display()
    );
    std::fs::write(&script, text).unwrap();
    std::os::unix::fs::PermissionsExt::set_mode(
        &mut std::fs::metadata(&script).unwrap().permissions(),
        0o755,
    );
    std::fs::set_permissions(&script, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    (script, pids)
}

/// Running (not gone, not a zombie waiting for a reaper that is not ours).
fn alive(pid: i32) -> bool {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
    !stat.is_empty() && !stat.contains(") Z ")
}

#[test]
fn crash_failure_and_hang_are_recorded_and_the_batch_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let (eventlab, pids) = fake_eventlab(dir.path());
    let batch_file = dir.path().join("batch.yaml");
    std::fs::write(&batch_file, "batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [ok1, crash, fail, hang, oom, ok2], baselines: [sad], config: {timewindows: [10]}}\n").unwrap();
    let batch = Batch::load(&batch_file).unwrap();
    let results = dir.path().join("results");
    let opts = LocalOptions {
        eventlab: eventlab.clone(),
        jobs: Some(2),
        timeout: Some(Duration::from_secs(1)),
        results: Some(results.clone()),
        report: true,
        progress: false,
    };
    let s = run_local(&batch, &opts).unwrap();
    assert_eq!(
        (s.total, s.ok, s.failed.len(), s.skipped, s.not_run),
        (6, 2, 4, 0, 0),
        "{s}"
    );
    assert_eq!(s.exit_code(), 1);
    let reason = |q: &str| {
        s.failed
            .iter()
            .find(|f| f.label.contains(&format!("->{q} ")))
            .map(|f| f.reason.clone())
            .unwrap_or_default()
    };
    assert!(reason("crash").contains("signal 11"), "{s}");
    assert!(reason("fail").contains("exited with code 3"), "{s}");
    assert!(reason("hang").contains("timed out after 1 s"), "{s}");
    // What the out-of-memory killer does to a process (SIGKILL) is named as such.
    assert!(
        reason("oom").contains("signal 9 (SIGKILL: out of memory"),
        "{s}"
    );
    for f in &s.failed {
        let log = std::fs::read_to_string(&f.log).unwrap();
        assert!(log.contains("fake eventlab run sad synthetic day"), "{log}");
        assert!(log.contains("# outcome"), "{log}");
        assert!(f
            .log
            .starts_with(results.join("batch").join(&batch.key).join("logs")));
    }
    assert!(std::fs::read_to_string(
        &s.failed
            .iter()
            .find(|f| f.label.contains("->fail "))
            .unwrap()
            .log
    )
    .unwrap()
    .contains("error: unknown traverse"));
    // The hung run's whole process group is gone (the script and its background sleep).
    let hung: Vec<i32> = std::fs::read_to_string(&pids)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(hung.len(), 2);
    std::thread::sleep(Duration::from_millis(200));
    assert!(hung.iter().all(|p| !alive(*p)), "{hung:?} still alive");
    assert!(
        s.report
            .as_deref()
            .unwrap_or("")
            .starts_with("written under"),
        "{s}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.batch_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["failed"].as_array().unwrap().len(), 4);

    // Resume: the two complete runs are skipped, the four failed ones are tried again.
    let calls_before = std::fs::read_to_string(dir.path().join("calls"))
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("run "))
        .count();
    let s2 = run_local(&batch, &opts).unwrap();
    assert_eq!((s2.ok, s2.failed.len(), s2.skipped), (0, 4, 2), "{s2}");
    let calls_after = std::fs::read_to_string(dir.path().join("calls"))
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("run "))
        .count();
    assert_eq!(calls_after - calls_before, 4);
    assert!(
        s2.to_string()
            .contains("FAILED sad synthetic day->crash 10ms"),
        "{s2}"
    );
}

#[test]
fn a_missing_binary_fails_every_run_clearly() {
    let dir = tempfile::tempdir().unwrap();
    let batch_file = dir.path().join("batch.yaml");
    std::fs::write(&batch_file, "batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [a], baselines: [sad], config: {timewindows: [10, 20]}}\n").unwrap();
    let batch = Batch::load(&batch_file).unwrap();
    let opts = LocalOptions {
        eventlab: dir.path().join("no-such-eventlab"),
        jobs: None,
        timeout: None,
        results: Some(dir.path().join("r")),
        report: false,
        progress: false,
    };
    let s = run_local(&batch, &opts).unwrap();
    assert_eq!(s.failed.len(), 2);
    assert!(
        s.failed[0].reason.contains("could not start")
            && s.failed[0].reason.contains("no-such-eventlab"),
        "{s}"
    );
}

#[test]
fn a_second_batch_process_on_the_same_results_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (eventlab, _) = fake_eventlab(dir.path());
    let batch_file = dir.path().join("batch.yaml");
    std::fs::write(&batch_file, "batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [hang], baselines: [sad], config: {timewindows: [10]}}\n").unwrap();
    let batch = Batch::load(&batch_file).unwrap();
    let opts = LocalOptions {
        eventlab,
        jobs: None,
        timeout: Some(Duration::from_secs(2)),
        results: Some(dir.path().join("r")),
        report: false,
        progress: false,
    };
    std::thread::scope(|s| {
        let first = s.spawn(|| run_local(&batch, &opts));
        std::thread::sleep(Duration::from_millis(500));
        let second = run_local(&batch, &opts).unwrap_err().to_string();
        assert!(
            second.contains("is locked") && second.contains("lock"),
            "{second}"
        );
        assert_eq!(first.join().unwrap().unwrap().failed.len(), 1);
        assert!(
            !eventlab_batch::slurm::status(&batch, opts.results.as_deref())
                .unwrap()
                .local_running
        );
    });
}
