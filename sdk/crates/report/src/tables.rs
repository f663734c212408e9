//! The report's tables, built from the grouped runs.
//!
//! - `Summary`: one row per group (repeats of one configuration and matrix) with mean,
//!   sample standard deviation and count of every metric.
//! - `Runs`: one row per run and matrix, with provenance.
//! - `PR`: every precision-recall point of every run, in long (tidy) form, so no curve can
//!   overwrite another (the original's PR blocks did when the sheet key lacked the window).
//! - `Timings`: seconds per pipeline stage per configuration (the paper's setup-time table).
//! - `Recall vs window`: Recall@1 per method across time windows (the paper's Table II).

use std::collections::BTreeMap;

use crate::model::{ConfigKey, Entry, Group, Model};
use crate::stats::MeanStd;
use crate::table::{Cell, Table};

fn s(v: &[&str]) -> Vec<String> {
    v.iter().map(|x| x.to_string()).collect()
}

fn push_stats(row: &mut Vec<Cell>, m: MeanStd) {
    row.push(Cell::Num(m.mean));
    row.push(Cell::Num(m.std));
    row.push(Cell::Int(m.n as u64));
}

fn stat_header(header: &mut Vec<String>, name: &str) {
    for suffix in ["mean", "std", "n"] {
        header.push(format!("{name}_{suffix}"));
    }
}

/// Recall@K (optimistic or pessimistic) of an entry; NaN when absent.
fn recall(e: &Entry, k: u32, pessimistic: bool) -> f64 {
    e.vpr.and_then(|v| v.recall(k)).map_or(f64::NAN, |r| {
        if pessimistic {
            r.pessimistic
        } else {
            r.optimistic
        }
    })
}

fn pr_auc(e: &Entry) -> f64 {
    e.vpr.map_or(f64::NAN, |v| v.pr_auc)
}

fn ate(e: &Entry) -> f64 {
    e.slam.map_or(f64::NAN, |s| s.ate_rmse_m)
}

/// The distinct values of `f` over the entries, joined with `/` (usually exactly one).
fn distinct(entries: &[Entry], f: impl Fn(&Entry) -> Option<usize>) -> Cell {
    let mut v: Vec<usize> = entries.iter().filter_map(f).collect();
    v.sort_unstable();
    v.dedup();
    match v.as_slice() {
        [] => Cell::Empty,
        [one] => Cell::Int(*one as u64),
        many => Cell::Text(
            many.iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join("/"),
        ),
    }
}

fn config_cells(c: &ConfigKey) -> Vec<Cell> {
    vec![
        c.dataset.as_str().into(),
        c.reference.as_str().into(),
        c.query.as_str().into(),
        c.baseline.as_str().into(),
        c.variant.as_str().into(),
        c.method().into(),
        c.frame_label.as_str().into(),
        c.frame_json.as_str().into(),
    ]
}

const CONFIG_HEADER: [&str; 8] = [
    "dataset",
    "reference",
    "query",
    "baseline",
    "variant",
    "method",
    "frame_label",
    "frame_params",
];

/// The per-group summary.
pub fn summary(model: &Model) -> Table {
    let mut header = s(&CONFIG_HEADER);
    header.extend(s(&["matrix", "n_runs", "n_failed", "n_ref", "n_query"]));
    for k in &model.ks {
        stat_header(&mut header, &format!("R@{k}"));
    }
    for k in &model.ks {
        stat_header(&mut header, &format!("R@{k}_pessimistic"));
    }
    stat_header(&mut header, "pr_auc");
    stat_header(&mut header, "recall_at_100_precision");
    if model.has_slam {
        stat_header(&mut header, "ate_rmse_m");
    }
    let mut t = Table::new("Summary", header);
    for g in &model.groups {
        t.rows.push(summary_row(model, g));
    }
    t
}

fn summary_row(model: &Model, g: &Group) -> Vec<Cell> {
    let mut row = config_cells(&g.key.config);
    row.push(g.key.matrix.as_str().into());
    row.push(g.entries.len().into());
    row.push(g.n_failed.into());
    row.push(distinct(&g.entries, |e| e.vpr.map(|v| v.n_ref)));
    row.push(distinct(&g.entries, |e| e.vpr.map(|v| v.n_query)));
    for pessimistic in [false, true] {
        for &k in &model.ks {
            let vals: Vec<f64> = g
                .entries
                .iter()
                .map(|e| recall(e, k, pessimistic))
                .collect();
            push_stats(&mut row, MeanStd::of(&vals));
        }
    }
    push_stats(
        &mut row,
        MeanStd::of(&g.entries.iter().map(pr_auc).collect::<Vec<_>>()),
    );
    let r100: Vec<f64> = g
        .entries
        .iter()
        .map(|e| {
            e.vpr
                .and_then(|v| v.recall_at_100_precision)
                .unwrap_or(f64::NAN)
        })
        .collect();
    push_stats(&mut row, MeanStd::of(&r100));
    if model.has_slam {
        push_stats(
            &mut row,
            MeanStd::of(&g.entries.iter().map(ate).collect::<Vec<_>>()),
        );
    }
    row
}

