//! The Slurm executor. The script test always runs; the submission test runs against a real
//! Slurm (e.g. the single-node one of `scripts/slurm-local.sh`) only when `sbatch` is on PATH
//! and `scontrol ping` answers, and prints a SKIP note otherwise.

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use eventlab_batch::{slurm, Batch};

#[test]
fn the_array_script_carries_resources_and_each_runs_argv() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("batch.yaml");
    std::fs::write(&file, "slurm: {cpus_per_task: 4, mem: 16G, gpus: 1, time: \"02:00:00\", partition: gpu, max_parallel: 3, extra_args: [\"--constraint=a100\"]}\nbatch_experiments:\n  - {dataset: synthetic, reference: day, queries: [fast], baselines: [sad], config: {timewindows: [33, 66]}, baseline_config: {sad: {metric: \"it's\"}}}\n").unwrap();
    let batch = Batch::load(&file).unwrap();
    let runs: Vec<_> = batch.runs.iter().collect();
    let bd = dir.path().join("r/batch/k");
    let text = slurm::script_text(
        &batch.key,
        &runs,
        &batch.file.slurm,
        Path::new("/opt/eventlab"),
        &dir.path().join("r"),
        &bd,
        dir.path(),
    );
    for line in [
        "#SBATCH --array=0-1%3",
        "#SBATCH --cpus-per-task=4",
        "#SBATCH --mem=16G",
        "#SBATCH --gres=gpu:1",
        "#SBATCH --time=02:00:00",
        "#SBATCH --partition=gpu",
        "#SBATCH --constraint=a100",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing {line:?} in\n{text}"
        );
    }
    assert!(
        text.contains(&format!("0) KEY={};", runs[0].key))
            && text.contains(&format!("1) KEY={};", runs[1].key))
    );
    // The script is valid bash, and index 1 expands to exactly run 1's argv.
    let script = dir.path().join("array.sh");
    let probe = text.replace(
        "\"$EVENTLAB\" \"${ARGV[@]}\" >> \"$LOG\" 2>&1",
        "printf '%s\\n' \"${ARGV[@]}\" > \"$BATCH_DIR/argv\"",
    );
    std::fs::write(&script, probe).unwrap();
    let st = Command::new("bash")
        .arg(&script)
        .env("SLURM_ARRAY_TASK_ID", "1")
        .status()
        .unwrap();
    assert!(st.success());
    let argv: Vec<String> = std::fs::read_to_string(bd.join("argv"))
        .unwrap()
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(argv, runs[1].argv(&dir.path().join("r")));
    assert!(
        argv.iter()
            .any(|a| a == "baselines.sad={\"metric\": \"it's\"}"),
        "{argv:?}"
    );
    // A successful task leaves its marker, atomically named.
    let marker =
        std::fs::read_to_string(bd.join("done").join(format!("{}.json", runs[1].key))).unwrap();
    let m: eventlab_batch::DoneMarker = serde_json::from_str(&marker).unwrap();
    assert_eq!(
        (m.run_key.as_str(), m.exit_code, m.executor.as_str()),
        (runs[1].key.as_str(), 0, "slurm")
    );
}

fn slurm_available() -> Result<(), String> {
    let ping = Command::new("scontrol")
        .arg("ping")
        .output()
        .map_err(|e| format!("scontrol: {e}"))?;
    let text = String::from_utf8_lossy(&ping.stdout);
    if Command::new("sbatch").arg("--version").output().is_err() {
        return Err("sbatch is not on PATH".into());
    }
    if !text.contains("UP") {
        return Err(format!("scontrol ping: {}", text.trim()));
    }
    Ok(())
}

