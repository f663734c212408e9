//! The one error type of this crate.
//!
//! Every variant names the file, and where it applies the dataset and the event index, so a
//! user who gets one knows which file is wrong and where, without a backtrace. HDF5's own
//! error stack is flattened into one readable line (the innermost frames carry the real
//! cause, such as "truncated file").

use std::path::{Path, PathBuf};

/// Anything that can go wrong while reading or writing an event file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EventsError {
    /// The operating system refused a read, write or stat.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the HDF5 signature.
    #[error("{path}: not an HDF5 file (no HDF5 signature at byte 0, 512, 1024 or 2048)")]
    NotHdf5 {
        /// The file.
        path: PathBuf,
    },
    /// The file was written by a newer HDF5 (for example h5py with `libver='latest'`) in a
    /// format version the installed libhdf5 cannot read.
    #[error(
        "{path}: written in a newer HDF5 file-format version than the installed libhdf5 {lib_version} can read \
         (typical of h5py files created with libver='latest'): {detail}. \
         Fix: rewrite it in the HDF5 1.10 format (`h5repack --high=2 in.h5 out.h5` with the tools of HDF5 >= 1.12, \
         or copy it in h5py opening the new file with libver=('earliest', 'v110'))"
    )]
    NewerFormat {
        /// The file.
        path: PathBuf,
        /// The version of the linked libhdf5.
        lib_version: String,
        /// What HDF5 said.
        detail: String,
    },
    /// The file ends before the data HDF5 expects (an interrupted download or copy).
    #[error("{path}: truncated or damaged HDF5 file: {detail}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// What HDF5 said.
        detail: String,
    },
    /// Another HDF5 failure, with HDF5's own explanation.
    #[error("{path}: {context}: {detail}")]
    Hdf5 {
        /// The file.
        path: PathBuf,
        /// What we were doing.
        context: String,
        /// HDF5's error stack, flattened.
        detail: String,
    },
    /// A dataset is compressed with a filter this build of libhdf5 does not have.
    #[error(
        "{path}: dataset {dataset} is compressed with HDF5 filter {filter_id} ({filter_name}), \
         which is not available in this build; {hint}"
    )]
    MissingFilter {
        /// The file.
        path: PathBuf,
        /// The dataset.
        dataset: String,
        /// The registered HDF5 filter id.
        filter_id: i32,
        /// Its usual name.
        filter_name: String,
        /// What to do about it.
        hint: String,
    },
    /// The file's layout matches none of the known event layouts and no mapping was given.
    #[error(
        "{path}: no known event layout found ({found}); \
         declare one with a layout mapping (group and dataset names for t, x, y, p and the time unit)"
    )]
    UnknownLayout {
        /// The file.
        path: PathBuf,
        /// What the file contains at the places looked at.
        found: String,
    },
    /// A dataset named by the layout does not exist.
    #[error("{path}: dataset {dataset} not found (needed for {role})")]
    MissingDataset {
        /// The file.
        path: PathBuf,
        /// The dataset path.
        dataset: String,
        /// What it was needed for (`t`, `x`, `t_offset`, ...).
        role: String,
    },
    /// Neither the file nor the mapping states the unit of the timestamps.
    #[error(
        "{path}: the unit of the timestamps in {dataset} is not declared in the file, \
         and the layout mapping does not declare one either; eventlab never guesses units: \
         set `time_unit` (ns, us, ms or s) in the layout mapping"
    )]
    NoTimeUnit {
        /// The file.
        path: PathBuf,
        /// The timestamp dataset.
        dataset: String,
    },
    /// A unit string in the file is not one eventlab knows.
    #[error("{path}: attribute {attribute} gives the unknown time unit {given:?} (expected ns, us, ms or s)")]
    UnknownUnit {
        /// The file.
        path: PathBuf,
        /// Where the unit was found (`/events/t@units`).
        attribute: String,
        /// The unit text.
        given: String,
    },
    /// The mapping and the file disagree about the unit.
    #[error(
        "{path}: the layout mapping declares time unit {declared} but the file's attribute {attribute} says {in_file}; \
         fix the mapping"
    )]
    UnitConflict {
        /// The file.
        path: PathBuf,
        /// Unit from the mapping.
        declared: String,
        /// Unit from the file.
        in_file: String,
        /// Where the file states it.
        attribute: String,
    },
    /// The four columns do not have the same length.
    #[error("{path}: event columns have different lengths ({lengths})")]
    ColumnLengths {
        /// The file.
        path: PathBuf,
        /// `t=..., x=..., ...`.
        lengths: String,
    },
    /// A column has a type or shape eventlab cannot read as that column.
    #[error("{path}: dataset {dataset} has {found}, which cannot be read as the {role} column")]
    UnsupportedColumn {
        /// The file.
        path: PathBuf,
        /// The dataset.
        dataset: String,
        /// The column role.
        role: String,
        /// The type or shape found.
        found: String,
    },
    /// Timestamps decrease somewhere.
    #[error(
        "{path}: timestamps go backwards at event {index} (t={t} after t={previous}){count_note}; \
         read with on_unsorted = sort to sort the events by time"
    )]
    TimeBackwards {
        /// The file.
        path: PathBuf,
        /// Index of the first event that is earlier than its predecessor.
        index: u64,
        /// Its timestamp.
        t: i64,
        /// The predecessor's timestamp.
        previous: i64,
        /// ", N backward steps in total" where counted, else empty.
        count_note: String,
    },
    /// An event lies outside the sensor.
    #[error("{path}: event {index} at (x={x}, y={y}) lies outside the {sensor} sensor")]
    OutOfSensor {
        /// The file (or the writer's destination).
        path: PathBuf,
        /// Event index.
        index: u64,
        /// Column.
        x: u16,
        /// Row.
        y: u16,
        /// The sensor.
        sensor: eventlab_core::SensorSize,
    },
    /// A value does not fit the column (negative coordinate, bad polarity, NaN time, ...).
    #[error("{path}: {dataset}[{index}] = {value}: {problem}")]
    BadValue {
        /// The file.
        path: PathBuf,
        /// Dataset (or column name for the writer).
        dataset: String,
        /// Event index.
        index: u64,
        /// The value, printed.
        value: String,
        /// What is wrong with it.
        problem: String,
    },
    /// The sensor size is neither in the file nor in the mapping.
    #[error(
        "{path}: the sensor size is not stated in the file; declare `sensor: {{width: W, height: H}}` in the layout mapping"
    )]
    SensorUnknown {
        /// The file.
        path: PathBuf,
    },
    /// A requested range or position is beyond the end of the file.
    #[error("{path}: requested events {start}..{end} but the file has {len}")]
    OutOfRange {
        /// The file.
        path: PathBuf,
        /// Start of the request.
        start: u64,
        /// End of the request.
        end: u64,
        /// Events in the file.
        len: u64,
    },
    /// A compressed chunk could not be decoded.
    #[error("{path}: dataset {dataset}, chunk {chunk} (file byte offset {offset}): {problem}")]
    CorruptChunk {
        /// The file.
        path: PathBuf,
        /// The dataset.
        dataset: String,
        /// Chunk number.
        chunk: u64,
        /// Byte offset of the chunk in the file.
        offset: u64,
        /// What went wrong.
        problem: String,
    },
    /// The caller broke the writer's contract (e.g. columns of different lengths).
    #[error("{path}: {problem}")]
    InvalidInput {
        /// The destination or source.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// The final atomic rename failed.
    #[error(transparent)]
    Atomic(#[from] eventlab_core::atomic::AtomicWriteError),
}

impl EventsError {
    /// An [`EventsError::Io`] for `path`.
    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// An [`EventsError::Hdf5`] for `path`, flattening HDF5's error stack.
    pub(crate) fn hdf5(path: &Path, context: impl Into<String>, err: &hdf5::Error) -> Self {
        Self::Hdf5 {
            path: path.to_path_buf(),
            context: context.into(),
            detail: flatten(err),
        }
    }

    /// An [`EventsError::InvalidInput`].
    pub(crate) fn invalid(path: &Path, problem: impl Into<String>) -> Self {
        Self::InvalidInput {
            path: path.to_path_buf(),
            problem: problem.into(),
        }
    }
}

/// HDF5's error stack as one line, outermost frame first, duplicates removed.
pub(crate) fn flatten(err: &hdf5::Error) -> String {
    match err.stack() {
        Some(stack) if !stack.is_empty() => {
            let mut parts: Vec<String> = Vec::new();
            for frame in stack.iter() {
                let d = frame.desc().trim().to_string();
                if !d.is_empty() && !parts.contains(&d) {
                    parts.push(d);
                }
            }
            parts.join("; ")
        }
        _ => err.to_string(),
    }
}
