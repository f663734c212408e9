//! The end-of-batch summary: counts, failed runs with their logs, and the report outcome.

use std::fmt;
use std::path::PathBuf;

use serde::Serialize;

/// A run that did not succeed.
#[derive(Debug, Clone, Serialize)]
pub struct FailedRun {
    /// Batch run key.
    pub key: String,
    /// `baseline[variant] dataset ref->query window`.
    pub label: String,
    /// What happened (exit code, signal, timeout).
    pub reason: String,
    /// The run's log.
    pub log: PathBuf,
}

/// What a batch did.
#[derive(Debug, Clone, Serialize)]
pub struct BatchSummary {
    /// Batch key.
    pub batch_key: String,
    /// `<results>/batch/<batch key>`.
    pub batch_dir: PathBuf,
    /// Runs planned.
    pub total: usize,
    /// Runs that completed now.
    pub ok: usize,
    /// Runs already complete (skipped).
    pub skipped: usize,
    /// Runs that failed now.
    pub failed: Vec<FailedRun>,
    /// Runs not started or interrupted because the batch was stopped.
    pub not_run: usize,
    /// The signal that stopped the batch, if one did.
    pub interrupted_by: Option<i32>,
    /// Outcome of `eventlab report` (`None`: not run).
    pub report: Option<String>,
    /// Wall time of the batch in seconds.
    pub elapsed_s: f64,
}

impl BatchSummary {
    /// 0 when every run is complete, 1 when some failed, 128+signal when interrupted.
    pub fn exit_code(&self) -> i32 {
        match self.interrupted_by {
            Some(s) => 128 + s,
            None if !self.failed.is_empty() || self.not_run > 0 => 1,
            None => 0,
        }
    }
}

impl fmt::Display for BatchSummary {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        writeln!(
            f,
            "batch {}: {} runs: {} ok, {} failed, {} skipped (already complete), {} not run, {:.1} s",
            self.batch_key,
            self.total,
            self.ok,
            self.failed.len(),
            self.skipped,
            self.not_run,
            self.elapsed_s
        )?;
        if let Some(s) = self.interrupted_by {
            writeln!(
                f,
                "interrupted by signal {s}; run the same command again to resume"
            )?;
        }
        for r in &self.failed {
            writeln!(
                f,
                "  FAILED {} ({}): {}\n    log: {}",
                r.label,
                r.key,
                r.reason,
                r.log.display()
            )?;
        }
        if let Some(r) = &self.report {
            writeln!(f, "report: {r}")?;
        }
        Ok(())
    }
}
