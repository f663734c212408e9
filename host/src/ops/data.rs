//! `eventlab data convert`: any supported recording → the standard event file.
//!
//! Non-HDF5 formats are decoded by eventlab-formats, HDF5 layouts by eventlab-events; both
//! stream chunk by chunk into eventlab-events' atomic standard writer, so a recording of any
//! length converts in bounded memory and a failed conversion leaves nothing under the output
//! name.

use std::path::{Path, PathBuf};

use eventlab_core::EventSource;
use eventlab_events::{EventFileMeta, EventReader, WriteSummary};

/// Why a conversion failed.
#[derive(Debug, thiserror::Error)]
pub enum ConvertError {
    /// Decoding the input failed.
    #[error("{0}")]
    Input(String),
    /// The input declares no sensor size.
    #[error("{path} does not declare its sensor size; pass --sensor WIDTHxHEIGHT")]
    NoSensor {
        /// Input.
        path: PathBuf,
    },
    /// Writing failed.
    #[error(transparent)]
    Output(#[from] eventlab_events::EventsError),
}

/// Options for a conversion.
#[derive(Debug, Clone, Default)]
pub struct ConvertOptions {
    /// Sensor size when the input does not declare one.
    pub sensor: Option<eventlab_core::SensorSize>,
    /// Bag topic to read.
    pub topic: Option<String>,
}

fn is_hdf5(path: &Path) -> bool {
    let mut magic = [0u8; 8];
    std::fs::File::open(path)
        .and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic))
        .map(|_| &magic == b"\x89HDF\r\n\x1a\n")
        .unwrap_or(false)
}

fn pump<S: EventSource>(
    mut src: S,
    input: &Path,
    output: &Path,
    opts: &ConvertOptions,
) -> Result<WriteSummary, ConvertError> {
    let info = src.info().clone();
    let sensor = info
        .sensor
        .or(opts.sensor)
        .ok_or_else(|| ConvertError::NoSensor { path: input.into() })?;
    let sha = eventlab_core::cache_key::sha256_file(input)
        .map_err(|e| ConvertError::Input(format!("{}: {e}", input.display())))?;
    let meta = EventFileMeta {
        time_unit: info.time_unit,
        sensor,
        camera: String::new(),
        source_file: input
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        source_sha256: sha,
    };
    eventlab_events::write_standard(&mut src, output, &meta).map_err(|e| match e {
        eventlab_events::StreamError::Source(e) => ConvertError::Input(e.to_string()),
        eventlab_events::StreamError::Write(e) => ConvertError::Output(e),
    })
}

/// Converts `input` into the standard event file `output`.
pub fn convert(
    input: &Path,
    output: &Path,
    opts: &ConvertOptions,
) -> Result<WriteSummary, ConvertError> {
    if is_hdf5(input) {
        let reader = EventReader::open(input).map_err(|e| ConvertError::Input(e.to_string()))?;
        return pump(reader, input, output, opts);
    }
    let mut o = eventlab_formats::OpenOptions::new();
    o.sensor = opts.sensor;
    o.topic = opts.topic.clone();
    let src = eventlab_formats::open(input, &o).map_err(|e| ConvertError::Input(e.to_string()))?;
    pump(src, input, output, opts)
}
