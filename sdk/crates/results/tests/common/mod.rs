//! Records shared by the integration tests.
#![allow(dead_code)]

use eventlab_results::*;
use serde_json::json;

pub fn identity(key: &str, window_ms: u32) -> RunIdentity {
    let serde_json::Value::Object(params) = json!({"window_ms": window_ms, "polarity": "sum"})
    else {
        unreachable!("literal object")
    };
    RunIdentity {
        run_key: key.into(),
        baseline: "vprmethods".into(),
        variant: Some("method=cosplace".into()),
        dataset: "brisbane_event".into(),
        reference: "sunset1".into(),
        query: "sunset2".into(),
        frames: FrameParams::new(params),
        repeat: 0,
    }
}

pub fn record(id: RunIdentity, r1: f64, seed: u64) -> RunRecord {
    let metrics = Metrics {
        vpr: vec![VprMetrics {
            matrix: "raw".into(),
            recall_at_k: vec![
                RecallAtK {
                    k: 1,
                    optimistic: r1,
                    pessimistic: r1 - 0.01,
                    hits_optimistic: None,
                    hits_pessimistic: None,
                },
                RecallAtK {
                    k: 5,
                    optimistic: f64::NAN,
                    pessimistic: f64::NAN,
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
                    threshold: Some(0.5),
                    precision: 0.75,
                    recall: 0.5,
                },
            ],
            pr_auc: 0.6,
            n_ref: 3,
            n_query: 2,
            n_query_with_match: Some(2),
            matrix_file: Some("matrix_raw.npy".into()),
            ground_truth_file: Some("gt_raw.npy".into()),
            kind: Some(eventlab_core::MatrixKind::Distance),
            recall_at_100_precision: Some(0.25),
            ..Default::default()
        }],
        slam: None,
    };
    let timings = StageTimings {
        data_s: Some(0.5),
        frames_s: Some(1.25),
        method_s: Some(3.0),
        ..Default::default()
    };
    let provenance = Provenance {
        eventlab_version: "0.1.0".into(),
        plugins: vec![PluginProvenance {
            name: "vprmethods".into(),
            kind: "baseline".into(),
            version: "0.1.0".into(),
            api_version: "1.0.0".into(),
        }],
        config: json!({"timewindows_ms": [33]}),
        config_hash: "ab".repeat(32),
        data_files: vec![FileChecksum {
            path: "/data/sunset1.h5".into(),
            sha256: "cd".repeat(32),
        }],
        upstream_commits: [(
            "gmberton/VPR-methods-evaluation".to_string(),
            "0123abc".to_string(),
        )]
        .into(),
        seeds: [("sampling".to_string(), seed)].into(),
        host_name: "testhost".into(),
        started_utc: "2026-12-14T16:00:00Z".into(),
        finished_utc: "2026-12-14T16:00:05Z".into(),
        status: RunStatus::Ok,
        log_path: Some("run.log".into()),
    };
    RunRecord::new(id, metrics, timings, provenance)
}
