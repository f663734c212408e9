//! How a file is opened: time-order policy, bag topic, sensor override, forced format,
//! AEDAT 2.0 address layout.

use crate::{Aedat2Layout, Format};
use eventlab_core::{SensorSize, TimeUnit};

/// What to do when a timestamp is smaller than the previous event's.
///
/// Real recordings occasionally carry such steps (driver restarts, merged streams). The
/// original tool silently accepted them and every time-window frame after the step was
/// wrong; here the default refuses the file, and [`TimeOrder::Count`] lets a caller read it
/// and sort downstream, with the number of steps reported in [`crate::DecodeStats`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeOrder {
    /// Fail with [`crate::FormatError::BackwardsTime`] at the first backwards step.
    #[default]
    Reject,
    /// Deliver events as stored and count the backwards steps.
    Count,
}

/// Options for [`crate::open_any`] and every reader's `open`.
#[derive(Debug, Clone, Default)]
pub struct OpenOptions {
    /// Backwards-timestamp policy (default: reject).
    pub time_order: TimeOrder,
    /// ROS bag: the topic to read. `None` picks the first connection (lowest id) whose
    /// type is a supported event message.
    pub topic: Option<String>,
    /// The sensor size, for formats that do not store it (ECD text, Parquet) or to replace
    /// a wrong one. When set, events outside it are an error.
    pub sensor: Option<SensorSize>,
    /// The unit of `t` for files that store plain integers without one (Parquet). `None`
    /// means microseconds, the unit Brisbane-Event-VPR and QCR-Event-VPR publish.
    pub time_unit: Option<TimeUnit>,
    /// Skip detection and decode as this format.
    pub format: Option<Format>,
    /// Zip archives: the member holding the events (default: `events.txt`, else the only
    /// `.txt` member).
    pub zip_member: Option<String>,
    /// AEDAT 2.0: the address-word layout, for files whose header names no chip or one
    /// this crate does not know (`None`: the header's `# AEChip:` decides; an unknown chip
    /// is an error). Contradicting a chip the header names is an error.
    pub aedat2_layout: Option<Aedat2Layout>,
}

impl OpenOptions {
    /// Default options: reject backwards time, detect the format, first event topic.
    pub fn new() -> Self {
        Self::default()
    }
    /// Sets the backwards-timestamp policy.
    pub fn time_order(mut self, order: TimeOrder) -> Self {
        self.time_order = order;
        self
    }
    /// Selects a bag topic by name.
    pub fn topic(mut self, topic: impl Into<String>) -> Self {
        self.topic = Some(topic.into());
        self
    }
    /// Declares the sensor size.
    pub fn sensor(mut self, sensor: SensorSize) -> Self {
        self.sensor = Some(sensor);
        self
    }
    /// Declares the unit of plain-integer timestamps (Parquet).
    pub fn time_unit(mut self, unit: TimeUnit) -> Self {
        self.time_unit = Some(unit);
        self
    }
    /// Forces a format.
    pub fn format(mut self, format: Format) -> Self {
        self.format = Some(format);
        self
    }
    /// Declares the AEDAT 2.0 address layout.
    pub fn aedat2_layout(mut self, layout: Aedat2Layout) -> Self {
        self.aedat2_layout = Some(layout);
        self
    }
    /// Names the zip member to read.
    pub fn zip_member(mut self, member: impl Into<String>) -> Self {
        self.zip_member = Some(member.into());
        self
    }
}
