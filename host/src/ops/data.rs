//! `eventlab data convert` and `data info`: any supported recording → the standard event
//! file, or a summary of it.
//!
//! Non-HDF5 formats are decoded by eventlab-formats, HDF5 layouts by eventlab-events; both
//! stream chunk by chunk into eventlab-events' atomic standard writer, so a recording of any
//! length converts in bounded memory and a failed conversion leaves nothing under the output
//! name.

use std::path::{Path, PathBuf};

use eventlab_core::EventSource;
use eventlab_events::{EventFileInfo, EventFileMeta, EventReader, WriteSummary};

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
    /// Address layout of a jAER AEDAT 2.0 file whose header names no known chip.
    pub aedat2_layout: Option<Aedat2Layout>,
}

/// jAER AEDAT 2.0 address layouts (mirrors eventlab-formats' enum so this API does not
/// depend on the optional formats feature).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Aedat2Layout {
    /// DAVIS cameras (DAVIS240, DAVIS346): pass the sensor size as well.
    Davis,
    /// DVS128 (128x128).
    Dvs128,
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

/// Describes any supported recording: HDF5 event files through eventlab-events, other
/// formats (with the formats feature) by streaming them once, backwards steps counted.
pub fn info(input: &Path, opts: &ConvertOptions) -> Result<EventFileInfo, ConvertError> {
    if is_hdf5(input) {
        return eventlab_events::info(input).map_err(ConvertError::Output);
    }
    info_foreign(input, opts)
}

#[cfg(feature = "formats")]
fn info_foreign(input: &Path, opts: &ConvertOptions) -> Result<EventFileInfo, ConvertError> {
    use eventlab_formats::FormatReader;
    let mut o = format_options(opts);
    o.time_order = eventlab_formats::TimeOrder::Count;
    let mut src =
        eventlab_formats::open(input, &o).map_err(|e| ConvertError::Input(e.to_string()))?;
    let bytes = std::fs::metadata(input)
        .map_err(|e| ConvertError::Input(format!("{}: {e}", input.display())))?
        .len();
    let format = src.format().name();
    let mut info = eventlab_events::info_from_source(input, bytes, format, &mut src)
        .map_err(|e| ConvertError::Input(e.to_string()))?;
    if info.sensor.is_none() {
        info.sensor = opts.sensor;
    }
    Ok(info)
}

#[cfg(not(feature = "formats"))]
fn info_foreign(input: &Path, _opts: &ConvertOptions) -> Result<EventFileInfo, ConvertError> {
    Err(without_formats(input))
}

#[cfg(feature = "formats")]
fn format_options(opts: &ConvertOptions) -> eventlab_formats::OpenOptions {
    let mut o = eventlab_formats::OpenOptions::new();
    o.sensor = opts.sensor;
    o.topic = opts.topic.clone();
    o.aedat2_layout = opts.aedat2_layout.map(|l| match l {
        Aedat2Layout::Davis => eventlab_formats::Aedat2Layout::Davis,
        Aedat2Layout::Dvs128 => eventlab_formats::Aedat2Layout::Dvs128,
    });
    o
}

#[cfg(not(feature = "formats"))]
fn without_formats(input: &Path) -> ConvertError {
    ConvertError::Input(format!(
        "{} is not an HDF5 event file, and this eventlab was built without the formats feature (bags, AEDAT, RAW, DAT, text, parquet); rebuild it with `cargo build --release -p eventlab-host` (default features)",
        input.display()
    ))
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
    convert_foreign(input, output, opts)
}

#[cfg(feature = "formats")]
fn convert_foreign(
    input: &Path,
    output: &Path,
    opts: &ConvertOptions,
) -> Result<WriteSummary, ConvertError> {
    let src = eventlab_formats::open(input, &format_options(opts))
        .map_err(|e| ConvertError::Input(e.to_string()))?;
    pump(src, input, output, opts)
}

#[cfg(not(feature = "formats"))]
fn convert_foreign(
    input: &Path,
    _output: &Path,
    _opts: &ConvertOptions,
) -> Result<WriteSummary, ConvertError> {
    Err(without_formats(input))
}
