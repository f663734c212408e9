//! Benchmark of the report's heavy parts, printed as ratios against the I/O floor.
//!
//! `cargo run -p eventlab-report --release --example bench_report -- [side] [runs] [overlay.png]`
//! (the optional third argument saves the benchmark's overlay figure for a look)
//!
//! - the match overlay of a `side x side` matrix against the time to read the same matrix
//!   `.npy` back from disk (the floor: the overlay needs every score);
//! - a whole report over `runs` fake run directories (small matrices), per run.
//!
//! Each step prints wall time and CPU time (Linux `/proc/thread-self/schedstat`): on a
//! shared machine the CPU time is the stable number; writes are dominated by fsync waits.

use std::time::Instant;

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_results::*;
use serde_json::json;

/// CPU time of this thread in seconds (NaN where /proc is unavailable).
fn cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|t| {
            t.split_whitespace()
                .next()
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map_or(f64::NAN, |ns| ns / 1e9)
}

/// Runs `f`, returning its value, wall seconds and CPU seconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let (t, c) = (Instant::now(), cpu_s());
    let v = f();
    (v, t.elapsed().as_secs_f64(), cpu_s() - c)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let side: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(4000);
    let n_runs: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(200);
    let dir = tempfile::tempdir().expect("temp dir");

    // Overlay versus reading the matrix.
    // Noise plus a low-distance band along the diagonal (what a working method produces).
    let data: Vec<f32> = (0..side * side)
        .map(|i| {
            let noise = ((i as u64 * 2_654_435_761) % 997) as f32;
            let off = (i / side).abs_diff(i % side) as f32;
            noise * 0.5 + off.min(500.0)
        })
        .collect();
    let truth: Vec<bool> = (0..side * side)
        .map(|i| (i / side).abs_diff(i % side) <= 2)
        .collect();
    let m = ScoreMatrix::new(side, side, data, MatrixKind::Distance);
    let path = dir.path().join("m.npy");
    m.write(&path).expect("write matrix");
    let (back, read_s, read_c) = timed(|| ScoreMatrix::read(&path).expect("read matrix"));
    let (raster, raster_s, raster_c) =
        timed(|| eventlab_report::plots::overlay_raster(&back, &truth).expect("overlay"));
    let ((fig, _), figure_s, figure_c) =
        timed(|| eventlab_report::plots::overlay_figure("bench", &back, &truth).expect("figure"));
    if let Some(out) = args.get(3) {
        std::fs::write(out, &fig.png).expect("write overlay PNG");
        std::fs::write(std::path::Path::new(out).with_extension("svg"), &fig.svg)
            .expect("write overlay SVG");
    }
    println!(
        "overlay {side}x{side} -> {}x{} px: read .npy {read_s:.3} s wall / {read_c:.3} s cpu; \
         raster {raster_s:.3} / {raster_c:.3} s ({:.2}x read cpu); raster+PNG+SVG {figure_s:.3} / {figure_c:.3} s \
         ({:.2}x read cpu); PNG {} KiB, SVG {} KiB",
        raster.width,
        raster.height,
        raster_c / read_c,
        figure_c / read_c,
        fig.png.len() / 1024,
        fig.svg.len() / 1024
    );

    // A whole report over many small runs.
    let root = dir.path().join("results");
    let (t, write_c0) = (Instant::now(), cpu_s());
    for i in 0..n_runs {
        let window = [33u32, 66, 120, 250][i % 4];
        let serde_json::Value::Object(p) = json!({ "window_ms": window }) else {
            unreachable!()
        };
        let id = RunIdentity {
            run_key: format!("k{i}"),
            baseline: format!("method{}", i % 5),
            variant: None,
            dataset: "d".into(),
            reference: "r".into(),
            query: "q".into(),
            frames: FrameParams::new(p),
            repeat: (i / 20) as u32,
        };
        let mut rd = RunDir::create(&root, &id).expect("run dir");
        let small = ScoreMatrix::new(
            50,
            40,
            (0..2000).map(|v| (v % 17) as f32).collect(),
            MatrixKind::Distance,
        );
        rd.add_matrix("matrix", &small).expect("matrix");
        let sc = GroundTruthSidecar {
            orientation: "ref_x_query".into(),
            ref_place_ids: (0..50).collect(),
            query_place_ids: (0..40).collect(),
            params: json!({}),
        };
        rd.add_ground_truth(
            "gt",
            &(0..2000).map(|v| v % 41 == 0).collect::<Vec<_>>(),
            &sc,
        )
        .expect("gt");
        let vpr = VprMetrics {
            matrix: "raw".into(),
            recall_at_k: vec![RecallAtK {
                k: 1,
                optimistic: (i % 10) as f64 / 10.0,
                pessimistic: 0.0,
                hits_optimistic: None,
                hits_pessimistic: None,
            }],
            pr_curve: (0..100)
                .map(|j| PrPoint {
                    threshold: Some(j as f64),
                    precision: 1.0 - j as f64 / 100.0,
                    recall: j as f64 / 100.0,
                })
                .collect(),
            pr_auc: 0.5,
            n_ref: 50,
            n_query: 40,
            n_query_with_match: None,
            matrix_file: Some("matrix.npy".into()),
            ground_truth_file: Some("gt.npy".into()),
            ..Default::default()
        };
        let prov = Provenance {
            eventlab_version: "0".into(),
            plugins: vec![],
            config: json!({}),
            config_hash: String::new(),
            data_files: vec![],
            upstream_commits: Default::default(),
            seeds: Default::default(),
            host_name: "bench".into(),
            started_utc: String::new(),
            finished_utc: String::new(),
            status: RunStatus::Ok,
            log_path: None,
        };
        let rec = RunRecord::new(
            id,
            Metrics {
                vpr: vec![vpr],
                slam: None,
            },
            StageTimings::default(),
            prov,
        );
        rd.commit(rec).expect("commit");
    }
    let (write_s, write_c) = (t.elapsed().as_secs_f64(), cpu_s() - write_c0);
    let (listing, list_s, list_c) = timed(|| list_runs(&root).expect("list"));
    let (s, report_s, report_c) =
        timed(|| eventlab_report::build_report(&root, &dir.path().join("report")).expect("report"));
    let per_run = |x: f64| x * 1e3 / n_runs as f64;
    println!(
        "{n_runs} runs: write {:.2} ms/run wall, {:.2} ms/run cpu; list_runs {:.2} / {:.2} ms/run ({} found); \
         report {report_s:.2} s wall / {report_c:.2} s cpu ({} groups, {} files; {:.1}x the listing cpu)",
        per_run(write_s),
        per_run(write_c),
        per_run(list_s),
        per_run(list_c),
        listing.runs.len(),
        s.n_groups,
        s.files.len(),
        report_c / list_c
    );
}
