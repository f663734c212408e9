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
        /// An event file: HDF5 (standard or a known foreign layout) or any format
        /// `convert` reads.
        file: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// Sensor size when the input does not declare one, e.g. `240x180`.
        #[arg(long)]
        sensor: Option<String>,
        /// ROS bag topic to read (default: the first event topic).
        #[arg(long)]
        topic: Option<String>,
        /// Address layout of an AEDAT 2.0 file whose header names no known chip.
        #[arg(long, value_enum)]
        aedat2_layout: Option<eventlab_host::ops::data::Aedat2Layout>,
    },
    /// Convert any supported recording (txt, zip, bag, aedat4, jAER aedat 2.0, raw, dat,
    /// parquet, HDF5) into the standard event file.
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
        /// Address layout of an AEDAT 2.0 file whose header names no known chip.
        #[arg(long, value_enum)]
        aedat2_layout: Option<eventlab_host::ops::data::Aedat2Layout>,
    },
}

fn parse_sensor(s: Option<String>) -> anyhow::Result<Option<eventlab_core::SensorSize>> {
    let Some(s) = s else { return Ok(None) };
    let (w, h) = s
        .split_once('x')
        .ok_or_else(|| anyhow::anyhow!("--sensor {s:?} is not WIDTHxHEIGHT"))?;
    let size = |v: &str| {
        v.parse::<u16>()
            .map_err(|e| anyhow::anyhow!("--sensor {s:?}: {v:?} is not a pixel count ({e})"))
    };
    Ok(Some(eventlab_core::SensorSize::new(size(w)?, size(h)?)))
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    match args.action {
        Action::Info {
            file,
            json,
            sensor,
            topic,
            aedat2_layout,
        } => {
            let opts = eventlab_host::ops::data::ConvertOptions {
                sensor: parse_sensor(sensor)?,
                topic,
                aedat2_layout,
            };
            let info = eventlab_host::ops::data::info(&file, &opts)?;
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
            aedat2_layout,
        } => {
            let opts = eventlab_host::ops::data::ConvertOptions {
                sensor: parse_sensor(sensor)?,
                topic,
                aedat2_layout,
            };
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
