//! The one error type of this crate: every variant names the file or the value at fault.

use std::path::PathBuf;

/// Errors while building, writing or reading run records and run directories.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// A filesystem operation failed.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done ("cannot create", "cannot read", ...).
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A name used to build a path (dataset, baseline, run key, file name) is unusable.
    #[error("invalid {what} {value:?}: {reason}")]
    InvalidName {
        /// Which name ("dataset", "run key", "file name", ...).
        what: &'static str,
        /// The value given.
        value: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// A `record.json` could not be parsed or has an unsupported schema.
    #[error("{path}: {reason}")]
    Record {
        /// The record file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The record given to [`crate::RunDir::commit`] describes another run than the
    /// directory was created for.
    #[error("record for run {record_key:?} cannot be committed into the run directory of {dir_key:?}: {field} differs")]
    IdentityMismatch {
        /// The run key the directory was created for.
        dir_key: String,
        /// The run key in the record.
        record_key: String,
        /// The first identity field that differs.
        field: &'static str,
    },
    /// The same file name was added twice to one run directory.
    #[error("run directory {dir}: file {name:?} was already added")]
    DuplicateFile {
        /// The staging directory.
        dir: PathBuf,
        /// The file name.
        name: String,
    },
    /// Writing an `.npy` file failed.
    #[error(transparent)]
    Npy(#[from] eventlab_core::npy::NpyError),
}

impl ResultsError {
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
        source: std::io::Error,
    ) -> Self {
        Self::Io {
            action,
            path: path.into(),
            source,
        }
    }
}
