//! `eventlab data list|fetch <dataset>`, `eventlab data info FILE` and
//! `eventlab data convert IN OUT.h5`.

use std::path::PathBuf;

use eventlab_host::config::Config;
use eventlab_host::ops::datasets::{DatasetListing, FileState, OpenedDataset};
use eventlab_host::ops::plugins::Resolver;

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
    /// A dataset's sequences: duration, size, position source and which files are here.
    List {
        /// The dataset plugin name (e.g. `brisbane_event`).
        dataset: String,
        /// Experiment configuration (default: ./config.yaml if present).
        #[arg(long, env = "EVENTLAB_CONFIG")]
        config: Option<PathBuf>,
        /// Override a configuration key, e.g. `--set data_path=/data`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Download sequences (resumable, verified) into `<data_path>/<dataset>/<seq>/raw/`.
    Fetch {
        /// The dataset plugin name.
        dataset: String,
        /// Sequences to fetch (at least one).
        #[arg(required = true)]
        sequences: Vec<String>,
        /// Also convert them to the standard files now (the plugin's prepare).
        #[arg(long)]
        prepare: bool,
        /// Experiment configuration (default: ./config.yaml if present).
        #[arg(long, env = "EVENTLAB_CONFIG")]
        config: Option<PathBuf>,
        /// Override a configuration key, e.g. `--set datasets.ecd.mirror=http://host/dir`.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Counts, span, rate, sensor, unit and polarity balance of an event file.
    Info {
        /// An event file: HDF5 (standard or a known foreign layout) or any format
        /// `convert` reads.
        file: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        /// How to read the input.
        #[command(flatten)]
        read: ReadArgs,
    },
    /// Convert any supported recording (txt, zip, bag, aedat4, jAER aedat 2.0, raw, dat,
    /// parquet, HDF5) into the standard event file.
    Convert {
        /// Input recording.
        input: PathBuf,
        /// Output `.h5` (written atomically).
        output: PathBuf,
        /// How to read the input.
        #[command(flatten)]
        read: ReadArgs,
    },
}

/// How to read a recording that does not say everything about itself.
#[derive(Debug, clap::Args)]
pub struct ReadArgs {
    /// Sensor size when the input does not declare one, e.g. `240x180`.
    #[arg(long)]
    sensor: Option<String>,
    /// ROS bag topic to read (default: the first event topic).
    #[arg(long)]
    topic: Option<String>,
    /// Address layout of an AEDAT 2.0 file whose header names no known chip.
    #[arg(long, value_enum)]
    aedat2_layout: Option<eventlab_host::ops::data::Aedat2Layout>,
}

impl ReadArgs {
    fn options(self) -> anyhow::Result<eventlab_host::ops::data::ConvertOptions> {
        Ok(eventlab_host::ops::data::ConvertOptions {
            sensor: parse_sensor(self.sensor)?,
            topic: self.topic,
            aedat2_layout: self.aedat2_layout,
        })
    }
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

fn open_dataset(
    dataset: &str,
    config: Option<PathBuf>,
    sets: &[String],
) -> anyhow::Result<(OpenedDataset, Config)> {
    let config_path = config.or_else(|| Some(PathBuf::from("config.yaml")).filter(|p| p.is_file()));
    let config = Config::load(config_path.as_deref(), sets)?;
    let resolver = Resolver::discover(&std::env::current_dir()?)?;
    Ok((OpenedDataset::open(&resolver, &config, dataset)?, config))
}

fn size_text(bytes: Option<u64>) -> String {
    match bytes {
        None => "?".into(),
        Some(b) if b >= 1 << 30 => format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64),
        Some(b) if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64),
        Some(b) => format!("{b} B"),
    }
}

fn print_listing(l: &DatasetListing) {
    println!(
        "{} ({}, {}x{}, licence {}), data in {}",
        l.dataset,
        l.camera,
        l.sensor[0],
        l.sensor[1],
        if l.licence.is_empty() {
            "unknown"
        } else {
            &l.licence
        },
        l.data_root.display()
    );
    println!(
        "  {:<22} {:>9} {:>10} {:<10} {:<9} files",
        "sequence", "duration", "size", "positions", "local"
    );
    for s in &l.sequences {
        let duration = s
            .duration_s
            .map(|d| format!("{d:.0} s"))
            .unwrap_or_else(|| "?".into());
        let here = s
            .files
            .iter()
            .filter(|f| f.state == FileState::Present)
            .count();
        let generated = s.files.is_empty();
        println!(
            "  {:<22} {:>9} {:>10} {:<10} {:<9} {here}/{}",
            s.name,
            duration,
            if generated {
                "-".into()
            } else {
                size_text(s.size_bytes)
            },
            if s.position_source.is_empty() {
                "?"
            } else {
                &s.position_source
            },
            if generated {
                "generated"
            } else {
                s.local.word()
            },
            s.files.len()
        );
    }
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    match args.action {
        Action::List {
            dataset,
            config,
            sets,
            json,
        } => {
            let (opened, _) = open_dataset(&dataset, config, &sets)?;
            let listing = opened.listing();
            if json {
                println!("{}", serde_json::to_string_pretty(&listing)?);
            } else {
                print_listing(&listing);
            }
        }
        Action::Fetch {
            dataset,
            sequences,
            prepare,
            config,
            sets,
        } => {
            let (mut opened, config) = open_dataset(&dataset, config, &sets)?;
            // Every name is checked before anything is downloaded.
            for s in &sequences {
                opened.sequence(s)?;
            }
            for s in &sequences {
                opened.fetch(s, config.offline)?;
                println!(
                    "{dataset}/{s}: fetched into {}",
                    opened.raw_dir(s).display()
                );
                if prepare {
                    let p = opened.prepare(s, config.threads)?;
                    println!("{dataset}/{s}: prepared {}", p.events_path.display());
                }
            }
        }
        Action::Info { file, json, read } => {
            let opts = read.options()?;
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
            read,
        } => {
            let opts = read.options()?;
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
