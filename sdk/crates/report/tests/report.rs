//! build_report over fake run directories: grouping, statistics, determinism, outputs.

mod common;

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

use common::{csv_records, standard_set};
use eventlab_report::{build_report, ReportError, MARKER_FILE, XLSX_FILE};

fn num(row: &BTreeMap<String, String>, col: &str) -> f64 {
    row.get(col)
        .unwrap_or_else(|| panic!("no column {col}"))
        .parse()
        .unwrap_or(f64::NAN)
}

fn find<'a>(
    rows: &'a [BTreeMap<String, String>],
    method: &str,
    label: &str,
) -> Vec<&'a BTreeMap<String, String>> {
    rows.iter()
        .filter(|r| r["method"] == method && r["frame_label"] == label)
        .collect()
}

#[test]
fn summary_never_pools_windows_or_variants_and_matches_hand_computed_stats() {
    let root = tempfile::tempdir().unwrap();
    standard_set(root.path());
    let out = tempfile::tempdir().unwrap();
    let out_dir = out.path().join("report");
    let s = build_report(root.path(), &out_dir).unwrap();
    assert_eq!((s.n_runs, s.n_failed_runs), (9, 1));
    let rows = csv_records(&out_dir.join("summary.csv"));
    // 33 ms, 66 ms, two variants, and the count-based run: five groups.
    assert_eq!(rows.len(), 5, "{rows:#?}");
    assert_eq!(s.n_groups, 5);

    let w33 = find(&rows, "sparse_event", "w33ms_off0s_pol-sum");
    assert_eq!(w33.len(), 1);
    let w33 = w33[0];
    // R@1 of 0.5, 0.7, 0.9: mean 0.7, sample std 0.2, n 3; the failed repeat is counted apart.
    assert!((num(w33, "R@1_mean") - 0.7).abs() < 1e-12);
    assert!((num(w33, "R@1_std") - 0.2).abs() < 1e-12);
    assert_eq!(w33["R@1_n"], "3");
    assert_eq!(
        (w33["n_runs"].as_str(), w33["n_failed"].as_str()),
        ("3", "1")
    );
    // Pessimistic R@1 = optimistic - 0.05; PR-AUC = R@1 / 2.
    assert!((num(w33, "R@1_pessimistic_mean") - 0.65).abs() < 1e-12);
    assert!((num(w33, "pr_auc_mean") - 0.35).abs() < 1e-12);
    assert!((num(w33, "pr_auc_std") - 0.1).abs() < 1e-12);
    // R@5 = min(R@1 + 0.1, 1): 0.6, 0.8, 1.0 -> mean 0.8.
    assert!((num(w33, "R@5_mean") - 0.8).abs() < 1e-12);

    let w66 = find(&rows, "sparse_event", "w66ms_off0s_pol-sum")[0];
    // 0.2, 0.4: mean 0.3, sample std sqrt(0.02).
    assert!((num(w66, "R@1_mean") - 0.3).abs() < 1e-12);
    assert!((num(w66, "R@1_std") - 0.02f64.sqrt()).abs() < 1e-12);
    assert_eq!(w66["n_failed"], "0");

    let cos = find(&rows, "vprmethods-method=cosplace", "w33ms_off0s_pol-sum")[0];
    let net = find(&rows, "vprmethods-method=netvlad", "w33ms_off0s_pol-sum")[0];
    assert_eq!((num(cos, "R@1_mean"), num(net, "R@1_mean")), (0.8, 0.1));
    assert_eq!(cos["R@1_std"], "", "one run has no sample std");
    assert_eq!(cos["R@1_n"], "1");

    let count = rows
        .iter()
        .find(|r| r["dataset"] == "brisbane_event")
        .unwrap();
    assert_eq!(count["frame_label"], "n10000ev_pol-sum");
    assert_eq!(num(count, "R@1_mean"), 0.6);

    // Every run is listed; the failed one with its error.
    let runs = csv_records(&out_dir.join("runs.csv"));
    assert_eq!(runs.len(), 9);
    let failed: Vec<_> = runs.iter().filter(|r| r["status"] == "failed").collect();
    assert_eq!(failed.len(), 1);
    assert_eq!(failed[0]["error"], "method exited with status 137");

    // PR: 3 points for each of the 8 successful runs, in long form.
    assert_eq!(csv_records(&out_dir.join("pr.csv")).len(), 24);

    // Timings: the 33 ms group's method stage 10, 11, 12 s -> mean 11, std 1.
    let t = csv_records(&out_dir.join("timings.csv"));
    let t33 = find(&t, "sparse_event", "w33ms_off0s_pol-sum")[0];
    assert_eq!(
        (num(t33, "method_s_mean"), num(t33, "method_s_std")),
        (11.0, 1.0)
    );
    assert!((num(t33, "total_s_mean") - 14.75).abs() < 1e-12);

    // Table II: one sparse_event row with both windows side by side.
    let w = csv_records(&out_dir.join("recall_vs_window.csv"));
    let sparse: Vec<_> = w.iter().filter(|r| r["method"] == "sparse_event").collect();
    assert_eq!(sparse.len(), 1, "{w:#?}");
    assert!((num(sparse[0], "R@1_w33ms_mean") - 0.7).abs() < 1e-12);
    assert!((num(sparse[0], "R@1_w66ms_mean") - 0.3).abs() < 1e-12);
    let cos_w = w
        .iter()
        .find(|r| r["method"] == "vprmethods-method=cosplace")
        .unwrap();
    assert_eq!(cos_w["R@1_w66ms_mean"], "");
}

