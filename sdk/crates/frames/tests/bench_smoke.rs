//! The frame benchmark end to end on a small recording (the real one is 50 million events
//! and takes minutes; `eventlab bench frames`). What it checks is the benchmark's own
//! honesty: every row is measured, the in-memory paths agree on the frames, and the numpy
//! peer, when numpy is importable, reproduces eventlab's frames exactly.

use eventlab_frames::{run_frames_benchmark, BenchOptions, BenchReport};

fn row<'r>(
    report: &'r BenchReport,
    file: &str,
    mode: &str,
    tool: &str,
) -> &'r eventlab_frames::bench::BenchRow {
    report
        .rows
        .iter()
        .find(|r| r.file == file && r.mode == mode && r.tool == tool)
        .unwrap_or_else(|| panic!("no row {file} / {mode} / {tool}"))
}

#[test]
fn a_small_benchmark_measures_every_row_and_numpy_reproduces_the_frames() {
    let dir = tempfile::tempdir().unwrap();
    let numpy = std::process::Command::new("python3")
        .args(["-c", "import numpy, h5py"])
        .status()
        .is_ok_and(|s| s.success());
    let opts = BenchOptions {
        work_dir: dir.path().to_path_buf(),
        // Above the parallel path's threshold, so "eventlab" is the parallel path on the
        // plain file.
        n_events: eventlab_frames::parallel::MIN_PARALLEL_EVENTS + 200_000,
        duration_s: 2,
        python: numpy.then(|| "python3".to_string()),
        repeats: 2,
        ..BenchOptions::default()
    };
    let report = run_frames_benchmark(&opts).unwrap();
    let modes = ["33 ms windows", "25000 events"];
    for file in ["plain", "gzip4"] {
        for mode in modes {
            let mut tools = vec![
                "floor",
                "read + checks",
                "eventlab pipeline",
                "eventlab",
                "eventlab -> file",
            ];
            let floors = if file == "plain" {
                ["floor, pread", "floor, pread x2"]
            } else {
                ["floor, large reads", "floor, chunks x2"]
            };
            tools.extend(floors);
            for tool in tools {
                let r = row(&report, file, mode, tool);
                assert!(
                    r.seconds.is_some_and(|s| s > 0.0),
                    "{file} {mode} {tool}: {r:?}"
                );
            }
            let frames = row(&report, file, mode, "eventlab").frames;
            assert!(frames.is_some_and(|n| n > 0));
            assert_eq!(row(&report, file, mode, "eventlab pipeline").frames, frames);
            assert_eq!(row(&report, file, mode, "eventlab -> file").frames, frames);
            for floor in std::iter::once("floor").chain(floors) {
                let note = &row(&report, file, mode, floor).note;
                assert!(
                    note.starts_with(&format!("{} events", opts.n_events)),
                    "{note}"
                );
            }
            let peer = row(&report, file, mode, "numpy");
            if numpy {
                assert!(
                    peer.note.starts_with("same frames as eventlab"),
                    "{file} {mode}: {}",
                    peer.note
                );
                assert_eq!(peer.frames, frames);
            } else {
                assert!(peer.seconds.is_none());
            }
        }
    }
    let table = report.to_string();
    assert!(table.contains("goals"), "{table}");
}
