//! The run record (`record.json`): what was run, what it measured, how long each stage
//! took and everything needed to reproduce it.
//!
//! Why versioned: records outlive the code that wrote them (papers cite numbers from runs
//! made months earlier). `schema_version` lets a newer eventlab read old records and lets an
//! old eventlab refuse a newer record with a clear sentence instead of misreading it.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

use crate::error::ResultsError;
use crate::frame_params::FrameParams;
use crate::metrics::Metrics;

/// The record schema this build writes; it reads this version and every older one.
pub const SCHEMA_VERSION: u32 = 1;

/// The file name of the record inside a run directory.
pub const RECORD_FILE: &str = "record.json";

/// What identifies a run: the parts of the results layout and the run key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunIdentity {
    /// Unique key of the run (a hash over everything that changes its result, computed by
    /// the host); also the name of the run's folder.
    pub run_key: String,
    /// The baseline plugin (for example `vprmethods`).
    pub baseline: String,
    /// The baseline's variant (for example `method=cosplace`), when the plugin runs several
    /// methods.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// The dataset plugin (for example `brisbane_event`).
    pub dataset: String,
    /// The reference traverse.
    pub reference: String,
    /// The query traverse.
    pub query: String,
    /// The frame parameters.
    pub frames: FrameParams,
    /// Index of this run among repeats of the same configuration (0 for the first).
    #[serde(default)]
    pub repeat: u32,
}

impl RunIdentity {
    /// `baseline` or `baseline-variant`: the method as shown in tables and legends.
    pub fn method_label(&self) -> String {
        match &self.variant {
            Some(v) if !v.is_empty() => format!("{}-{v}", self.baseline),
            _ => self.baseline.clone(),
        }
    }
}

/// Seconds spent in each pipeline stage (`None`: the stage did not run, e.g. a cache hit
/// is recorded as the time the lookup took, a skipped stage as `None`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct StageTimings {
    /// Fetching, converting and describing the data.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub data_s: Option<f64>,
    /// Building (or loading cached) frames.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub frames_s: Option<f64>,
    /// Building (or loading cached) ground truth.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub ground_truth_s: Option<f64>,
    /// Running the method (format_data + run + parse_results).
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub method_s: Option<f64>,
    /// Computing the metrics.
    #[serde(
        default,
        with = "crate::nan_null::option",
        skip_serializing_if = "Option::is_none"
    )]
    pub metrics_s: Option<f64>,
}

impl StageTimings {
    /// Stage names and values in pipeline order.
    pub fn stages(&self) -> [(&'static str, Option<f64>); 5] {
        [
            ("data", self.data_s),
            ("frames", self.frames_s),
            ("ground_truth", self.ground_truth_s),
            ("method", self.method_s),
            ("metrics", self.metrics_s),
        ]
    }

    /// The sum of the stages that ran (`None` when none did).
    pub fn total_s(&self) -> Option<f64> {
        let ran: Vec<f64> = self.stages().iter().filter_map(|(_, v)| *v).collect();
        (!ran.is_empty()).then(|| ran.iter().sum())
    }
}

/// Name and versions of one plugin used by the run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PluginProvenance {
    /// Plugin name.
    pub name: String,
    /// `baseline` or `dataset`.
    pub kind: String,
    /// The plugin's own version.
    pub version: String,
    /// The plugin-api version it was built against.
    pub api_version: String,
}

/// Checksum of one input data file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileChecksum {
    /// The file (as the host resolved it).
    pub path: String,
    /// Hex SHA-256 of its content.
    pub sha256: String,
}

/// How the run ended.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "lowercase")]
pub enum RunStatus {
    /// The run finished and its metrics are valid.
    Ok,
    /// The run failed; its metrics are absent or partial.
    Failed {
        /// The error, as shown to the user.
        error: String,
    },
}

impl RunStatus {
    /// Whether the run finished.
    pub fn is_ok(&self) -> bool {
        matches!(self, RunStatus::Ok)
    }
}

/// Everything needed to reproduce and audit a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// The eventlab version that made the run.
    pub eventlab_version: String,
    /// Every plugin used, with its versions.
    #[serde(default)]
    pub plugins: Vec<PluginProvenance>,
    /// The fully resolved configuration (defaults + files + `--set` overrides).
    pub config: serde_json::Value,
    /// Hex SHA-256 of the canonical configuration text.
    pub config_hash: String,
    /// Checksums of the input data files.
    #[serde(default)]
    pub data_files: Vec<FileChecksum>,
    /// Upstream source commits by repository (for methods built from a pinned checkout).
    #[serde(default)]
    pub upstream_commits: BTreeMap<String, String>,
    /// Every random seed used, by purpose.
    #[serde(default)]
    pub seeds: BTreeMap<String, u64>,
    /// The machine's host name.
    pub host_name: String,
    /// Start time, UTC, RFC 3339 (see [`crate::utc_rfc3339`]).
    pub started_utc: String,
    /// End time, UTC, RFC 3339.
    pub finished_utc: String,
    /// How the run ended.
    pub status: RunStatus,
    /// The run's log file, when one was kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_path: Option<String>,
}