fn zip_entries(path: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut z = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut out = BTreeMap::new();
    for i in 0..z.len() {
        let mut f = z.by_index(i).unwrap();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        out.insert(f.name().unwrap().to_string(), bytes);
    }
    out
}

#[test]
fn rebuilding_gives_identical_tables_workbook_and_plots() {
    let root = tempfile::tempdir().unwrap();
    standard_set(root.path());
    let out = tempfile::tempdir().unwrap();
    let (a, b) = (out.path().join("a"), out.path().join("b"));
    let sa = build_report(root.path(), &a).unwrap();
    // Build b twice: the second build replaces the first in place.
    build_report(root.path(), &b).unwrap();
    let sb = build_report(root.path(), &b).unwrap();
    assert_eq!(sa.files, sb.files);
    for f in &sa.files {
        if f == XLSX_FILE {
            continue;
        }
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs between builds"
        );
    }
    let (za, zb) = (
        zip_entries(&a.join(XLSX_FILE)),
        zip_entries(&b.join(XLSX_FILE)),
    );
    assert_eq!(za, zb, "workbook entries differ between builds");
    // The workbook holds the five sheets and the same numbers as the CSV.
    let wb = String::from_utf8(za["xl/workbook.xml"].clone()).unwrap();
    for name in ["Summary", "Runs", "PR", "Timings", "Recall vs window"] {
        assert!(
            wb.contains(&format!("name=\"{name}\"")),
            "sheet {name} missing: {wb}"
        );
    }
    let sheet1 = String::from_utf8(za["xl/worksheets/sheet1.xml"].clone()).unwrap();
    assert_eq!(
        sheet1.matches("<row ").count(),
        6,
        "header + 5 summary rows"
    );
    let strings = String::from_utf8(za["xl/sharedStrings.xml"].clone()).unwrap();
    assert!(strings.contains("vprmethods-method=netvlad"));
    assert!(
        sheet1.contains("<v>0.3</v>") || sheet1.contains("<v>0.30000000000000004</v>"),
        "w66 mean missing"
    );
    // No leftover staging folders beside the outputs.
    let names: Vec<_> = std::fs::read_dir(out.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn plots_exist_and_decode() {
    let root = tempfile::tempdir().unwrap();
    standard_set(root.path());
    let out = tempfile::tempdir().unwrap().keep();
    let s = build_report(root.path(), &out.join("r")).unwrap();
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let pngs: Vec<&String> = s.files.iter().filter(|f| f.ends_with(".png")).collect();
    let kinds = [
        "plots/summary.png",
        "plots/pr_",
        "plots/window_",
        "plots/matches_",
    ];
    for k in kinds {
        assert!(
            pngs.iter().any(|f| f.starts_with(k)),
            "no {k} plot in {pngs:?}"
        );
    }
    // Summary + 2 PR (two dataset pairs) + 2 window plots (the count run has no window,
    // but its pair still gets none: only qcr_event has windows) ... counted exactly:
    assert_eq!(
        pngs.iter().filter(|f| f.starts_with("plots/pr_")).count(),
        2
    );
    assert_eq!(
        pngs.iter()
            .filter(|f| f.starts_with("plots/window_"))
            .count(),
        1
    );
    assert_eq!(
        pngs.iter()
            .filter(|f| f.starts_with("plots/matches_"))
            .count(),
        5
    );
    for f in &pngs {
        let decoder = png::Decoder::new(std::fs::File::open(out.join("r").join(f)).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert!(
            info.width >= 300 && info.height >= 300,
            "{f}: {}x{}",
            info.width,
            info.height
        );
        // Not a blank canvas: more than one colour.
        let first = &buf[..3];
        assert!(buf.chunks(3).any(|p| p != first), "{f} is blank");
        let svg = std::fs::read_to_string(out.join("r").join(f.replace(".png", ".svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{f}: bad SVG"
        );
    }
    let page = std::fs::read_to_string(&s.index_html).unwrap();
    for f in &pngs {
        assert!(
            page.contains(&format!("src=\"{f}\"")),
            "page does not show {f}"
        );
    }
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn refuses_foreign_output_folders_and_reports_bad_runs() {
    let root = tempfile::tempdir().unwrap();
    standard_set(root.path());
    let bad = root.path().join("qcr_event/x_y/m/f/broken");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("record.json"), b"{ not json").unwrap();
    let out = tempfile::tempdir().unwrap();
    std::fs::write(out.path().join("thesis.tex"), b"precious").unwrap();
    let err = build_report(root.path(), out.path()).unwrap_err();
    assert!(matches!(err, ReportError::ForeignOutputDir { .. }), "{err}");
    assert!(err.to_string().contains(MARKER_FILE));
    assert_eq!(
        std::fs::read(out.path().join("thesis.tex")).unwrap(),
        b"precious"
    );

    let err = build_report(root.path(), root.path()).unwrap_err();
    assert!(
        matches!(err, ReportError::OutputContainsResults { .. }),
        "{err}"
    );

    let dest = out.path().join("report");
    let s = build_report(root.path(), &dest).unwrap();
    assert_eq!(s.unreadable.len(), 1);
    assert!(
        s.unreadable[0].contains("broken") && s.unreadable[0].contains("not valid JSON"),
        "{:?}",
        s.unreadable
    );
    let page = std::fs::read_to_string(&s.index_html).unwrap();
    assert!(page.contains("not valid JSON"));
    // A missing matrix file is a warning on the page, not a failure.
    let run = root
        .path()
        .join("qcr_event/normal1_fast1/vprmethods-method=cosplace");
    let run = std::fs::read_dir(&run)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let run = std::fs::read_dir(&run)
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    std::fs::remove_file(run.join("matrix_raw.npy")).unwrap();
    let s = build_report(root.path(), &dest).unwrap();
    assert_eq!(s.warnings.len(), 1, "{:?}", s.warnings);
    assert!(s.warnings[0].contains("matrix_raw.npy"), "{:?}", s.warnings);

    let missing = build_report(&root.path().join("nope"), &dest)
        .unwrap_err()
        .to_string();
    assert!(missing.contains("cannot list results folder"), "{missing}");
}

#[test]
fn trajectory_metrics_get_their_own_group_and_an_empty_root_gives_an_empty_report() {
    let root = tempfile::tempdir().unwrap();
    let out = tempfile::tempdir().unwrap();
    let s = build_report(root.path(), &out.path().join("empty")).unwrap();
    assert_eq!((s.n_runs, s.n_groups), (0, 0));
    assert_eq!(csv_records(&out.path().join("empty/summary.csv")).len(), 0);
    assert!(
        s.files.iter().all(|f| !f.starts_with("plots/")),
        "{:?}",
        s.files
    );

    // Two SLAM repeats: ATE 0.1 and 0.3 m -> mean 0.2, std sqrt(0.02).
    for (rep, ate) in [(0u32, 0.1), (1, 0.3)] {
        let serde_json::Value::Object(p) = serde_json::json!({"window_ms": 50}) else {
            unreachable!()
        };
        let id = eventlab_results::RunIdentity {
            run_key: format!("slam{rep}"),
            baseline: "uslam".into(),
            variant: None,
            dataset: "ecd".into(),
            reference: "boxes_6dof".into(),
            query: "boxes_6dof".into(),
            frames: eventlab_results::FrameParams::new(p),
            repeat: rep,
        };
        let dir = eventlab_results::RunDir::create(root.path(), &id).unwrap();
        let metrics = eventlab_results::Metrics {
            vpr: vec![],
            slam: Some(eventlab_results::SlamMetrics {
                ate_rmse_m: ate,
                alignment: eventlab_results::Alignment::Se3,
                n_matched_poses: 100,
                scale: None,
                ate_mean_m: None,
                ate_median_m: None,
                ate_max_m: None,
            }),
        };
        let mut rec = eventlab_results::RunRecord::read(
            &common::write(root.path(), &common::FakeRun::new("x", None, 1, rep, 0.5))
                .join("record.json"),
        )
        .unwrap();
        rec.identity = id;
        rec.metrics = metrics;
        dir.commit(rec).unwrap();
    }
    let s = build_report(root.path(), &out.path().join("slam")).unwrap();
    let rows = csv_records(&out.path().join("slam/summary.csv"));
    let slam: Vec<_> = rows.iter().filter(|r| r["baseline"] == "uslam").collect();
    assert_eq!(slam.len(), 1);
    assert_eq!(slam[0]["matrix"], "trajectory");
    assert!((num(slam[0], "ate_rmse_m_mean") - 0.2).abs() < 1e-12);
    assert!((num(slam[0], "ate_rmse_m_std") - 0.02f64.sqrt()).abs() < 1e-12);
    assert_eq!(slam[0]["R@1_n"], "0");
    // The helper VPR runs (same configuration, repeats 0 and 1) form one group; SLAM the other.
    assert_eq!(s.n_groups, 2);
}

#[test]
fn overlay_figure_shows_the_raster_marks() {
    use eventlab_core::{MatrixKind, ScoreMatrix};
    // 300 x 300 distance matrix, best match on the diagonal, ground truth |r - q| <= 2.
    let side = 300usize;
    let data: Vec<f32> = (0..side * side)
        .map(|i| (i / side).abs_diff(i % side) as f32)
        .collect();
    let truth: Vec<bool> = (0..side * side)
        .map(|i| (i / side).abs_diff(i % side) <= 2)
        .collect();
    let m = ScoreMatrix::new(side, side, data, MatrixKind::Distance);
    let (fig, raster) = eventlab_report::plots::overlay_figure("diagonal", &m, &truth).unwrap();
    assert_eq!((raster.true_positives, raster.false_positives), (300, 0));
    assert_eq!(raster.false_negatives, 5 * 300 - 6 - 300);
    let mut reader = png::Decoder::new(std::io::Cursor::new(fig.png))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    reader.next_frame(&mut buf).unwrap();
    let count = |c: [u8; 3]| buf.chunks(3).filter(|p| *p == c).count();
    // The figure scales the 300 px raster up to the plot area: at least one pixel per mark.
    assert!(
        count([0, 190, 0]) >= 300,
        "TP pixels missing from the figure"
    );
    assert!(
        count([0, 90, 255]) >= 300 * 4 - 6,
        "FN pixels missing from the figure"
    );
    assert_eq!(count([230, 0, 0]), 0, "no FP exists, none may be drawn");
    assert!(
        fig.svg.contains("data:image/png;base64,"),
        "the SVG embeds the raster as one image"
    );
}
