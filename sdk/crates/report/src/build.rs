//! Assembling the report folder: tables, workbook, plots, page; then publishing it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use eventlab_core::ScoreMatrix;
use eventlab_results::{list_runs, publish};

use crate::error::ReportError;
use crate::html::{self, PagePlot, Section};
use crate::model::{relative, Entry, Group, LoadedRun, Model};
use crate::plots::{self, Figure, PrCurve, SummaryBar, WindowSeries};
use crate::stats::MeanStd;
use crate::tables;

/// The file that marks a folder as written by `eventlab report` (so it may be replaced).
pub const MARKER_FILE: &str = ".eventlab-report";

/// The workbook's file name.
pub const XLSX_FILE: &str = "eventlab_results.xlsx";

/// What [`build_report`] wrote and what it could not use.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSummary {
    /// The report folder.
    pub out_dir: PathBuf,
    /// Its `index.html`.
    pub index_html: PathBuf,
    /// Runs read (successful and failed).
    pub n_runs: usize,
    /// Of those, runs that failed.
    pub n_failed_runs: usize,
    /// Summary rows (configuration and matrix groups).
    pub n_groups: usize,
    /// Run folders whose record could not be read, with the reason.
    pub unreadable: Vec<String>,
    /// Hidden partial folders (writers running or killed) that were skipped.
    pub partial_dirs: usize,
    /// Plots that could not be drawn (for example a run whose matrix file is missing).
    pub warnings: Vec<String>,
    /// Every file written, relative to `out_dir`, sorted.
    pub files: Vec<String>,
}

/// Builds the report of every run under `results_root` into `out_dir`.
///
/// `out_dir` must be new, empty, or a folder this function wrote before (it carries
/// [`MARKER_FILE`]); it is replaced as a whole.
///
/// # Errors
/// When `results_root` cannot be read, `out_dir` belongs to someone else or contains the
/// results, or a file cannot be written. Unreadable single runs and undrawable plots are
/// reported in the summary instead.
pub fn build_report(results_root: &Path, out_dir: &Path) -> Result<ReportSummary, ReportError> {
    let listing = list_runs(results_root)?;
    let abs =
        |p: &Path| std::path::absolute(p).map_err(|e| ReportError::io("cannot resolve", p, e));
    let (root_abs, out_abs) = (abs(results_root)?, abs(out_dir)?);
    if root_abs.starts_with(&out_abs) {
        return Err(ReportError::OutputContainsResults {
            out: out_dir.into(),
            results: results_root.into(),
        });
    }
    check_out_dir(out_dir)?;

    let runs: Vec<LoadedRun> = listing
        .runs
        .into_iter()
        .map(|(dir, record)| LoadedRun {
            rel_dir: relative(results_root, &dir),
            dir,
            record,
        })
        .collect();
    let unreadable: Vec<String> = listing
        .unreadable
        .iter()
        .map(|(p, e)| format!("{}: {e}", relative(results_root, p)))
        .collect();
    let model = Model::new(&runs);
    let summary_t = tables::summary(&model);
    let runs_t = tables::runs(&model);
    let pr_t = tables::pr_points(&model);
    let timings_t = tables::timings(&model);
    let window_t = tables::recall_vs_window(&model);

    let mut out = Staging::new(out_dir)?;
    for t in [&summary_t, &runs_t, &pr_t, &timings_t, &window_t] {
        out.write(&t.csv_name(), t.to_csv().as_bytes())?;
    }
    let xlsx_path = out_dir.join(XLSX_FILE);
    let book = crate::xlsx::workbook_bytes(
        &[&summary_t, &runs_t, &pr_t, &timings_t, &window_t],
        &xlsx_path,
    )?;
    out.write(XLSX_FILE, &book)?;

    let mut warnings = Vec::new();
    let summary_plots = summary_plot(&model, &mut out)?;
    let pr_plots = pr_plots(&model, &mut out)?;
    let window_plots = window_plots(&model, &mut out)?;
    let overlay_plots = overlay_plots(&model, &mut out, &mut warnings)?;

    let n_failed_runs = runs
        .iter()
        .filter(|r| !r.record.provenance.status.is_ok())
        .count();
    let intro = vec![
        format!(
            "{} runs ({} failed) in {} groups. A group is one configuration (dataset, traverses, baseline, variant, every frame parameter) and one scored matrix; only its repeats are averaged. Standard deviations are sample deviations (n-1).",
            runs.len(),
            n_failed_runs,
            model.groups.len()
        ),
        format!("Tables as CSV and in {XLSX_FILE}."),
    ];
    let mut problems = unreadable.clone();
    problems.extend(warnings.iter().cloned());
    if !listing.partial_dirs.is_empty() {
        problems.push(format!(
            "{} partial run folders (writers still running or killed) were skipped",
            listing.partial_dirs.len()
        ));
    }
    let sections = vec![
        Section {
            title: "Summary".into(),
            text: "Recall@K (optimistic and pessimistic tie policy) and PR-AUC per group.".into(),
            tables: vec![summary_t.clone()],
            plots: summary_plots,
        },
        Section {
            title: "Recall versus time window".into(),
            text: "Recall@1 of each method across time windows, other frame parameters equal.".into(),
            tables: vec![window_t.clone()],
            plots: window_plots,
        },
        Section {
            title: "Precision-recall curves".into(),
            text: "One curve per group, from its first repeat. All points are in pr.csv.".into(),
            tables: Vec::new(),
            plots: pr_plots,
        },
        Section {
            title: "Matches".into(),
            text: "Best match per query: true positives green, false positives red, missed ground truth blue, over the matrix in grey (1–99 percentile stretch, better = brighter).".into(),
            tables: Vec::new(),
            plots: overlay_plots,
        },
        Section {
            title: "Time per stage".into(),
            text: "Seconds per pipeline stage, mean over successful repeats.".into(),
            tables: vec![timings_t.clone()],
            plots: Vec::new(),
        },
        Section { title: "Runs".into(), text: String::new(), tables: vec![runs_t.clone()], plots: Vec::new() },
    ];
    let page = html::page("eventlab results", &intro, &problems, &sections);
    out.write("index.html", page.as_bytes())?;
    out.write(
        MARKER_FILE,
        b"written by eventlab report; this folder is replaced on every report build\n",
    )?;
    let mut files = out.files.clone();
    files.sort();
    out.publish()?;
    Ok(ReportSummary {
        out_dir: out_dir.to_path_buf(),
        index_html: out_dir.join("index.html"),
        n_runs: runs.len(),
        n_failed_runs,
        n_groups: model.groups.len(),
        unreadable,
        partial_dirs: listing.partial_dirs.len(),
        warnings,
        files,
    })
}

