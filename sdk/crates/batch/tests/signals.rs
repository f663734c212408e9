//! SIGTERM stops a local batch: its children (whole process groups) are killed, the runs
//! they were doing are neither failed nor complete, and the next call redoes them.
//! One test in its own binary: the signal flag is process-wide.

use std::path::Path;
use std::time::{Duration, Instant};

use eventlab_batch::{run_local, Batch, LocalOptions};

fn write_fake(dir: &Path) -> std::path::PathBuf {
    let script = dir.join("eventlab");
    let pids = dir.join("pids");
    std::fs::write(&script, format!("#!/bin/bash\ncase \"$5\" in\n  quick) exit 0 ;;\n  *) echo $$ >> {p}; sleep 60 & echo $! >> {p}; wait ;;\nesac\n", p = pids.display())).unwrap();
    std::fs::set_permissions(&script, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    script
}

#[test]
fn sigterm_kills_the_children_and_the_batch_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let eventlab = write_fake(dir.path());
    let batch_file = dir.path().join("batch.yaml");
    std::fs::write(&batch_file, "batch_experiments:\n  - {dataset: synthetic, reference: day, queries: [quick, slow1, slow2, slow3], baselines: [sad], config: {timewindows: [10]}}\n").unwrap();
    let batch = Batch::load(&batch_file).unwrap();
    let opts = LocalOptions {
        eventlab,
        jobs: Some(2),
        timeout: None,
        results: Some(dir.path().join("r")),
        report: true,
        progress: false,
    };
    let t0 = Instant::now();
    let summary = std::thread::scope(|s| {
        let h = s.spawn(|| run_local(&batch, &opts));
        // Wait until two slow children are running, then SIGTERM this process.
        while std::fs::read_to_string(dir.path().join("pids"))
            .unwrap_or_default()
            .lines()
            .count()
            < 4
        {
            std::thread::sleep(Duration::from_millis(20));
            assert!(
                t0.elapsed() < Duration::from_secs(20),
                "children did not start"
            );
        }
        // SAFETY: raising a signal whose handler run_local installed.
        unsafe { libc::raise(libc::SIGTERM) };
        h.join().unwrap().unwrap()
    });
    assert!(
        t0.elapsed() < Duration::from_secs(15),
        "the batch took {:?} to stop",
        t0.elapsed()
    );
    assert_eq!(summary.interrupted_by, Some(libc::SIGTERM));
    assert_eq!(summary.exit_code(), 128 + libc::SIGTERM);
    assert_eq!(summary.ok, 1);
    assert!(summary.failed.is_empty(), "{summary}");
    assert_eq!(summary.not_run, 3);
    assert!(
        summary.report.is_none(),
        "no report for an interrupted batch"
    );
    std::thread::sleep(Duration::from_millis(200));
    for pid in std::fs::read_to_string(dir.path().join("pids"))
        .unwrap()
        .lines()
        .map(|l| l.parse::<i32>().unwrap())
    {
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap_or_default();
        assert!(
            stat.is_empty() || stat.contains(") Z "),
            "pid {pid} survived: {stat}"
        );
    }
    eventlab_batch::signals::clear();
    // Resume with a fake that finishes at once: only the three interrupted runs run.
    std::fs::write(dir.path().join("eventlab"), "#!/bin/bash\nexit 0\n").unwrap();
    let again = run_local(&batch, &opts).unwrap();
    assert_eq!(
        (again.ok, again.skipped, again.failed.len()),
        (3, 1, 0),
        "{again}"
    );
}