/// Every run (one row per run and matrix; one row for a run without metrics).
pub fn runs(model: &Model) -> Table {
    let mut header = s(&["run_dir", "run_key", "repeat", "status", "error"]);
    header.extend(s(&CONFIG_HEADER));
    header.extend(s(&["matrix", "n_ref", "n_query", "n_query_with_match"]));
    for k in &model.ks {
        header.push(format!("R@{k}"));
    }
    for k in &model.ks {
        header.push(format!("R@{k}_pessimistic"));
    }
    header.extend(s(&[
        "pr_auc",
        "recall_at_100_precision",
        "precision_at_100_recall",
        "n_nan_scores",
        "unavailable_reason",
    ]));
    if model.has_slam {
        header.extend(s(&["ate_rmse_m", "alignment", "n_matched_poses"]));
    }
    for stage in [
        "data",
        "frames",
        "ground_truth",
        "method",
        "metrics",
        "total",
    ] {
        header.push(format!("time_{stage}_s"));
    }
    header.extend(s(&[
        "eventlab_version",
        "plugins",
        "config_hash",
        "seeds",
        "upstream_commits",
        "host_name",
        "started_utc",
        "finished_utc",
        "log_path",
    ]));
    let mut t = Table::new("Runs", header);
    for run in model.runs {
        let r = &run.record;
        let mut entries: Vec<Entry> = r
            .metrics
            .vpr
            .iter()
            .map(|v| Entry {
                run,
                vpr: Some(v),
                slam: None,
            })
            .collect();
        if let Some(sl) = &r.metrics.slam {
            entries.push(Entry {
                run,
                vpr: None,
                slam: Some(sl),
            });
        }
        if entries.is_empty() {
            entries.push(Entry {
                run,
                vpr: None,
                slam: None,
            });
        }
        for e in entries {
            let p = &r.provenance;
            let (status, error) = match &p.status {
                eventlab_results::RunStatus::Ok => ("ok", String::new()),
                eventlab_results::RunStatus::Failed { error } => ("failed", error.clone()),
            };
            let mut row: Vec<Cell> = vec![
                run.rel_dir.as_str().into(),
                r.identity.run_key.as_str().into(),
                Cell::Int(r.identity.repeat.into()),
                status.into(),
                error.into(),
            ];
            row.extend(config_cells(&ConfigKey::of(r)));
            let matrix = match (e.vpr, e.slam) {
                (Some(v), _) => v.matrix.clone(),
                (None, Some(_)) => "trajectory".into(),
                _ => String::new(),
            };
            row.push(matrix.into());
            row.push(e.vpr.map_or(Cell::Empty, |v| v.n_ref.into()));
            row.push(e.vpr.map_or(Cell::Empty, |v| v.n_query.into()));
            row.push(
                e.vpr
                    .and_then(|v| v.n_query_with_match)
                    .map_or(Cell::Empty, Cell::from),
            );
            for pessimistic in [false, true] {
                for &k in &model.ks {
                    row.push(Cell::Num(recall(&e, k, pessimistic)));
                }
            }
            row.push(Cell::Num(pr_auc(&e)));
            row.push(e.vpr.and_then(|v| v.recall_at_100_precision).into());
            row.push(e.vpr.and_then(|v| v.precision_at_100_recall).into());
            row.push(
                e.vpr
                    .and_then(|v| v.n_nan_scores)
                    .map_or(Cell::Empty, Cell::Int),
            );
            row.push(
                e.vpr
                    .and_then(|v| v.unavailable_reason.clone())
                    .unwrap_or_default()
                    .into(),
            );
            if model.has_slam {
                row.push(Cell::Num(ate(&e)));
                row.push(e.slam.map_or(Cell::Empty, |s| {
                    format!("{:?}", s.alignment).to_lowercase().into()
                }));
                row.push(e.slam.map_or(Cell::Empty, |s| s.n_matched_poses.into()));
            }
            for (_, v) in r.timings.stages() {
                row.push(v.into());
            }
            row.push(r.timings.total_s().into());
            let plugins: Vec<String> = p
                .plugins
                .iter()
                .map(|pl| format!("{}@{} (api {})", pl.name, pl.version, pl.api_version))
                .collect();
            row.push(p.eventlab_version.as_str().into());
            row.push(plugins.join("; ").into());
            row.push(p.config_hash.as_str().into());
            row.push(serde_json::to_string(&p.seeds).unwrap_or_default().into());
            row.push(
                serde_json::to_string(&p.upstream_commits)
                    .unwrap_or_default()
                    .into(),
            );
            row.push(p.host_name.as_str().into());
            row.push(p.started_utc.as_str().into());
            row.push(p.finished_utc.as_str().into());
            row.push(p.log_path.clone().unwrap_or_default().into());
            t.rows.push(row);
        }
    }
    t
}

