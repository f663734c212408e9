//! eventlab-report: the combined results, rebuilt from run directories.
//!
//! `eventlab report [dir]` calls [`build_report`]: it reads every run directory under a
//! results root (`eventlab-results`), groups repeats of identical configurations, and
//! writes a spreadsheet, CSV tables, plots and an HTML page into one output folder.
//!
//! Why rebuilt and never updated in place: the original appended to one workbook run by
//! run, so its Summary averaged different time windows and repeated runs together and its
//! PR blocks overwrote each other. Here every number comes from the run directories each
//! time, groups are keyed by every parameter (see [`model`]), and the same run directories
//! always give byte-identical CSV files, identical workbook entries and identical plots.
//!
//! The output folder is built beside its final place and swapped in atomically, like a run
//! directory, so a reader never sees half a report.

#![warn(missing_docs)]

mod build;
pub mod error;
pub mod html;
pub mod model;
pub mod plots;
pub mod stats;
pub mod table;
pub mod tables;
pub mod xlsx;

pub use build::{build_report, ReportSummary, MARKER_FILE, XLSX_FILE};
pub use error::ReportError;
