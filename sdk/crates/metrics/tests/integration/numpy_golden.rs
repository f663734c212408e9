//! Bit-for-bit comparison with NumPy: the fixtures in `tests/fixtures/numpy_golden` were
//! written by `tests/fixtures/make_numpy_golden.py` (NumPy 1.26.4 and 2.4.6 gave identical
//! files), which computes createPR(single) + np.trapz and the Event-LAB recall counts with
//! NumPy itself. Distance cases are scored by NumPy as the similarity matrix `-D`.

use std::path::PathBuf;

use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_metrics::{evaluate, GtMatrix, MetricsParams};
use serde_json::Value;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/numpy_golden")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|b| f64::from_bits(b.as_u64().unwrap()))
        .collect()
}

fn counts(v: &Value) -> Vec<usize> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_u64().unwrap() as usize)
        .collect()
}

#[test]
fn pr_auc_and_recall_match_numpy_bit_for_bit() {
    let dir = fixtures();
    let text = std::fs::read_to_string(dir.join("expected.json")).unwrap();
    let expected: Value = serde_json::from_str(&text).unwrap();
    let ks = counts(&expected["ks"]);
    let n_thresholds = expected["n_thresholds"].as_u64().unwrap() as usize;
    let cases = expected["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 5);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let kind: MatrixKind = case["kind"].as_str().unwrap().parse().unwrap();
        let m = ScoreMatrix::read_bare(&dir.join(format!("{name}_matrix.npy")), kind).unwrap();
        let gt = GtMatrix::read_npy(&dir.join(format!("{name}_gt.npy"))).unwrap();
        let rep = evaluate(
            &m,
            &gt,
            &MetricsParams {
                ks: ks.clone(),
                n_thresholds,
                threads: None,
            },
        )
        .unwrap();
        let curve = rep.pr_curve.as_ref().unwrap();
        assert_eq!(
            curve.precision,
            floats(&case["precision_bits"]),
            "{name}: precision"
        );
        assert_eq!(curve.recall, floats(&case["recall_bits"]), "{name}: recall");
        let auc = f64::from_bits(case["auc_bits"].as_u64().unwrap());
        assert_eq!(
            rep.pr_auc.unwrap().to_bits(),
            auc.to_bits(),
            "{name}: auc {} vs numpy {auc}",
            rep.pr_auc.unwrap()
        );
        let hits = &case["recall_hits"];
        let recalls = rep.recall_at_k.as_ref().unwrap();
        assert_eq!(
            recalls[0].n_queries,
            hits["n_queries"].as_u64().unwrap() as usize,
            "{name}"
        );
        let opt: Vec<usize> = recalls.iter().map(|r| r.hits_optimistic).collect();
        let pes: Vec<usize> = recalls.iter().map(|r| r.hits_pessimistic).collect();
        assert_eq!(opt, counts(&hits["optimistic"]), "{name}: optimistic");
        assert_eq!(pes, counts(&hits["pessimistic"]), "{name}: pessimistic");
    }
}
