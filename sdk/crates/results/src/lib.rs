//! eventlab-results: the run record and the run directory every eventlab run leaves behind.
//!
//! Why a crate of its own: the host writes runs, the batch executors resume from them, and
//! the report reads them; all three must agree on one versioned record format and on one
//! directory layout, and none of them may ever see a half-written run. The original kept
//! results only in one spreadsheet that pooled different time windows and let PR blocks of
//! one window overwrite another's; here every run is its own directory, and tables are
//! rebuilt from those directories (`eventlab-report`).
//!
//! Layout (see [`layout`]):
//! `<results_root>/<dataset>/<reference>_<query>/<baseline>[-<variant>]/<frame label>/<run key>/`
//! holding `record.json`, the matrices and ground truths (`.npy` + `.json` sidecars) and
//! plots.

#![warn(missing_docs)]

pub mod error;
pub mod frame_params;
pub mod layout;
pub mod listing;
pub mod metrics;
pub mod nan_null;
pub mod publish;
pub mod record;
pub mod run_dir;

pub use error::ResultsError;
pub use frame_params::FrameParams;
pub use layout::{relative_run_dir, run_dir_path};
pub use listing::{list_runs, remove_stale_partials, RunListing};
pub use metrics::{Alignment, Metrics, PrPoint, RecallAtK, SlamMetrics, VprMetrics};
pub use record::{
    utc_rfc3339, Artifact, FileChecksum, PluginProvenance, Provenance, RunIdentity, RunRecord,
    RunStatus, StageTimings, RECORD_FILE, SCHEMA_VERSION,
};
pub use run_dir::{CommittedRun, GroundTruthSidecar, RunDir};
