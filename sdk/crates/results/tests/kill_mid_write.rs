//! A writer killed with SIGKILL at arbitrary moments leaves the old run or the new one.
//!
//! The test re-runs this test binary as a child (`crash_child`, ignored in normal runs)
//! that rewrites the same run directory over and over, each generation with every file
//! stamped with the generation number. The parent kills it after a range of delays and
//! checks, after each kill, that exactly one complete, self-consistent run is visible and
//! that it is the last generation the child reported (old) or the one after it (new).
//! While the child runs, an observer thread also opens `record.json` through the final
//! path in a tight loop: it must exist and parse at every moment (a writer that deleted
//! the old directory before moving the new one in would be caught here).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use eventlab_results::*;

const ROOT_VAR: &str = "EVENTLAB_RESULTS_KILL_TEST_ROOT";
const N: usize = 128; // matrix side: 64 KiB per matrix, so a generation takes a few ms

fn progress_file(root: &Path) -> PathBuf {
    root.join("progress.txt")
}

fn read_progress(root: &Path) -> u64 {
    std::fs::read_to_string(progress_file(root))
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(0)
}

/// Writes one generation of the run.
fn write_generation(root: &Path, gen: u64) {
    let id = common::identity("same_key", 33);
    let mut dir = RunDir::create(root, &id).expect("create");
    let value = gen as f32;
    let m = eventlab_core::ScoreMatrix::new(
        N,
        N,
        vec![value; N * N],
        eventlab_core::MatrixKind::Distance,
    );
    dir.add_matrix("matrix_raw", &m).expect("matrix");
    for i in 0..4 {
        dir.add_bytes(&format!("plots/p{i}.txt"), gen.to_string().as_bytes())
            .expect("plot");
    }
    dir.commit(common::record(id, 0.5, gen)).expect("commit");
}

#[test]
#[ignore = "child process of kill_at_any_moment_leaves_old_or_new; runs only when spawned by it"]
fn crash_child() {
    let Some(root) = std::env::var_os(ROOT_VAR) else {
        return;
    };
    let root = PathBuf::from(root);
    let start = read_progress(&root);
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut gen = start + 1;
    // Bounded: stops by itself if the parent never kills it.
    while Instant::now() < deadline {
        write_generation(&root, gen);
        eventlab_core::atomic::write_bytes(&progress_file(&root), gen.to_string().as_bytes())
            .expect("progress");
        gen += 1;
    }
}

/// Checks the visible state; returns the visible generation.
fn check_state(root: &Path, reported: u64) -> u64 {
    let listing = list_runs(root).expect("list");
    assert!(
        listing.unreadable.is_empty(),
        "unreadable runs after a kill: {:?}",
        listing.unreadable
    );
    assert_eq!(
        listing.runs.len(),
        1,
        "expected exactly one visible run, found {:?}",
        listing.runs
    );
    let (path, rec) = &listing.runs[0];
    let gen = rec.provenance.seeds["sampling"];
    assert!(
        gen == reported || gen == reported + 1,
        "visible generation {gen}, but the child had reported {reported}: neither old nor new"
    );
    let m = eventlab_core::ScoreMatrix::read(&path.join("matrix_raw.npy"))
        .expect("matrix of the visible run");
    assert!(
        m.data.iter().all(|&v| v == gen as f32),
        "matrix mixes generations"
    );
    for i in 0..4 {
        let text =
            std::fs::read_to_string(path.join(format!("plots/p{i}.txt"))).expect("plot file");
        assert_eq!(
            text,
            gen.to_string(),
            "plot p{i} is from another generation"
        );
    }
    for a in &rec.artifacts {
        let sha = eventlab_core::cache_key::sha256_file(&path.join(&a.name)).expect("artifact");
        assert_eq!(
            sha, a.sha256,
            "artifact {} does not match its record",
            a.name
        );
    }
    gen
}

#[test]
fn kill_at_any_moment_leaves_old_or_new() {
    let root = tempfile::tempdir().unwrap();
    let exe = std::env::current_exe().unwrap();
    write_generation(root.path(), 0);
    let final_dir = list_runs(root.path()).unwrap().runs[0].0.clone();
    let mut observations = 0u64;
    // 40 kills at delays spread over 0..29 ms (deterministic), so they land in every phase
    // of a generation (staging writes, syncs, the record, the swap, the clean-up).
    let delays_ms: Vec<u64> = (0..40u64).map(|i| (i * 7) % 30).collect();
    let mut advanced = 0;
    for (i, delay) in delays_ms.iter().enumerate() {
        let before = read_progress(root.path());
        let mut child = Command::new(&exe)
            .args([
                "--ignored",
                "--exact",
                "crash_child",
                "--test-threads=1",
                "--quiet",
            ])
            .env(ROOT_VAR, root.path())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let observer = {
            let stop = Arc::clone(&stop);
            let record = final_dir.join("record.json");
            std::thread::spawn(move || {
                let mut seen = 0u64;
                while !stop.load(Ordering::Relaxed) {
                    let text = std::fs::read_to_string(&record).unwrap_or_else(|e| {
                        panic!(
                            "observer: {} missing while the writer ran: {e}",
                            record.display()
                        )
                    });
                    RunRecord::from_json(&text, &record).expect("observer: record.json incomplete");
                    seen += 1;
                }
                seen
            })
        };
        // Let the child get past start-up (its first generation) on half of the rounds, so
        // kills land both early and in the middle of later generations.
        if i % 2 == 1 {
            let t0 = Instant::now();
            while read_progress(root.path()) == before && t0.elapsed() < Duration::from_secs(20) {
                std::thread::sleep(Duration::from_millis(1));
            }
        }
        std::thread::sleep(Duration::from_millis(*delay));
        child.kill().unwrap(); // SIGKILL on Unix
        child.wait().unwrap();
        stop.store(true, Ordering::Relaxed);
        observations += observer
            .join()
            .expect("the observer saw the run directory missing or incomplete");
        let reported = read_progress(root.path());
        let gen = check_state(root.path(), reported);
        if gen > before {
            advanced += 1;
        }
        // Keep the next child's numbering after whatever is visible now.
        eventlab_core::atomic::write_bytes(&progress_file(root.path()), gen.to_string().as_bytes())
            .unwrap();
    }
    let partials = list_runs(root.path()).unwrap().partial_dirs.len();
    println!(
        "kill test: {advanced} of {} rounds published new generations; {partials} partial dirs left by kills; {observations} concurrent observations",
        delays_ms.len()
    );
    assert!(
        advanced > 0,
        "the child never committed: the test did not exercise replacement"
    );
}
