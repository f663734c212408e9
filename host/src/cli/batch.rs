//! `eventlab batch plan|run|status FILE`: many runs from one `batch.yaml` (the paper's
//! `batch_experiments`), locally (`--jobs N`, resumable) or as a Slurm job array.

use std::path::PathBuf;
use std::time::Duration;

use eventlab_batch::{slurm, Batch, LocalOptions};

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub command: BatchCommand,
}

/// Where runs execute.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Executor {
    /// Child processes on this machine.
    Local,
    /// One Slurm job-array task per run (`sbatch`).
    Slurm,
}

/// Batch subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum BatchCommand {
    /// Print the runs a batch file expands into (key, label, command line).
    Plan {
        /// The batch file.
        file: PathBuf,
        /// Results folder the printed command lines use.
        #[arg(long)]
        results: Option<PathBuf>,
        /// One JSON object per run instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Run every run that is not complete yet (resumable: rerun after any interruption).
    Run {
        /// The batch file.
        file: PathBuf,
        /// Runs at a time (local executor; default: the file's `local.jobs`, else 1).
        #[arg(long, short)]
        jobs: Option<usize>,
        /// Where runs execute.
        #[arg(long, value_enum, default_value = "local")]
        executor: Executor,
        /// Where run directories go (default: the file's `results_path`, else `results`).
        #[arg(long)]
        results: Option<PathBuf>,
        /// Kill a run after this many seconds and record it as failed (local executor).
        #[arg(long)]
        timeout_s: Option<u64>,
        /// Do not run `eventlab report` at the end.
        #[arg(long)]
        no_report: bool,
        /// Slurm: wait until the array has finished, then report.
        #[arg(long)]
        wait: bool,
    },
    /// Where the runs of a batch stand (complete, queued in Slurm, failed with logs).
    Status {
        /// The batch file.
        file: PathBuf,
        /// Results folder (default: the file's `results_path`, else `results`).
        #[arg(long)]
        results: Option<PathBuf>,
    },
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    match args.command {
        BatchCommand::Plan {
            file,
            results,
            json,
        } => {
            let batch = Batch::load(&file)?;
            let root = batch.results_root(results.as_deref());
            for run in &batch.runs {
                if json {
                    println!(
                        "{}",
                        serde_json::json!({"key": run.key, "label": run.label(), "argv": run.argv(&root)})
                    );
                } else {
                    let line: Vec<String> = run
                        .argv(&root)
                        .iter()
                        .map(|a| slurm::shell_quote(a))
                        .collect();
                    println!(
                        "{}  {}\n    eventlab {}",
                        run.key,
                        run.label(),
                        line.join(" ")
                    );
                }
            }
            if !json {
                let dup = if batch.duplicates > 0 {
                    format!(" ({} duplicates dropped)", batch.duplicates)
                } else {
                    String::new()
                };
                println!("{} runs{dup}; batch key {}", batch.runs.len(), batch.key);
            }
            Ok(0)
        }
        BatchCommand::Run {
            file,
            jobs,
            executor,
            results,
            timeout_s,
            no_report,
            wait,
        } => {
            let batch = Batch::load(&file)?;
            let eventlab = std::env::current_exe()?;
            match executor {
                Executor::Local => {
                    let opts = LocalOptions {
                        eventlab,
                        jobs,
                        timeout: timeout_s.map(Duration::from_secs),
                        results,
                        report: !no_report,
                        progress: true,
                    };
                    let summary = eventlab_batch::run_local(&batch, &opts)?;
                    print!("{summary}");
                    Ok(summary.exit_code())
                }
                Executor::Slurm => {
                    match slurm::submit(&batch, &eventlab, results.as_deref())? {
                        None => println!("all {} runs are already complete; nothing submitted", batch.runs.len()),
                        Some(s) => println!("submitted Slurm job {} ({} array tasks, {} runs already complete); script {}", s.job_id, s.tasks, s.skipped, s.script.display()),
                    }
                    if !wait {
                        println!("follow it with: eventlab batch status {}", file.display());
                        return Ok(0);
                    }
                    eventlab_batch::signals::install();
                    let st = slurm::wait(
                        &batch,
                        results.as_deref(),
                        Duration::from_secs(10),
                        Duration::from_secs(u64::MAX / 4),
                    )?;
                    print!("{st}");
                    if !no_report && st.settled() {
                        let root = batch.results_root(results.as_deref());
                        let code = std::process::Command::new(&eventlab)
                            .arg("report")
                            .arg(&root)
                            .status()?;
                        if !code.success() {
                            eprintln!("eventlab report {}: {code}", root.display());
                        }
                    }
                    Ok(if st.complete == st.total { 0 } else { 1 })
                }
            }
        }
        BatchCommand::Status { file, results } => {
            let batch = Batch::load(&file)?;
            let st = slurm::status(&batch, results.as_deref())?;
            print!("{st}");
            Ok(if st.complete == st.total { 0 } else { 1 })
        }
    }
}
