//! Run directories: layout, round trip, replacement, listing and refusals.

mod common;

use common::{identity, record};
use eventlab_core::{MatrixKind, ScoreMatrix};
use eventlab_results::*;

fn write_run(root: &std::path::Path, key: &str, window: u32, r1: f64) -> CommittedRun {
    let id = identity(key, window);
    let mut dir = RunDir::create(root, &id).unwrap();
    let m = ScoreMatrix::new(
        3,
        2,
        vec![0.1, 0.9, 0.5, 0.2, 0.7, 0.3],
        MatrixKind::Distance,
    );
    dir.add_matrix("matrix_raw", &m).unwrap();
    let sc = GroundTruthSidecar {
        orientation: "ref_x_query".into(),
        ref_place_ids: vec![0, 1, 2],
        query_place_ids: vec![0, 1],
        params: serde_json::json!({"tolerance_m": 5.0}),
    };
    dir.add_ground_truth("gt_raw", &[true, false, false, true, false, false], &sc)
        .unwrap();
    dir.add_bytes("plots/note.txt", b"hello").unwrap();
    dir.commit(record(id, r1, 7)).unwrap()
}

#[test]
fn committed_run_follows_the_layout_and_round_trips() {
    let root = tempfile::tempdir().unwrap();
    let run = write_run(root.path(), "k1", 33, 0.8);
    let rel = run.path.strip_prefix(root.path()).unwrap();
    assert_eq!(
        rel,
        std::path::Path::new(
            "brisbane_event/sunset1_sunset2/vprmethods-method=cosplace/w33ms_pol-sum/k1"
        )
    );
    let back = RunRecord::read(&run.path.join("record.json")).unwrap();
    assert_eq!(back.identity, run.record.identity);
    // NaN survives as null and reads back as NaN.
    assert!(back.metrics.vpr[0].recall(5).unwrap().optimistic.is_nan());
    assert_eq!(back.metrics.vpr[0].recall(1).unwrap().optimistic, 0.8);
    let names: Vec<_> = back.artifacts.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "gt_raw.json",
            "gt_raw.npy",
            "matrix_raw.json",
            "matrix_raw.npy",
            "plots/note.txt"
        ]
    );
    let note = back
        .artifacts
        .iter()
        .find(|a| a.name == "plots/note.txt")
        .unwrap();
    assert_eq!(note.sha256, eventlab_core::cache_key::sha256_hex(b"hello"));
    let m = ScoreMatrix::read(&run.path.join("matrix_raw.npy")).unwrap();
    assert_eq!(m.get(2, 1), 0.3);
    let gt = eventlab_core::npy::read::<bool>(run.path.join("gt_raw.npy")).unwrap();
    assert_eq!(gt.shape, vec![3, 2]);
    // No staging directory is left beside the run.
    let siblings: Vec<_> = std::fs::read_dir(run.path.parent().unwrap())
        .unwrap()
        .collect();
    assert_eq!(siblings.len(), 1);
}

#[test]
fn committing_again_replaces_the_old_run_whole() {
    let root = tempfile::tempdir().unwrap();
    let first = write_run(root.path(), "k1", 33, 0.5);
    std::fs::write(first.path.join("stray.npy"), b"x").unwrap();
    let second = write_run(root.path(), "k1", 33, 0.9);
    assert_eq!(first.path, second.path);
    assert!(
        !second.path.join("stray.npy").exists(),
        "old content must not leak into the new run"
    );
    let listing = list_runs(root.path()).unwrap();
    assert_eq!(listing.runs.len(), 1);
    assert_eq!(
        listing.runs[0].1.metrics.vpr[0].recall_at_k[0].optimistic,
        0.9
    );
    assert_eq!(
        std::fs::read_dir(second.path.parent().unwrap())
            .unwrap()
            .count(),
        1
    );
}

#[test]
fn dropped_run_dir_leaves_nothing() {
    let root = tempfile::tempdir().unwrap();
    let id = identity("k2", 66);
    {
        let mut dir = RunDir::create(root.path(), &id).unwrap();
        dir.add_bytes("a.txt", b"a").unwrap();
        assert!(dir.staging_path().join("a.txt").is_file());
    }
    let listing = list_runs(root.path()).unwrap();
    assert!(
        listing.runs.is_empty() && listing.partial_dirs.is_empty() && listing.unreadable.is_empty()
    );
}

