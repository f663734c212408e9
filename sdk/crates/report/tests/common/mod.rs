//! Fake run directories for the report tests, written through the real `RunDir`.
#![allow(dead_code)]

use std::path::Path;

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_results::*;
use serde_json::{json, Value};

pub struct FakeRun {
    pub dataset: &'static str,
    pub reference: &'static str,
    pub query: &'static str,
    pub baseline: &'static str,
    pub variant: Option<&'static str>,
    pub frames: Value,
    pub repeat: u32,
    pub r1: f64,
    pub r5: f64,
    pub pr_auc: f64,
    pub method_s: f64,
    pub failed: bool,
}

impl FakeRun {
    pub fn new(
        baseline: &'static str,
        variant: Option<&'static str>,
        window_ms: u32,
        repeat: u32,
        r1: f64,
    ) -> Self {
        Self {
            dataset: "qcr_event",
            reference: "normal1",
            query: "fast1",
            baseline,
            variant,
            frames: json!({"window_ms": window_ms, "polarity": "sum", "offset_s": 0}),
            repeat,
            r1,
            r5: (r1 + 0.1).min(1.0),
            pr_auc: r1 / 2.0,
            method_s: 10.0 + f64::from(repeat),
            failed: false,
        }
    }
}

/// Writes `run` under `root` with a small matrix and ground truth; returns its folder.
pub fn write(root: &Path, run: &FakeRun) -> std::path::PathBuf {
    let Value::Object(params) = run.frames.clone() else {
        unreachable!("frames are an object")
    };
    let frames = FrameParams::new(params);
    let key = format!("{}-{}-{}", run.baseline, frames.label, run.repeat).replace('=', "");
    let id = RunIdentity {
        run_key: key,
        baseline: run.baseline.into(),
        variant: run.variant.map(Into::into),
        dataset: run.dataset.into(),
        reference: run.reference.into(),
        query: run.query.into(),
        frames,
        repeat: run.repeat,
    };
    let mut dir = RunDir::create(root, &id).unwrap();
    // 6 refs x 5 queries distance matrix; diagonal truth.
    let (nr, nq) = (6usize, 5usize);
    let data: Vec<f32> = (0..nr * nq)
        .map(|i| ((i * 7919) % 13) as f32 / 13.0)
        .collect();
    let truth: Vec<bool> = (0..nr * nq).map(|i| i / nq == i % nq).collect();
    dir.add_matrix(
        "matrix_raw",
        &ScoreMatrix::new(nr, nq, data, MatrixKind::Distance),
    )
    .unwrap();
    dir.add_ground_truth(
        "gt_raw",
        &truth,
        &GroundTruthSidecar {
            orientation: "ref_x_query".into(),
            ref_place_ids: (0..nr as u32).collect(),
            query_place_ids: (0..nq as u32).collect(),
            params: json!({"tolerance_m": 10}),
        },
    )
    .unwrap();
    let vpr = VprMetrics {
        matrix: "raw".into(),
        recall_at_k: vec![
            RecallAtK {
                k: 1,
                optimistic: run.r1,
                pessimistic: run.r1 - 0.05,
                hits_optimistic: None,
                hits_pessimistic: None,
            },
            RecallAtK {
                k: 5,
                optimistic: run.r5,
                pessimistic: run.r5,
                hits_optimistic: None,
                hits_pessimistic: None,
            },
        ],
        pr_curve: vec![
            PrPoint {
                threshold: None,
                precision: 1.0,
                recall: 0.0,
            },
            PrPoint {
                threshold: Some(0.2),
                precision: 0.9,
                recall: run.r1 / 2.0,
            },
            PrPoint {
                threshold: Some(0.8),
                precision: 0.6,
                recall: run.r1,
            },
        ],
        pr_auc: run.pr_auc,
        n_ref: nr,
        n_query: nq,
        n_query_with_match: Some(nq),
        matrix_file: Some("matrix_raw.npy".into()),
        ground_truth_file: Some("gt_raw.npy".into()),
        ..Default::default()
    };
    let metrics = if run.failed {
        Metrics::default()
    } else {
        Metrics {
            vpr: vec![vpr],
            slam: None,
        }
    };
    let status = if run.failed {
        RunStatus::Failed {
            error: "method exited with status 137".into(),
        }
    } else {
        RunStatus::Ok
    };
    let provenance = Provenance {
        eventlab_version: "0.1.0".into(),
        plugins: vec![],
        config: json!({}),
        config_hash: "0".repeat(64),
        data_files: vec![],
        upstream_commits: Default::default(),
        seeds: [("sampling".to_string(), 42u64)].into(),
        host_name: "test".into(),
        started_utc: "2026-12-14T00:00:00Z".into(),
        finished_utc: "2026-12-14T00:01:00Z".into(),
        status,
        log_path: None,
    };
    let timings = StageTimings {
        data_s: Some(1.0),
        frames_s: Some(2.0),
        ground_truth_s: Some(0.5),
        method_s: Some(run.method_s),
        metrics_s: Some(0.25),
    };
    dir.commit(RunRecord::new(id, metrics, timings, provenance))
        .unwrap()
        .path
}

/// The standard set: windows 33 and 66 of one baseline with repeats, two variants of
/// another, a failed repeat and a count-based run on a second dataset.
pub fn standard_set(root: &Path) {
    for (rep, r1) in [(0, 0.5), (1, 0.7), (2, 0.9)] {
        write(root, &FakeRun::new("sparse_event", None, 33, rep, r1));
    }
    let mut failed = FakeRun::new("sparse_event", None, 33, 3, 0.0);
    failed.failed = true;
    write(root, &failed);
    for (rep, r1) in [(0, 0.2), (1, 0.4)] {
        write(root, &FakeRun::new("sparse_event", None, 66, rep, r1));
    }
    write(
        root,
        &FakeRun::new("vprmethods", Some("method=cosplace"), 33, 0, 0.8),
    );
    write(
        root,
        &FakeRun::new("vprmethods", Some("method=netvlad"), 33, 0, 0.1),
    );
    let mut count = FakeRun::new("sparse_event", None, 0, 0, 0.6);
    count.dataset = "brisbane_event";
    count.reference = "sunset1";
    count.query = "sunset2";
    count.frames = json!({"events_per_frame": 10000, "polarity": "sum"});
    write(root, &count);
}

/// A small RFC 4180 reader for the tests (quoted fields, doubled quotes).
pub fn parse_csv(text: &str) -> Vec<Vec<String>> {
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (true, c) => field.push(c),
            (false, '"') => quoted = true,
            (false, ',') => row.push(std::mem::take(&mut field)),
            (false, '\n') => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (false, c) => field.push(c),
        }
    }
    rows
}

/// Rows of a CSV as maps from column name to text.
pub fn csv_records(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let rows = parse_csv(&std::fs::read_to_string(path).unwrap());
    let header = rows[0].clone();
    rows[1..]
        .iter()
        .map(|r| header.iter().cloned().zip(r.iter().cloned()).collect())
        .collect()
}
