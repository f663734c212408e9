//! eventlab-batch: many runs from one `batch.yaml`, on this machine or on a Slurm cluster.
//!
//! Why a crate of its own: the original generated a bash script that rewrote config.yaml
//! and the baseline YAMLs in place before each run, so a crash lost the batch, a rerun
//! started over, and two batches could not share a checkout. Here a batch is expanded into
//! runs with stable keys ([`plan`]), each run is one `eventlab run ...` child process with
//! every setting on its command line, and completion is recorded per run, so a batch that is
//! killed at any moment resumes where it stopped and a run that crashes, hangs or runs out
//! of memory is recorded as failed with its log while the others go on.
//!
//! - [`schema`]: the typed `batch.yaml` schema; [`plan`]: expansion and run keys.
//! - [`local`]: the resumable process pool (`--jobs N`); [`slurm`]: job arrays.
//! - [`marker`]: when a run counts as complete (what resume trusts).
//!
//! The crate does not link the host: it runs the `eventlab` binary whose path it is given.

#![warn(missing_docs)]

pub mod child;
pub mod error;
pub mod layout;
pub mod local;
pub mod marker;
pub mod plan;
pub mod schema;
pub mod signals;
pub mod slurm;
pub mod summary;
pub mod validate;
pub mod variants;
pub mod yaml_flow;

pub use error::BatchError;
pub use local::{run_local, LocalOptions};
pub use marker::{completed, DoneMarker};
pub use plan::{plan, Batch, PlannedRun, Sweep};
pub use summary::{BatchSummary, FailedRun};
