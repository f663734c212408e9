//! `eventlab bench frames`: frame generation against numpy, tonic and the I/O floor.
//!
//! Build with `--release` for numbers worth reporting; the table prints ratios of peers run
//! in the same process.

use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to benchmark.
    #[command(subcommand)]
    pub what: What,
}

/// Benchmarks.
#[derive(Debug, clap::Subcommand)]
pub enum What {
    /// Frames from a generated 346x260 recording, plain and gzip-4, 33 ms windows and
    /// 25,000-event frames.
    Frames {
        /// Events in the generated recording.
        #[arg(long, default_value_t = 50_000_000)]
        events: u64,
        /// Its duration in seconds.
        #[arg(long, default_value_t = 60)]
        duration_s: u64,
        /// Working folder for the generated files (default: a temporary folder).
        #[arg(long)]
        work_dir: Option<PathBuf>,
        /// Repeats per measurement (the best is reported).
        #[arg(long, default_value_t = 3)]
        repeats: usize,
    },
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    match args.what {
        What::Frames {
            events,
            duration_s,
            work_dir,
            repeats,
        } => {
            let tmp = tempfile::tempdir()?;
            let opts = eventlab_frames::BenchOptions {
                work_dir: work_dir.unwrap_or_else(|| tmp.path().to_path_buf()),
                n_events: events,
                duration_s,
                repeats,
                ..Default::default()
            };
            let report = eventlab_frames::run_frames_benchmark(&opts)?;
            println!("{report}");
        }
    }
    Ok(0)
}
