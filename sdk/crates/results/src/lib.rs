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
//!
//! Writing a run and finding it again:
//!
//! ```
//! use eventlab_results::*;
//! # fn main() -> Result<(), ResultsError> {
//! # let root = tempfile::tempdir().unwrap();
//! # let root = root.path();
//! let serde_json::Value::Object(params) = serde_json::json!({"window_ms": 66}) else { unreachable!() };
//! let id = RunIdentity {
//!     run_key: "3f2a9c0d1e4b5a67".into(),
//!     baseline: "sparse_event".into(),
//!     variant: None,
//!     dataset: "qcr_event".into(),
//!     reference: "normal1".into(),
//!     query: "fast1".into(),
//!     frames: FrameParams::new(params),
//!     repeat: 0,
//! };
//! let mut dir = RunDir::create(root, &id)?;
//! let m = eventlab_core::ScoreMatrix::new(2, 2, vec![0.1, 0.9, 0.8, 0.2], eventlab_core::MatrixKind::Distance);
//! dir.add_matrix("matrix_raw", &m)?;
//! let metrics = Metrics {
//!     vpr: vec![VprMetrics {
//!         matrix: "raw".into(),
//!         recall_at_k: vec![RecallAtK { k: 1, optimistic: 1.0, pessimistic: 1.0, hits_optimistic: Some(2), hits_pessimistic: Some(2) }],
//!         pr_auc: 1.0,
//!         n_ref: 2,
//!         n_query: 2,
//!         matrix_file: Some("matrix_raw.npy".into()),
//!         ..Default::default()
//!     }],
//!     slam: None,
//! };
//! let provenance = Provenance {
//!     eventlab_version: "0.1.0".into(),
//!     plugins: vec![],
//!     config: serde_json::json!({}),
//!     config_hash: String::new(),
//!     data_files: vec![],
//!     upstream_commits: Default::default(),
//!     seeds: Default::default(),
//!     host_name: "laptop".into(),
//!     started_utc: utc_rfc3339(std::time::SystemTime::now()),
//!     finished_utc: utc_rfc3339(std::time::SystemTime::now()),
//!     status: RunStatus::Ok,
//!     log_path: None,
//! };
//! let run = dir.commit(RunRecord::new(id, metrics, StageTimings::default(), provenance))?;
//! assert!(run.path.ends_with("qcr_event/normal1_fast1/sparse_event/w66ms/3f2a9c0d1e4b5a67"));
//! let listing = list_runs(root)?;
//! assert_eq!(listing.runs.len(), 1);
//! # Ok(())
//! # }
//! ```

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
