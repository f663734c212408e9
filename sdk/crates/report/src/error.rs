//! The report's error type: every variant names the file at fault.

use std::path::PathBuf;

/// Errors that stop a report from being built. Problems with single runs (an unreadable
/// record, a missing matrix for an overlay) are not errors: they are listed in
/// [`crate::ReportSummary`] and on the page.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The results folder could not be read.
    #[error(transparent)]
    Results(#[from] eventlab_results::ResultsError),
    /// A file or folder of the report could not be written.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was being done.
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The output folder exists, is not empty and was not made by `eventlab report`:
    /// replacing it could delete someone's files.
    #[error("{path} exists and was not written by eventlab report (no {marker} inside); choose an empty or new output folder")]
    ForeignOutputDir {
        /// The output folder.
        path: PathBuf,
        /// The marker file a report folder carries.
        marker: &'static str,
    },
    /// The output folder lies inside the results folder it would be replaced from.
    #[error("the output folder {out} must not contain the results folder {results}")]
    OutputContainsResults {
        /// The output folder.
        out: PathBuf,
        /// The results folder.
        results: PathBuf,
    },
    /// The spreadsheet could not be written.
    #[error("cannot write the spreadsheet {path}: {reason}")]
    Xlsx {
        /// The xlsx file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// A plot could not be drawn.
    #[error("cannot draw {path}: {reason}")]
    Plot {
        /// The plot file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

impl ReportError {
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