fn check_out_dir(out_dir: &Path) -> Result<(), ReportError> {
    if !out_dir.exists() {
        return Ok(());
    }
    let foreign = || ReportError::ForeignOutputDir {
        path: out_dir.into(),
        marker: MARKER_FILE,
    };
    if !out_dir.is_dir() {
        return Err(foreign());
    }
    let mut entries =
        std::fs::read_dir(out_dir).map_err(|e| ReportError::io("cannot list", out_dir, e))?;
    if entries.next().is_none() || out_dir.join(MARKER_FILE).is_file() {
        Ok(())
    } else {
        Err(foreign())
    }
}

/// The report folder being written, beside its final place.
struct Staging {
    dir: PathBuf,
    dest: PathBuf,
    files: Vec<String>,
    done: bool,
}

impl Staging {
    fn new(dest: &Path) -> Result<Self, ReportError> {
        let parent = match dest.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent)
            .map_err(|e| ReportError::io("cannot create", &parent, e))?;
        publish::recover_aside(dest)?;
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "report".into());
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default()
            .as_nanos();
        let dir = parent.join(format!(".{name}.partial-{nanos:x}-{}", std::process::id()));
        std::fs::create_dir(&dir).map_err(|e| ReportError::io("cannot create", &dir, e))?;
        Ok(Self {
            dir,
            dest: dest.to_path_buf(),
            files: Vec::new(),
            done: false,
        })
    }

    fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), ReportError> {
        use std::io::Write;
        let path = self.dir.join(name);
        if let Some(p) = path.parent() {
            std::fs::create_dir_all(p).map_err(|e| ReportError::io("cannot create", p, e))?;
        }
        let mut f =
            std::fs::File::create(&path).map_err(|e| ReportError::io("cannot create", &path, e))?;
        f.write_all(bytes)
            .map_err(|e| ReportError::io("cannot write", &path, e))?;
        f.sync_all()
            .map_err(|e| ReportError::io("cannot sync", &path, e))?;
        self.files.push(name.to_string());
        Ok(())
    }

    fn write_figure(&mut self, stem: &str, fig: &Figure) -> Result<(String, String), ReportError> {
        let png = format!("plots/{stem}.png");
        let svg = format!("plots/{stem}.svg");
        self.write(&png, &fig.png)?;
        self.write(&svg, fig.svg.as_bytes())?;
        Ok((png, svg))
    }

    fn publish(mut self) -> Result<(), ReportError> {
        let plots = self.dir.join("plots");
        if plots.is_dir() {
            publish::sync_dir(&plots)?;
        }
        publish::sync_dir(&self.dir)?;
        publish::publish_dir(&self.dir, &self.dest)?;
        self.done = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// A file-name-safe slug of `s` (at most 80 characters).
fn slug(s: &str) -> String {
    let mut out: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_' | '=') {
                c
            } else {
                '-'
            }
        })
        .collect();
    out.truncate(80);
    out
}

