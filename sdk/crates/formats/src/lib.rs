//! eventlab-formats: streaming readers for every real non-HDF5 event format, and a ROS1 bag
//! writer.
//!
//! | format | reader | time unit | sensor size from |
//! |---|---|---|---|
//! | Event Camera Dataset / rpg_e2vid text (`t x y p`, t in s) | [`EcdTextReader`] | ns | `W H` first line, else [`OpenOptions::sensor`] |
//! | the same inside a `.zip` | [`open_ecd_zip`] | ns | same |
//! | ROS1 bag v2.0, `dvs_msgs/EventArray` or `event_camera_msgs/EventPacket` (evt3, mono) | [`BagEventReader`] | ns (EventArray: ROS time; EventPacket: sensor clock) | the first message's width/height |
//! | AEDAT 4.0 (iniVation DV) | [`Aedat4Reader`] | µs | the XML info node |
//! | AEDAT 2.0 (jAER; DAVIS346/DAVIS240/DVS128), pixels mirrored to a top-left origin | [`Aedat2Reader`] | µs (camera clock, 32-bit wraps unwrapped) | the `# AEChip:` header line, else [`OpenOptions::aedat2_layout`] + [`OpenOptions::sensor`] |
//! | Prophesee RAW EVT 2.0 / EVT 3.0 | [`RawReader`] | µs | `% geometry`/`% format` header, or the plugin name |
//! | Prophesee DAT | [`DatReader`] | µs | `% Width`/`% Height` header |
//! | Parquet with columns t (µs), x, y, p | `ParquetReader` (feature `parquet`, default on) | µs, or a TIMESTAMP column's unit | [`OpenOptions::sensor`] |
//!
//! Every reader implements [`eventlab_core::EventSource`] (chunked, bounded memory: at most
//! one decoded packet, message or chunk of the file is held) and [`FormatReader`] (format,
//! path, [`DecodeStats`]). [`open_any`] detects the format from the first bytes and the
//! extension. Errors ([`FormatError`]) name the file and, for decoding problems, the byte
//! offset. Timestamps that go backwards are refused by default and counted under
//! [`TimeOrder::Count`].
//!
//! Writing: [`BagWriter`] writes `dvs_msgs/EventArray`, `sensor_msgs/Imu` and
//! `sensor_msgs/Image` (mono8) topics with connection, chunk-info and index records as
//! rosbag does; [`write_events_bag`] converts any [`eventlab_core::EventSource`].
//!
//! Why own decoders instead of `eventcv-core` 1.0.11 (the Event-LAB team's Rust core,
//! Apache-2.0), which decodes the samples to the right counts:
//! - it is a whole event-vision library (frames, flow, GPU via wgpu, tokio, ONNX, C `lz4-sys`
//!   and `zstd-sys`): about five minutes to build, against seconds for this crate's
//!   pure-Rust decompressors (lz4_flex, libbz2-rs-sys, ruzstd, flate2);
//! - it rejects `event_camera_msgs/EventPacket` bags (it looks only for `dvs_msgs/EventArray`),
//!   which is how current Prophesee ROS drivers record;
//! - its `IoError` carries neither the file nor a byte offset (`Format(String)`,
//!   `Parse { line, .. }`), and it has no backwards-time policy;
//! - it has no ROS1 bag writer, which the SLAM methods need.
//!
//! The formats are small published specs (Prophesee EVT docs, ROS bag 2.0, DV's flatbuffer
//! schemas), so owning them costs a few hundred lines each and lets every error say where.
//!
//! Build cost: without the `parquet` feature the crate and its decoders build in about a
//! minute of CPU (debug); `parquet` 57 without arrow adds about 90 s of CPU (thrift, chrono,
//! num-bigint, half, hashbrown, zlib-rs, snap; measured on the 2-core CI-sized machine).

#![deny(missing_docs)]

mod aedat2;
mod aedat4;
mod check;
mod decimal;
mod detect;
mod ecd_imu;
mod ecd_text;
mod error;
mod options;
#[cfg(feature = "parquet")]
mod parquet;
mod prophesee;
mod rosbag;
mod zip;

