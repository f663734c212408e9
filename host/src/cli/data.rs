//! `eventlab data info FILE` and `eventlab data convert IN OUT.h5`.

use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to do.
    #[command(subcommand)]
    pub action: Action,
}

/// Actions.
#[derive(Debug, clap::Subcommand)]
pub enum Action {
    /// Counts, span, rate, sensor, unit and polarity balance of an event file.
    Info {
        /// An HDF5 event file (standard or a known foreign layout).
        file: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Convert any supported recording (txt, zip, bag, aedat4, raw, dat, parquet, HDF5)
    /// into the standard event file.
    Convert {
        /// Input recording.
        input: PathBuf,
        /// Output `.h5` (written atomically).
        output: PathBuf,
        /// Sensor size when the input does not declare one, e.g. `240x180`.
        #[arg(long)]
        sensor: Option<String>,
        /// ROS bag topic to read (default: the first event topic).
        #[arg(long)]
        topic: Option<String>,
    },
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    match args.action {
        Action::Info { file, json } => {
            let info = eventlab_events::info(&file)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&info)?);
            } else {
                println!("{info}");
            }
        }
        Action::Convert {
            input,
            output,
            sensor,
            topic,
        } => {
            let sensor = match sensor {
                None => None,
                Some(s) => {
                    let (w, h) = s
                        .split_once('x')
                        .ok_or_else(|| anyhow::anyhow!("--sensor {s:?} is not WIDTHxHEIGHT"))?;
                    Some(eventlab_core::SensorSize::new(w.parse()?, h.parse()?))
                }
            };
            let opts = eventlab_host::ops::data::ConvertOptions { sensor, topic };
            let summary = eventlab_host::ops::data::convert(&input, &output, &opts)?;
            let span = summary
                .t_range
                .map(|(a, b)| format!(", t {a}..{b}"))
                .unwrap_or_default();
            println!(
                "wrote {}: {} events{span}, {} ON",
                output.display(),
                summary.n_events,
                summary.n_on
            );
        }
    }
    Ok(0)
}