fn plot_error(stem: &str, reason: String) -> ReportError {
    ReportError::Plot {
        path: PathBuf::from(format!("plots/{stem}.png")),
        reason,
    }
}

/// The legend label of a group: method, frames and (when several matrices exist) matrix.
fn series_label(g: &Group, show_matrix: bool) -> String {
    let c = &g.key.config;
    let mut s = format!("{} [{}]", c.method(), c.frame_label);
    if show_matrix {
        s.push_str(&format!(" {}", g.key.matrix));
    }
    s
}

fn several_matrices(model: &Model) -> bool {
    let mut names: Vec<&str> = model
        .groups
        .iter()
        .filter(|g| !g.entries.is_empty())
        .map(|g| g.key.matrix.as_str())
        .collect();
    names.sort_unstable();
    names.dedup();
    names.len() > 1
}

/// The representative entry of a group: its lowest repeat, then lowest path.
fn representative<'a>(g: &Group<'a>) -> Option<Entry<'a>> {
    g.entries.iter().copied().min_by(|a, b| {
        (a.run.record.identity.repeat, &a.run.rel_dir)
            .cmp(&(b.run.record.identity.repeat, &b.run.rel_dir))
    })
}

fn summary_plot(model: &Model, out: &mut Staging) -> Result<Vec<PagePlot>, ReportError> {
    let show_matrix = several_matrices(model);
    let mut bars = Vec::new();
    for g in &model.groups {
        if g.entries.iter().all(|e| e.vpr.is_none()) {
            continue;
        }
        let r1: Vec<f64> = g
            .entries
            .iter()
            .map(|e| {
                e.vpr
                    .and_then(|v| v.recall(1))
                    .map_or(f64::NAN, |r| r.optimistic)
            })
            .collect();
        let auc: Vec<f64> = g
            .entries
            .iter()
            .map(|e| e.vpr.map_or(f64::NAN, |v| v.pr_auc))
            .collect();
        let (r1, auc) = (MeanStd::of(&r1), MeanStd::of(&auc));
        let c = &g.key.config;
        bars.push(SummaryBar {
            category: format!("{} {}", c.dataset, c.pair()),
            series: series_label(g, show_matrix),
            recall_at_1: (r1.mean, r1.std),
            pr_auc: (auc.mean, auc.std),
        });
    }
    if bars.is_empty() {
        return Ok(Vec::new());
    }
    let fig = plots::summary_figure(&bars).map_err(|e| plot_error("summary", e))?;
    let (png, svg) = out.write_figure("summary", &fig)?;
    Ok(vec![PagePlot {
        caption: "Recall@1 and PR-AUC across methods and datasets".into(),
        png,
        svg,
    }])
}

fn pr_plots(model: &Model, out: &mut Staging) -> Result<Vec<PagePlot>, ReportError> {
    let mut by_pair: BTreeMap<(String, String, String, String), Vec<PrCurve>> = BTreeMap::new();
    for g in &model.groups {
        let Some(rep) = representative(g) else {
            continue;
        };
        let Some(v) = rep.vpr else { continue };
        let c = &g.key.config;
        let key = (
            c.dataset.clone(),
            c.reference.clone(),
            c.query.clone(),
            g.key.matrix.clone(),
        );
        by_pair.entry(key).or_default().push(PrCurve {
            label: series_label(g, false),
            points: v.pr_curve.clone(),
        });
    }
    let mut plots_out = Vec::new();
    for (i, ((dataset, reference, query, matrix), curves)) in by_pair.iter().enumerate() {
        let title = format!("PR: {dataset} {reference}→{query} ({matrix})");
        let stem = format!(
            "pr_{i:03}_{}",
            slug(&format!("{dataset}_{reference}_{query}_{matrix}"))
        );
        let fig = plots::pr_figure(&title, curves).map_err(|e| plot_error(&stem, e))?;
        let (png, svg) = out.write_figure(&stem, &fig)?;
        plots_out.push(PagePlot {
            caption: title,
            png,
            svg,
        });
    }
    Ok(plots_out)
}

