//! Errors of the batch crate: every one names the file (or folder) and what is wrong.

use std::path::PathBuf;

/// A batch that could not be read, planned, run or queried.
#[derive(Debug, thiserror::Error)]
pub enum BatchError {
    /// A file or folder could not be read or written.
    #[error("{what} {path}: {source}")]
    Io {
        /// What was being done ("cannot read", "cannot create", ...).
        what: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The batch file is not valid YAML or does not match the schema.
    #[error("{path}: {message}")]
    Schema {
        /// The batch file.
        path: PathBuf,
        /// What is wrong, with the key (`batch_experiments[1].config.timewindows`) and,
        /// for YAML errors, the line and column.
        message: String,
    },
    /// An atomic write failed (the destination is untouched).
    #[error(transparent)]
    Write(#[from] eventlab_core::atomic::AtomicWriteError),
    /// Another batch process holds the lock of this batch.
    #[error("{path} is locked: another `eventlab batch run` of this batch is running on the same results folder")]
    Locked {
        /// The lock file.
        path: PathBuf,
    },
    /// An external command (sbatch, squeue, sacct, eventlab report) failed.
    #[error("{command}: {message}")]
    Command {
        /// The command line.
        command: String,
        /// Its exit status and output, or why it could not start.
        message: String,
    },
}

impl BatchError {
    /// An I/O error on `path`.
    pub fn io(what: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            what,
            path: path.into(),
            source,
        }
    }

    /// A schema error in `path`.
    pub fn schema(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::Schema {
            path: path.into(),
            message: message.into(),
        }
    }
}