pub use aedat2::address::Aedat2Layout;
pub use aedat2::header::{known_chip, Aedat2Header, KnownChip};
pub use aedat2::reader::Aedat2Reader;
pub use aedat4::reader::{Aedat4Compression, Aedat4Reader};
pub use aedat4::xml::StreamDescription;
pub use check::{BackwardsStep, DecodeStats};
pub use detect::{detect_format, Format};
pub use ecd_imu::read_ecd_imu;
pub use ecd_text::EcdTextReader;
pub use error::FormatError;
pub use options::{OpenOptions, TimeOrder};
#[cfg(feature = "parquet")]
pub use parquet::ParquetReader;
pub use prophesee::dat::DatReader;
pub use prophesee::header::{PropheseeHeader, RawEncoding};
pub use prophesee::raw::RawReader;
pub use rosbag::index::{bag_connections, BagConnection};
pub use rosbag::messages::EventMessageType;
pub use rosbag::msgdefs;
pub use rosbag::reader::BagEventReader;
pub use rosbag::writer::{
    write_events_bag, BagCompression, BagSummary, BagTopic, BagWriter, BagWriterOptions,
    EventBagOptions, EventBatching, ImuSample, RosMessageKind,
};
pub use zip::{open_ecd_zip, zip_entries, EcdZipReader, ZipEntry, ZipMember};

use eventlab_core::{EventChunk, EventSource, StreamInfo};
use std::path::Path;

/// What every reader of this crate offers beyond [`EventSource`].
pub trait FormatReader: EventSource<Error = FormatError> + Send {
    /// The format being decoded.
    fn format(&self) -> Format;
    /// The file (for archive members: `archive!member`).
    fn path(&self) -> &Path;
    /// Counts so far (events, backwards steps, skipped records).
    fn stats(&self) -> &DecodeStats;
}

/// Any reader of this crate, chosen at run time by [`open`].
pub struct AnyReader {
    inner: Box<dyn FormatReader>,
}

impl AnyReader {
    /// Wraps a reader.
    pub fn new(inner: Box<dyn FormatReader>) -> Self {
        Self { inner }
    }
}

impl EventSource for AnyReader {
    type Error = FormatError;
    fn info(&self) -> &StreamInfo {
        self.inner.info()
    }
    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, FormatError> {
        self.inner.next_chunk(out, max)
    }
}

impl FormatReader for AnyReader {
    fn format(&self) -> Format {
        self.inner.format()
    }
    fn path(&self) -> &Path {
        self.inner.path()
    }
    fn stats(&self) -> &DecodeStats {
        self.inner.stats()
    }
}

/// Opens `path` with the reader for its format ([`OpenOptions::format`], else
/// [`detect_format`]), keeping the format-specific accessors reachable through
/// [`FormatReader`].
pub fn open(path: &Path, opts: &OpenOptions) -> Result<AnyReader, FormatError> {
    let format = match opts.format {
        Some(f) => f,
        None => detect_format(path)?,
    };
    let inner: Box<dyn FormatReader> = match format {
        Format::EcdText => Box::new(EcdTextReader::open(path, opts)?),
        Format::Evt2 | Format::Evt3 => Box::new(RawReader::open(
            path,
            &OpenOptions {
                format: Some(format),
                ..opts.clone()
            },
        )?),
        Format::Dat => Box::new(DatReader::open(path, opts)?),
        Format::RosBag => Box::new(BagEventReader::open(path, opts)?),
        Format::Aedat4 => Box::new(Aedat4Reader::open(path, opts)?),
        Format::Aedat2 => Box::new(Aedat2Reader::open(path, opts)?),
        Format::EcdZip => Box::new(open_ecd_zip(path, opts)?),
        #[cfg(feature = "parquet")]
        Format::Parquet => Box::new(ParquetReader::open(path, opts)?),
        #[cfg(not(feature = "parquet"))]
        Format::Parquet => {
            return Err(FormatError::Unsupported {
                path: path.to_path_buf(),
                format: Format::Parquet,
                what: "Parquet in this build (enable the `parquet` feature of eventlab-formats)"
                    .into(),
            })
        }
    };
    Ok(AnyReader::new(inner))
}

/// Opens any supported event file as a boxed [`EventSource`].
pub fn open_any(
    path: &Path,
    opts: &OpenOptions,
) -> Result<Box<dyn EventSource<Error = FormatError> + Send>, FormatError> {
    Ok(Box::new(open(path, opts)?))
}
