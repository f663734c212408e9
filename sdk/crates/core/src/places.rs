//! Places: the unit a VPR method matches.
//!
//! A place is one frame of a traverse. It keeps the real timestamps it covers so that the
//! ground truth is computed from the places themselves, never from a proportional resize of
//! some other matrix (the original's implicit time-warp).

use serde::{Deserialize, Serialize};

/// One place of a traverse.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Place {
    /// Index of the frame within its frames file (stable across methods for the same frames).
    pub id: u32,
    /// First tick covered (inclusive), in the traverse's time unit.
    pub t_start: i64,
    /// Last tick covered (exclusive), in the traverse's time unit.
    pub t_end: i64,
    /// Number of events accumulated into the frame.
    pub n_events: u64,
}

impl Place {
    /// The middle of the place's time span.
    pub fn t_mid(&self) -> i64 {
        self.t_start + (self.t_end - self.t_start) / 2
    }
}
