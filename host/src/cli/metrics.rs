//! `eventlab metrics MATRIX.npy GT.npy`: score any method's output the same way.

use std::path::PathBuf;

/// Arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Score matrix [n_ref, n_query] (.npy, float32/64).
    pub matrix: PathBuf,
    /// Ground truth [n_ref, n_query] (.npy, bool/uint8).
    pub ground_truth: PathBuf,
    /// Matrix kind (default: from the matrix's eventlab sidecar).
    #[arg(long)]
    pub kind: Option<eventlab_core::MatrixKind>,
    /// Recall@K values, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,5,10")]
    pub k: Vec<usize>,
}

/// Runs it.
pub fn exec(args: Args) -> anyhow::Result<i32> {
    let report =
        eventlab_metrics::metrics_command(&args.matrix, &args.ground_truth, args.kind, &args.k)?;
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(0)
}
