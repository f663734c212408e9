//! The one error type of this crate.
//!
//! Why one type: [`crate::open_any`] hands back any reader behind one trait object, so every
//! reader must fail the same way. Every variant names the file; every decoding failure also
//! names the byte offset where the problem was found, so a user can look at the bytes
//! (`xxd -s OFFSET file`) and a bug report says exactly where a decoder went wrong.

use crate::Format;
use eventlab_core::TimeUnit;
use std::path::{Path, PathBuf};

/// Everything that can go wrong while opening, decoding or writing an event file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FormatError {
    /// The operating system refused a read, seek or write.
    #[error("cannot access {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The bytes at `offset` do not follow the format.
    #[error("{path}: byte offset {offset}: invalid {format} data: {problem}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// The format being decoded.
        format: Format,
        /// Byte offset in the file (for data inside a compressed block, the offset of the
        /// block; `problem` then says where inside it).
        offset: u64,
        /// What is wrong.
        problem: String,
    },
    /// The file ends in the middle of a record.
    #[error(
        "{path}: byte offset {offset}: file ends inside {what} ({format}); the file is truncated"
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// The format being decoded.
        format: Format,
        /// Where the incomplete record starts.
        offset: u64,
        /// Which record was cut.
        what: String,
    },
    /// A timestamp is smaller than the one before it and the options reject that.
    #[error(
        "{path}: byte offset {offset}: timestamp goes backwards at event #{index}: {t} {unit} \
         after {previous} {unit} ({format}); open with TimeOrder::Count to read it anyway \
         (the backwards steps are counted) and sort downstream"
    )]
    BackwardsTime {
        /// The file.
        path: PathBuf,
        /// The format being decoded.
        format: Format,
        /// Offset of the record holding the offending event.
        offset: u64,
        /// Zero-based index of the offending event in the stream.
        index: u64,
        /// The previous event's timestamp.
        previous: i64,
        /// The offending timestamp.
        t: i64,
        /// Unit of both timestamps.
        unit: TimeUnit,
    },
    /// An event lies outside the sensor the file declares.
    #[error(
        "{path}: byte offset {offset}: event #{index} at (x={x}, y={y}) lies outside the \
         {width}x{height} sensor the file declares ({format})"
    )]
    OutsideSensor {
        /// The file.
        path: PathBuf,
        /// The format being decoded.
        format: Format,
        /// Offset of the record holding the event.
        offset: u64,
        /// Zero-based index of the event.
        index: u64,
        /// Its column.
        x: u16,
        /// Its row.
        y: u16,
        /// Sensor width.
        width: u16,
        /// Sensor height.
        height: u16,
    },
    /// The file is valid but uses a feature this crate does not decode.
    #[error("{path}: {format}: {what} is not supported")]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// The format.
        format: Format,
        /// The feature, with a hint where one exists.
        what: String,
    },
    /// Neither the extension nor the first bytes say which format the file is.
    #[error("{path}: cannot tell the event format: {detail}")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// What was seen.
        detail: String,
    },
    /// The requested bag topic (or any event topic) is not in the bag.
    #[error("{path}: {wanted}; topics in this bag: {available}")]
    TopicNotFound {
        /// The bag.
        path: PathBuf,
        /// What was asked for, as a phrase.
        wanted: String,
        /// `topic (type)` for every connection in the bag, comma-separated.
        available: String,
    },
    /// The event source feeding a writer failed.
    #[error("reading the events to write into {path}: {source}")]
    Source {
        /// The file being written.
        path: PathBuf,
        /// The source's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// A caller passed an invalid argument (writer misuse, bad option).
    #[error("{path}: {problem}")]
    InvalidArgument {
        /// The file being written or read.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
}

/// Where a decoder is: the file and format, used to build errors tersely.
#[derive(Debug, Clone)]
pub(crate) struct Ctx {
    pub path: PathBuf,
    pub format: Format,
}

impl Ctx {
    pub fn new(path: &Path, format: Format) -> Self {
        Self {
            path: path.to_path_buf(),
            format,
        }
    }
    pub fn io(&self, source: std::io::Error) -> FormatError {
        FormatError::Io {
            path: self.path.clone(),
            source,
        }
    }
    pub fn corrupt(&self, offset: u64, problem: impl Into<String>) -> FormatError {
        FormatError::Corrupt {
            path: self.path.clone(),
            format: self.format,
            offset,
            problem: problem.into(),
        }
    }
    pub fn truncated(&self, offset: u64, what: impl Into<String>) -> FormatError {
        FormatError::Truncated {
            path: self.path.clone(),
            format: self.format,
            offset,
            what: what.into(),
        }
    }
    pub fn unsupported(&self, what: impl Into<String>) -> FormatError {
        FormatError::Unsupported {
            path: self.path.clone(),
            format: self.format,
            what: what.into(),
        }
    }
    /// Maps a read error: an early end of file becomes [`FormatError::Truncated`].
    pub fn read_err(&self, e: std::io::Error, offset: u64, what: &str) -> FormatError {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            self.truncated(offset, what)
        } else {
            self.io(e)
        }
    }
}