/// One file written into a run directory, with its size and checksum (filled in by
/// [`crate::RunDir::commit`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Artifact {
    /// Path relative to the run directory.
    pub name: String,
    /// Size in bytes.
    pub bytes: u64,
    /// Hex SHA-256 of the content.
    pub sha256: String,
}

/// The whole `record.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The schema of this record ([`SCHEMA_VERSION`] when written by this build).
    pub schema_version: u32,
    /// What was run.
    #[serde(flatten)]
    pub identity: RunIdentity,
    /// What it measured.
    pub metrics: Metrics,
    /// Seconds per stage.
    pub timings: StageTimings,
    /// How to reproduce it.
    pub provenance: Provenance,
    /// The other files of the run directory (set on commit; any given value is replaced).
    #[serde(default)]
    pub artifacts: Vec<Artifact>,
}

impl RunRecord {
    /// A record at the current schema version with no artifacts listed yet.
    pub fn new(
        identity: RunIdentity,
        metrics: Metrics,
        timings: StageTimings,
        provenance: Provenance,
    ) -> Self {
        Self {
            schema_version: SCHEMA_VERSION,
            identity,
            metrics,
            timings,
            provenance,
            artifacts: Vec::new(),
        }
    }

    /// Pretty JSON text of the record (keys in declaration order; stable across runs).
    pub fn to_json(&self) -> String {
        // Serialising these plain structs cannot fail (no maps with non-string keys).
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// Parses record text read from `path` (used in messages), checking the schema version.
    pub fn from_json(text: &str, path: &Path) -> Result<Self, ResultsError> {
        let err = |reason: String| ResultsError::Record {
            path: path.to_path_buf(),
            reason,
        };
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| err(format!("not valid JSON: {e}")))?;
        let version = value
            .get("schema_version")
            .ok_or_else(|| err("not an eventlab run record: it has no schema_version".into()))?
            .as_u64()
            .ok_or_else(|| err("schema_version is not a non-negative integer".into()))?;
        if version > u64::from(SCHEMA_VERSION) {
            return Err(err(format!(
                "written with record schema {version}, but this eventlab reads schemas up to {SCHEMA_VERSION}: upgrade eventlab to read it"
            )));
        }
        if version == 0 {
            return Err(err("schema_version 0 does not exist".into()));
        }
        serde_json::from_value(value).map_err(|e| err(format!("not a valid run record: {e}")))
    }

    /// Reads and parses `path`.
    pub fn read(path: &Path) -> Result<Self, ResultsError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| ResultsError::io("cannot read", path, e))?;
        Self::from_json(&text, path)
    }
}

/// Formats a time as RFC 3339 UTC with second precision (`2026-12-14T16:20:05Z`).
pub fn utc_rfc3339(t: std::time::SystemTime) -> String {
    let secs = match t.duration_since(std::time::UNIX_EPOCH) {
        Ok(d) => d.as_secs() as i64,
        Err(e) => -(e.duration().as_secs() as i64),
    };
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        (rem % 3600) / 60,
        rem % 60
    )
}

/// Days since 1970-01-01 to (year, month, day) in the proleptic Gregorian calendar
/// (Howard Hinnant's `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (if m <= 2 { y + 1 } else { y }, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, UNIX_EPOCH};

    #[test]
    fn utc_formatting_matches_known_dates() {
        assert_eq!(utc_rfc3339(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        // 2000-02-29 12:34:56 UTC = 951827696 (leap day of a century leap year).
        assert_eq!(
            utc_rfc3339(UNIX_EPOCH + Duration::from_secs(951_827_696)),
            "2000-02-29T12:34:56Z"
        );
        // 2026-12-14 00:00:00 UTC = 1797206400.
        assert_eq!(
            utc_rfc3339(UNIX_EPOCH + Duration::from_secs(1_797_206_400)),
            "2026-12-14T00:00:00Z"
        );
        assert_eq!(
            utc_rfc3339(UNIX_EPOCH - Duration::from_secs(1)),
            "1969-12-31T23:59:59Z"
        );
    }

    #[test]
    fn timings_total_counts_only_stages_that_ran() {
        let t = StageTimings {
            data_s: Some(1.5),
            method_s: Some(2.0),
            ..Default::default()
        };
        assert_eq!(t.total_s(), Some(3.5));
        assert_eq!(StageTimings::default().total_s(), None);
    }
}
