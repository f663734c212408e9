//! `metrics_command`: the kind from the sidecar or the caller, files named in errors.

use eventlab_core::npy;
use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_metrics::{metrics_command, GtMatrix, MetricsError};

fn write_case(
    dir: &std::path::Path,
    with_sidecar: bool,
) -> (std::path::PathBuf, std::path::PathBuf) {
    // 2 refs x 2 queries, distance: q0 best r0 (positive), q1 best r0 (positive is r1).
    let m = ScoreMatrix::new(2, 2, vec![0.1, 0.2, 0.9, 0.8], MatrixKind::Distance);
    let mp = dir.join("m.npy");
    if with_sidecar {
        m.write(&mp).unwrap();
    } else {
        npy::write(&mp, &[2, 2], &m.data).unwrap();
    }
    let gp = dir.join("gt.npy");
    GtMatrix::new(2, 2, vec![true, false, false, true])
        .unwrap()
        .write_npy(&gp)
        .unwrap();
    (mp, gp)
}

#[test]
fn kind_comes_from_the_sidecar() {
    let dir = tempfile::tempdir().unwrap();
    let (mp, gp) = write_case(dir.path(), true);
    let rep = metrics_command(&mp, &gp, None, &[1, 2]).unwrap();
    assert_eq!(rep.kind, MatrixKind::Distance);
    // q0: n_better 0 -> hit@1; q1: positive r1 (0.8) has r0 (0.2) better -> hit@2 only.
    let hits: Vec<usize> = rep
        .recall_at_k
        .as_ref()
        .unwrap()
        .iter()
        .map(|r| r.hits_optimistic)
        .collect();
    assert_eq!(hits, vec![1, 2]);
    assert!(metrics_command(&mp, &gp, Some(MatrixKind::Distance), &[]).is_ok());
    let err = metrics_command(&mp, &gp, Some(MatrixKind::Similarity), &[1]).unwrap_err();
    assert!(matches!(err, MetricsError::KindConflict { .. }), "{err}");
    assert!(err.to_string().contains("m.npy"), "{err}");
}

#[test]
fn bare_matrix_needs_a_kind() {
    let dir = tempfile::tempdir().unwrap();
    let (mp, gp) = write_case(dir.path(), false);
    let err = metrics_command(&mp, &gp, None, &[1]).unwrap_err();
    assert!(matches!(err, MetricsError::MissingKind { .. }));
    assert!(
        err.to_string().contains("m.json") && err.to_string().contains("--kind"),
        "{err}"
    );
    let rep = metrics_command(&mp, &gp, Some(MatrixKind::Distance), &[]).unwrap();
    assert_eq!(
        rep.recall_at_k
            .as_ref()
            .unwrap()
            .iter()
            .map(|r| r.k)
            .collect::<Vec<_>>(),
        vec![1, 5, 10]
    );
}

#[test]
fn float64_matrix_and_uint8_gt_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let mp = dir.path().join("m64.npy");
    npy::write(&mp, &[2, 2], &[0.1f64, 0.2, 0.9, 0.8]).unwrap();
    let gp = dir.path().join("gt8.npy");
    npy::write(&gp, &[2, 2], &[1u8, 0, 0, 1]).unwrap();
    let rep = metrics_command(&mp, &gp, Some(MatrixKind::Distance), &[1]).unwrap();
    assert_eq!(rep.recall(1).unwrap().hits_optimistic, 1);
}

#[test]
fn bad_files_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let (mp, _) = write_case(dir.path(), false);
    let missing = dir.path().join("nope.npy");
    let err = metrics_command(&mp, &missing, Some(MatrixKind::Distance), &[1]).unwrap_err();
    assert!(err.to_string().contains("nope.npy"), "{err}");
    let gp = dir.path().join("wrong_shape.npy");
    GtMatrix::empty(3, 2).write_npy(&gp).unwrap();
    let err = metrics_command(&mp, &gp, Some(MatrixKind::Distance), &[1]).unwrap_err();
    assert!(matches!(err, MetricsError::ShapeMismatch { .. }), "{err}");
    let garbage = dir.path().join("garbage.npy");
    std::fs::write(&garbage, b"not numpy").unwrap();
    let err = metrics_command(&garbage, &gp, Some(MatrixKind::Distance), &[1]).unwrap_err();
    assert!(err.to_string().contains("garbage.npy"), "{err}");
}
