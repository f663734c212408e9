//! `eventlab report [DIR]`: spreadsheet, CSV, plots and an HTML page from run directories.

use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folder of run directories (default: `results`).
    #[arg(default_value = "results")]
    pub dir: PathBuf,
    /// Where the report goes (default: `<DIR>/report`).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    let out = args.out.unwrap_or_else(|| args.dir.join("report"));
    let summary = eventlab_report::build_report(&args.dir, &out)?;
    println!(
        "report of {} runs ({} failed) in {} groups: {}",
        summary.n_runs,
        summary.n_failed_runs,
        summary.n_groups,
        summary.index_html.display()
    );
    for w in summary.warnings.iter().chain(&summary.unreadable) {
        eprintln!("warning: {w}");
    }
    Ok(0)
}