#[test]
fn a_small_batch_runs_as_a_job_array() {
    if let Err(why) = slurm_available() {
        eprintln!("SKIP a_small_batch_runs_as_a_job_array: no Slurm here ({why}); start one with `sudo scripts/slurm-local.sh`");
        return;
    }
    let t0 = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let file = common::synthetic_batch(dir.path(), &["sad"], &["day2", "nosuch"], &[250, 500]);
    let mut text = std::fs::read_to_string(&file).unwrap();
    text = format!("slurm: {{cpus_per_task: 1, mem: 1G, time: \"00:10:00\"}}\n{text}");
    std::fs::write(&file, text).unwrap();
    let batch = Batch::load(&file).unwrap();
    let results = dir.path().join("results");
    let sub = slurm::submit(&batch, &common::eventlab_bin(), Some(&results))
        .unwrap()
        .unwrap();
    assert_eq!((sub.tasks, sub.skipped), (4, 0));
    let st = slurm::wait(
        &batch,
        Some(&results),
        Duration::from_millis(500),
        Duration::from_secs(600),
    )
    .unwrap();
    assert!(st.settled(), "still queued after 10 minutes: {st}");
    // The two day2 runs complete; the two runs of a traverse that does not exist fail with logs.
    assert_eq!(st.complete, 2, "{st}");
    assert_eq!(st.incomplete.len(), 2, "{st}");
    for r in &st.incomplete {
        assert!(r.label.contains("->nosuch"), "{st}");
        let outcome = r.outcome.as_deref().unwrap_or("");
        assert!(
            outcome.starts_with("exit code ") && outcome != "exit code 0",
            "{st}"
        );
        let log = std::fs::read_to_string(r.log.as_ref().unwrap()).unwrap();
        assert!(
            log.contains("eventlab batch (slurm job") && log.contains("nosuch"),
            "{log}"
        );
    }
    let runs = common::runs(&results);
    assert_eq!(runs.len(), 2, "{runs:?}");
    // Resubmitting sends only the incomplete runs.
    let again = slurm::submit(&batch, &common::eventlab_bin(), Some(&results))
        .unwrap()
        .unwrap();
    assert_eq!((again.tasks, again.skipped), (2, 2));
    let st = slurm::wait(
        &batch,
        Some(&results),
        Duration::from_millis(500),
        Duration::from_secs(600),
    )
    .unwrap();
    assert_eq!((st.complete, st.jobs.len()), (2, 2), "{st}");
    eprintln!("slurm test: {:.1} s", t0.elapsed().as_secs_f64());
}

/// The issue's acceptance case: the same synthetic batch (2 methods x 2 queries x 3 windows)
/// completes locally and as a Slurm job array, with identical results: the same run keys
/// and bit-identical metrics for every run.
#[test]
fn local_and_slurm_give_identical_results() {
    if let Err(why) = slurm_available() {
        eprintln!("SKIP local_and_slurm_give_identical_results: no Slurm here ({why}); start one with `sudo scripts/slurm-local.sh`");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = common::synthetic_batch(
        dir.path(),
        &["sad", "sparse_event"],
        &["day2", "fast"],
        &[250, 500, 1000],
    );
    let batch = Batch::load(&file).unwrap();
    assert_eq!(batch.runs.len(), 12);

    let local_root = dir.path().join("local");
    let opts = eventlab_batch::LocalOptions {
        eventlab: common::eventlab_bin(),
        jobs: Some(2),
        timeout: Some(Duration::from_secs(600)),
        results: Some(local_root.clone()),
        report: false,
        progress: false,
    };
    let s = eventlab_batch::run_local(&batch, &opts).unwrap();
    assert_eq!((s.ok, s.failed.len()), (12, 0), "{s}");

    let slurm_root = dir.path().join("slurm");
    let sub = slurm::submit(&batch, &common::eventlab_bin(), Some(&slurm_root))
        .unwrap()
        .unwrap();
    assert_eq!(sub.tasks, 12);
    let st = slurm::wait(
        &batch,
        Some(&slurm_root),
        Duration::from_millis(500),
        Duration::from_secs(900),
    )
    .unwrap();
    assert_eq!(st.complete, 12, "{st}");

    let metrics_by_key = |root: &Path| -> std::collections::BTreeMap<String, serde_json::Value> {
        eventlab_results::list_runs(root)
            .unwrap()
            .runs
            .into_iter()
            .map(|(_, r)| {
                (
                    r.identity.run_key.clone(),
                    serde_json::to_value(&r.metrics).unwrap(),
                )
            })
            .collect()
    };
    let local = metrics_by_key(&local_root);
    let on_slurm = metrics_by_key(&slurm_root);
    assert_eq!(local.len(), 12);
    assert_eq!(
        local.keys().collect::<Vec<_>>(),
        on_slurm.keys().collect::<Vec<_>>(),
        "run keys differ between executors"
    );
    for (key, m) in &local {
        assert_eq!(
            m, &on_slurm[key],
            "run {key}: metrics differ between local and Slurm"
        );
    }
}
