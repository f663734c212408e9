//! The parameters: the facts of `ecd.yaml`, typed.

use std::collections::BTreeMap;

use eventlab_plugin_api::types::TimeUnitName;
use serde::{Deserialize, Serialize};

/// Every key of `ecd.yaml`.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Camera model.
    pub camera: String,
    /// Sensor width and height.
    pub sensor: [u16; 2],
    /// Licence of the data.
    pub licence: String,
    /// How to cite the dataset.
    pub citation: String,
    /// Folder URL the sequence zips are downloaded from.
    pub base_url: String,
    /// A mirror folder URL replacing `base_url` (a local copy); `null` for none.
    pub mirror: Option<String>,
    /// Unit of `t` in events.txt (documentation; the reader knows it).
    #[schemars(with = "String")]
    pub event_time_unit_in_source: TimeUnitName,
    /// Unit of the standard event file written (must be `ns`: exact from 9 decimals).
    #[schemars(with = "String")]
    pub event_time_unit: TimeUnitName,
    /// Where frame generation starts, with its unit; `null`: at the first event.
    #[schemars(with = "Option<serde_json::Value>")]
    pub start_offset: Option<eventlab_plugin_api::types::TimeValue>,
    /// Hot-pixel list file name, if the dataset published one (it does not).
    pub hot_pixels: Option<String>,
    /// The sequences.
    pub sequences: BTreeMap<String, SequenceParams>,
}

/// Whether a sequence has motion-capture ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum GroundTruth {
    /// groundtruth.txt with motion capture (checked).
    Mocap,
    /// None (outdoors).
    None,
    /// Not checked: used when the zip holds groundtruth.txt.
    Unknown,
}

/// One sequence.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SequenceParams {
    /// Ground-truth availability.
    pub ground_truth: GroundTruth,
    /// Size of `<sequence>.zip` in bytes, if known.
    pub size: Option<u64>,
    /// Hex SHA-256 of the zip, if known.
    pub sha256: Option<String>,
    /// Hex MD5 of the zip, if known.
    pub md5: Option<String>,
}
