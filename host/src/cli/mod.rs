//! Argument definitions and dispatch. Help text comes from the doc comments.

#[cfg(feature = "batch")]
mod batch;
mod bench;
mod data;
mod metrics;
#[cfg(not(all(feature = "batch", feature = "report", feature = "conformance")))]
mod missing;
mod new_plugin;
mod plugins;
#[cfg(feature = "report")]
mod report;
mod run;
#[cfg(feature = "conformance")]
mod test_plugin;

#[cfg(not(feature = "batch"))]
use missing::batch;
#[cfg(not(feature = "report"))]
use missing::report;
#[cfg(not(feature = "conformance"))]
use missing::test_plugin;

use clap::{Parser, Subcommand};
use tracing_subscriber::filter::Targets;
use tracing_subscriber::layer::SubscriberExt;
use tracing_subscriber::util::SubscriberInitExt;

/// eventlab: standardized evaluation of event-camera localization methods.
#[derive(Debug, Parser)]
#[command(name = "eventlab", version, about, long_about = None)]
pub struct Cli {
    /// More logging (-v info with layout dumps, -vv debug).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    pub verbose: u8,
    /// Only errors.
    #[arg(short, long, global = true)]
    pub quiet: bool,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a baseline on a reference/query pair of a dataset (one run per time window).
    Run(run::Args),
    /// Score a matrix against a ground truth (prints JSON).
    Metrics(metrics::Args),
    /// Inspect or convert event files.
    Data(data::Args),
    /// Build the spreadsheet, CSV, plots and HTML page from run directories.
    Report(report::Args),
    /// Batches of experiments (batch.yaml): plan, run locally or on Slurm, status.
    Batch(batch::Args),
    /// Benchmarks that print ratios against peers run in the same process.
    Bench(bench::Args),
    /// List, check, build or describe plugins.
    Plugins(plugins::Args),
    /// Scaffold a new baseline or dataset plugin (one folder, one registry line).
    NewPlugin(new_plugin::Args),
    /// Run the conformance suite against a plugin's built library.
    TestPlugin(test_plugin::Args),
}

/// Sets up tracing from -v/-q (or RUST_LOG).
pub fn init_logging(verbose: u8, quiet: bool) {
    let level = if quiet {
        "error"
    } else {
        match verbose {
            0 => "warn,eventlab_host=info",
            1 => "info",
            _ => "debug",
        }
    };
    // RUST_LOG (`info`, `eventlab_host=debug,warn`, ...) wins; a malformed value falls
    // back to the -v/-q level.
    let filter: Targets = std::env::var("RUST_LOG")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| level.parse().unwrap_or_default());
    let _ = tracing_subscriber::registry()
        .with(filter)
        .with(
            tracing_subscriber::fmt::layer()
                .with_target(false)
                .with_writer(std::io::stderr),
        )
        .try_init();
}

/// Runs a subcommand; returns the exit code.
pub fn dispatch(command: Command) -> anyhow::Result<i32> {
    match command {
        Command::Run(a) => run::exec(a),
        Command::Metrics(a) => metrics::exec(a),
        Command::Data(a) => data::exec(a),
        Command::Report(a) => report::exec(a),
        Command::Batch(a) => batch::exec(a),
        Command::Bench(a) => bench::exec(a),
        Command::Plugins(a) => plugins::exec(a),
        Command::NewPlugin(a) => new_plugin::exec(a),
        Command::TestPlugin(a) => test_plugin::exec(a),
    }
}

/// The registry of the current checkout.
pub fn registry() -> anyhow::Result<eventlab_host::registry::Registry> {
    let cwd = std::env::current_dir()?;
    Ok(eventlab_host::registry::Registry::discover(&cwd)?)
}
