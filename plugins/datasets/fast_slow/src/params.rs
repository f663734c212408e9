//! The parameters: the facts of `fast_slow.yaml`, typed.

use std::collections::BTreeMap;

use eventlab_events::LayoutMapping;
use serde::{Deserialize, Serialize};

/// Every key of `fast_slow.yaml`.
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
    /// Folder URL of the experiment (`<base_url>/<iteration>/...`).
    pub base_url: String,
    /// A mirror folder URL (`<mirror>/<file name>`); `null` for none.
    pub mirror: Option<String>,
    /// The declared layout of the event HDF5 (eventlab-events' `LayoutMapping`).
    #[schemars(with = "serde_json::Value")]
    pub events_layout: LayoutMapping,
    /// Column names of the odometry parquet.
    pub odometry_columns: OdometryColumns,
    /// Added to the odometry times to reach the event clock.
    pub odometry_time_offset: TimeParam,
    /// The traversals.
    pub sequences: BTreeMap<String, SequenceParams>,
}

/// Column names of the odometry table.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OdometryColumns {
    /// Time, ROS seconds (float).
    pub t: String,
    /// x, metres.
    pub x: String,
    /// y, metres.
    pub y: String,
}

pub use eventlab_sdk::params::TimeParam;

/// Brightness level of a traversal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Brightness {
    /// High.
    H,
    /// Medium.
    M,
    /// Low.
    L,
}

/// Query or reference traversal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Query.
    Qry,
    /// Reference.
    Ref,
}

/// One traversal.
#[derive(Debug, Clone, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SequenceParams {
    /// Experiment iteration (1-5).
    pub iteration: u32,
    /// Brightness level.
    pub brightness: Brightness,
    /// Query or reference.
    pub role: Role,
    /// Where frame generation starts, relative to the first event; `null`: at it.
    pub start_offset: Option<TimeParam>,
}

impl SequenceParams {
    /// `c_<h|m|l>_<qry|ref>`.
    pub fn stem(&self) -> String {
        let b = match self.brightness {
            Brightness::H => "h",
            Brightness::M => "m",
            Brightness::L => "l",
        };
        let r = match self.role {
            Role::Qry => "qry",
            Role::Ref => "ref",
        };
        format!("c_{b}_{r}")
    }
}
