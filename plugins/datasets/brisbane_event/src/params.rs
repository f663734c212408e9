//! The parameters: the facts of `brisbane_event.yaml`, typed.

use std::collections::BTreeMap;

use eventlab_events::LayoutMapping;
use serde::{Deserialize, Serialize};

/// Every key of `brisbane_event.yaml`.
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
    /// Folder URL of the event HDF5 files and hot-pixel lists.
    pub events_base_url: String,
    /// Folder URL of the NMEA logs (a Zenodo record's files).
    pub positions_base_url: String,
    /// A mirror folder URL replacing both; `null` for none.
    pub mirror: Option<String>,
    /// The declared layout of the event HDF5 (eventlab-events' `LayoutMapping`).
    #[schemars(with = "serde_json::Value")]
    pub events_layout: LayoutMapping,
    /// Event topic of the ROS bags.
    pub bag_topic: String,
    /// The traverses.
    pub sequences: BTreeMap<String, SequenceParams>,
}

pub use eventlab_sdk::params::TimeParam;

/// One traverse.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SequenceParams {
    /// `YYYY-MM-DD-HH-MM-SS` of the bag (`dvs_vpr_<stamp>.*`).
    pub bag_stamp: String,
    /// The NMEA log's file name.
    pub nmea: String,
    /// Its MD5 (from the Zenodo record).
    pub nmea_md5: Option<String>,
    /// MD5 of the ROS bag (from tonic), for a bag placed by hand.
    pub bag_md5: Option<String>,
    /// Bag-clock time of the first consumer-video frame and GPS fix (Unix epoch).
    pub video_beginning: TimeParam,
    /// The value sparse-event-vpr used instead, where it differs (documentation).
    pub video_beginning_alt: Option<TimeParam>,
    /// Size of the event HDF5, if known.
    pub events_size: Option<u64>,
    /// SHA-256 of the event HDF5, if known.
    pub events_sha256: Option<String>,
    /// Whether a hot-pixel list is published.
    pub hot_pixels: bool,
}