/// Every PR point of every successful run.
pub fn pr_points(model: &Model) -> Table {
    let mut header = s(&CONFIG_HEADER);
    header.extend(s(&[
        "matrix",
        "run_key",
        "repeat",
        "point",
        "threshold",
        "precision",
        "recall",
    ]));
    let mut t = Table::new("PR", header);
    for g in &model.groups {
        for e in &g.entries {
            let Some(v) = e.vpr else { continue };
            for (i, p) in v.pr_curve.iter().enumerate() {
                let mut row = config_cells(&g.key.config);
                row.push(v.matrix.as_str().into());
                row.push(e.run.record.identity.run_key.as_str().into());
                row.push(Cell::Int(e.run.record.identity.repeat.into()));
                row.push(i.into());
                row.push(p.threshold.into());
                row.push(Cell::Num(p.precision));
                row.push(Cell::Num(p.recall));
                t.rows.push(row);
            }
        }
    }
    t
}

/// Seconds per stage per configuration (successful runs only; failed runs stop early).
pub fn timings(model: &Model) -> Table {
    let mut header = s(&CONFIG_HEADER);
    header.push("n_runs".into());
    for stage in [
        "data",
        "frames",
        "ground_truth",
        "method",
        "metrics",
        "total",
    ] {
        stat_header(&mut header, &format!("{stage}_s"));
    }
    let mut t = Table::new("Timings", header);
    let mut configs: BTreeMap<&ConfigKey, Vec<&eventlab_results::RunRecord>> = BTreeMap::new();
    for g in &model.groups {
        let runs = configs.entry(&g.key.config).or_default();
        for e in &g.entries {
            if !runs.iter().any(|r| std::ptr::eq(*r, &e.run.record)) {
                runs.push(&e.run.record);
            }
        }
    }
    for (config, runs) in configs {
        if runs.is_empty() {
            continue;
        }
        let mut row = config_cells(config);
        row.push(runs.len().into());
        for i in 0..5 {
            let vals: Vec<f64> = runs
                .iter()
                .map(|r| r.timings.stages()[i].1.unwrap_or(f64::NAN))
                .collect();
            push_stats(&mut row, MeanStd::of(&vals));
        }
        let totals: Vec<f64> = runs
            .iter()
            .map(|r| r.timings.total_s().unwrap_or(f64::NAN))
            .collect();
        push_stats(&mut row, MeanStd::of(&totals));
        t.rows.push(row);
    }
    t
}

/// Key of a row of the recall-versus-window table: a group without its window.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct WindowRowKey {
    /// Dataset.
    pub dataset: String,
    /// Reference traverse.
    pub reference: String,
    /// Query traverse.
    pub query: String,
    /// `baseline[-variant]`.
    pub method: String,
    /// Frame parameters other than the window, as canonical JSON.
    pub other_frames_json: String,
    /// Their label.
    pub other_frames_label: String,
    /// Matrix name.
    pub matrix: String,
}

/// Recall@1 statistics per (row, window), from groups with time-window frames.
pub fn recall_by_window(model: &Model) -> BTreeMap<WindowRowKey, BTreeMap<u64, (f64, MeanStd)>> {
    let mut out: BTreeMap<WindowRowKey, BTreeMap<u64, (f64, MeanStd)>> = BTreeMap::new();
    for g in &model.groups {
        let Some(first) = g.entries.first() else {
            continue;
        };
        let frames = &first.run.record.identity.frames;
        let Some(w) = frames.window_ms() else {
            continue;
        };
        if g.entries.iter().all(|e| e.vpr.is_none()) {
            continue;
        }
        let key = WindowRowKey {
            dataset: g.key.config.dataset.clone(),
            reference: g.key.config.reference.clone(),
            query: g.key.config.query.clone(),
            method: g.key.config.method(),
            other_frames_json: frames.canonical_json_without_window(),
            other_frames_label: frames.label_without_window(),
            matrix: g.key.matrix.clone(),
        };
        let vals: Vec<f64> = g.entries.iter().map(|e| recall(e, 1, false)).collect();
        out.entry(key)
            .or_default()
            .insert(w.to_bits(), (w, MeanStd::of(&vals)));
    }
    out
}

/// Recall@1 across time windows (the paper's Table II), one column triple per window.
pub fn recall_vs_window(model: &Model) -> Table {
    let data = recall_by_window(model);
    let mut windows: Vec<(u64, f64)> = data
        .values()
        .flat_map(|m| m.iter().map(|(b, (w, _))| (*b, *w)))
        .collect();
    windows.sort_by_key(|(bits, _)| *bits);
    windows.dedup();
    let mut header = s(&[
        "dataset",
        "reference",
        "query",
        "method",
        "other_frame_params",
        "matrix",
    ]);
    for (_, w) in &windows {
        stat_header(&mut header, &format!("R@1_w{w}ms"));
    }
    let mut t = Table::new("Recall vs window", header);
    for (key, by_w) in &data {
        let mut row: Vec<Cell> = vec![
            key.dataset.as_str().into(),
            key.reference.as_str().into(),
            key.query.as_str().into(),
            key.method.as_str().into(),
            key.other_frames_label.as_str().into(),
            key.matrix.as_str().into(),
        ];
        for (bits, _) in &windows {
            match by_w.get(bits) {
                Some((_, m)) => push_stats(&mut row, *m),
                None => row.extend([Cell::Empty, Cell::Empty, Cell::Empty]),
            }
        }
        t.rows.push(row);
    }
    t
}