fn window_plots(model: &Model, out: &mut Staging) -> Result<Vec<PagePlot>, ReportError> {
    let data = tables::recall_by_window(model);
    let mut by_pair: BTreeMap<(String, String, String, String), Vec<WindowSeries>> =
        BTreeMap::new();
    for (key, by_w) in &data {
        let label = if key.other_frames_label.is_empty() {
            key.method.clone()
        } else {
            format!("{} [{}]", key.method, key.other_frames_label)
        };
        let mut points: Vec<(f64, f64, f64)> =
            by_w.values().map(|(w, m)| (*w, m.mean, m.std)).collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let pair = (
            key.dataset.clone(),
            key.reference.clone(),
            key.query.clone(),
            key.matrix.clone(),
        );
        by_pair
            .entry(pair)
            .or_default()
            .push(WindowSeries { label, points });
    }
    let mut plots_out = Vec::new();
    for (i, ((dataset, reference, query, matrix), series)) in by_pair.iter().enumerate() {
        let title = format!("Recall@1 vs window: {dataset} {reference}→{query} ({matrix})");
        let stem = format!(
            "window_{i:03}_{}",
            slug(&format!("{dataset}_{reference}_{query}_{matrix}"))
        );
        let fig =
            plots::recall_vs_window_figure(&title, series).map_err(|e| plot_error(&stem, e))?;
        let (png, svg) = out.write_figure(&stem, &fig)?;
        plots_out.push(PagePlot {
            caption: title,
            png,
            svg,
        });
    }
    Ok(plots_out)
}

fn overlay_plots(
    model: &Model,
    out: &mut Staging,
    warnings: &mut Vec<String>,
) -> Result<Vec<PagePlot>, ReportError> {
    let mut plots_out = Vec::new();
    for (i, g) in model.groups.iter().enumerate() {
        let Some(rep) = representative(g) else {
            continue;
        };
        let Some(v) = rep.vpr else { continue };
        let (Some(mf), Some(gf)) = (&v.matrix_file, &v.ground_truth_file) else {
            continue;
        };
        let c = &g.key.config;
        let title = format!(
            "{} [{}] {} {}→{} ({})",
            c.method(),
            c.frame_label,
            c.dataset,
            c.reference,
            c.query,
            v.matrix
        );
        let loaded = ScoreMatrix::read(&rep.run.dir.join(mf))
            .map_err(|e| e.to_string())
            .and_then(|m| {
                let gt = eventlab_core::npy::read::<bool>(rep.run.dir.join(gf))
                    .map_err(|e| e.to_string())?;
                if gt.shape != [m.n_ref, m.n_query] {
                    return Err(format!(
                        "{gf} has shape {:?} but {mf} is {}x{}",
                        gt.shape, m.n_ref, m.n_query
                    ));
                }
                Ok((m, gt.data))
            });
        let (matrix, truth) = match loaded {
            Ok(x) => x,
            Err(e) => {
                warnings.push(format!("no match plot for {}: {e}", rep.run.rel_dir));
                continue;
            }
        };
        let stem = format!(
            "matches_{i:03}_{}",
            slug(&format!(
                "{}_{}_{}_{}",
                c.method(),
                c.frame_label,
                c.pair(),
                v.matrix
            ))
        );
        match plots::overlay_figure(&title, &matrix, &truth) {
            Ok((fig, raster)) => {
                let (png, svg) = out.write_figure(&stem, &fig)?;
                let caption = format!(
                    "{title}: {} TP, {} FP, {} FN cells",
                    raster.true_positives, raster.false_positives, raster.false_negatives
                );
                plots_out.push(PagePlot { caption, png, svg });
            }
            Err(e) => warnings.push(format!("no match plot for {}: {e}", rep.run.rel_dir)),
        }
    }
    Ok(plots_out)
}
