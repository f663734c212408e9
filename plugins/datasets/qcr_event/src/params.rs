//! The parameters: the facts of `qcr_event.yaml`, typed.

use std::collections::BTreeMap;

use eventlab_events::LayoutMapping;
use serde::{Deserialize, Serialize};

/// Every key of `qcr_event.yaml`.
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
    /// Folder URL of the event HDF5 files.
    pub events_base_url: String,
    /// A mirror folder URL replacing it; `null` for none.
    pub mirror: Option<String>,
    /// The declared layout of the event HDF5 (eventlab-events' `LayoutMapping`).
    #[schemars(with = "serde_json::Value")]
    pub events_layout: LayoutMapping,
    /// The traverse whose knot times define every landmark's route percentage.
    pub knot_percents_reference: String,
    /// Where knot time 0 lies on the event clock.
    pub knot_origin: KnotOrigin,
    /// Ground-truth tolerance of the original, in percent of the route.
    pub gt_tolerance_route_pct: f64,
    /// The traverses.
    pub sequences: BTreeMap<String, SequenceParams>,
}

/// Where knot time 0 lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum KnotOrigin {
    /// At the first event plus the traverse's start offset.
    StartOffset,
    /// At the first event.
    FirstEvent,
}

pub use eventlab_sdk::params::TimeParam;

/// One traverse.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SequenceParams {
    /// `YYYY-MM-DD-HH-MM-SS` of the recording (the file is `<stamp>.hdf5`).
    pub stamp: String,
    /// Where frame generation starts, relative to the first event; `null`: not published.
    pub start_offset: Option<TimeParam>,
    /// Seconds at which the 11 landmarks were passed.
    pub knot_times_s: Vec<f64>,
    /// Size of the HDF5, if known.
    pub size: Option<u64>,
    /// SHA-256 of the HDF5, if known.
    pub sha256: Option<String>,
}