#[test]
fn listing_skips_partials_and_reports_unreadable_records() {
    let root = tempfile::tempdir().unwrap();
    write_run(root.path(), "good", 33, 0.5);
    write_run(root.path(), "good2", 66, 0.6);
    // A killed writer's staging dir with a complete-looking record inside.
    let partial = root
        .path()
        .join("brisbane_event/sunset1_sunset2/x/w1ms/.k.partial-1");
    std::fs::create_dir_all(&partial).unwrap();
    let rec = record(identity("k", 1), 0.1, 1);
    std::fs::write(partial.join("record.json"), rec.to_json()).unwrap();
    // A corrupt record, and a record from a newer schema.
    let bad = root.path().join("other/a_b/m/f/bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(
        bad.join("record.json"),
        b"{\"schema_version\": 1, \"run_key\": 3",
    )
    .unwrap();
    let newer = root.path().join("other/a_b/m/f/newer");
    std::fs::create_dir_all(&newer).unwrap();
    std::fs::write(newer.join("record.json"), b"{\"schema_version\": 99}").unwrap();
    let listing = list_runs(root.path()).unwrap();
    let keys: Vec<_> = listing
        .runs
        .iter()
        .map(|(_, r)| r.identity.run_key.as_str())
        .collect();
    assert_eq!(keys, ["good", "good2"]);
    assert_eq!(listing.partial_dirs, vec![partial]);
    assert_eq!(listing.unreadable.len(), 2);
    let msgs: Vec<String> = listing
        .unreadable
        .iter()
        .map(|(_, e)| e.to_string())
        .collect();
    assert!(
        msgs[0].contains("bad/record.json") && msgs[0].contains("not valid JSON"),
        "{}",
        msgs[0]
    );
    assert!(
        msgs[1].contains("schema 99") && msgs[1].contains("upgrade eventlab"),
        "{}",
        msgs[1]
    );
    assert_eq!(
        remove_stale_partials(&listing, std::time::Duration::from_secs(3600)).unwrap(),
        0
    );
    assert_eq!(
        remove_stale_partials(&listing, std::time::Duration::ZERO).unwrap(),
        1
    );
    assert!(list_runs(root.path()).unwrap().partial_dirs.is_empty());
    assert!(list_runs(&root.path().join("missing"))
        .unwrap_err()
        .to_string()
        .contains("cannot list results folder"));
}

#[test]
fn commit_refuses_a_record_of_another_run_and_bad_names() {
    let root = tempfile::tempdir().unwrap();
    let dir = RunDir::create(root.path(), &identity("k3", 33)).unwrap();
    let err = dir
        .commit(record(identity("k3", 66), 0.5, 1))
        .unwrap_err()
        .to_string();
    assert!(err.contains("frames differs"), "{err}");
    assert!(list_runs(root.path()).unwrap().runs.is_empty());

    let mut dir = RunDir::create(root.path(), &identity("k4", 33)).unwrap();
    dir.add_bytes("a.txt", b"1").unwrap();
    assert!(matches!(
        dir.add_bytes("a.txt", b"2"),
        Err(ResultsError::DuplicateFile { .. })
    ));
    assert!(dir.add_bytes("../escape", b"2").is_err());
    assert!(dir.add_bytes("record.json", b"{}").is_err());
    assert!(dir.add_npy::<f32>("bad.npy", &[2, 2], &[1.0]).is_err());

    let mut bad = identity("k5", 33);
    bad.dataset = "../x".into();
    let err = RunDir::create(root.path(), &bad).unwrap_err().to_string();
    assert!(err.contains("invalid dataset"), "{err}");
}

#[test]
fn an_orphaned_aside_copy_stands_for_the_run_and_is_restored() {
    // Simulates the fallback path killed between its two renames: the old run sits under
    // `.<key>.old-*` and the final name is missing.
    let root = tempfile::tempdir().unwrap();
    let run = write_run(root.path(), "k6", 33, 0.4);
    let aside = run.path.with_file_name(".k6.old-0000000000010000000-1-0");
    std::fs::rename(&run.path, &aside).unwrap();
    let listing = list_runs(root.path()).unwrap();
    assert_eq!(listing.runs.len(), 1);
    assert_eq!(listing.runs[0].0, aside);
    let again = write_run(root.path(), "k6", 33, 0.7);
    assert!(
        !aside.exists(),
        "create() restores the aside copy, commit then replaces it"
    );
    let listing = list_runs(root.path()).unwrap();
    assert_eq!(listing.runs.len(), 1);
    assert_eq!(listing.runs[0].0, again.path);
}
