//! ROS1 bag v2.0: reading event topics and writing bags for the SLAM methods.

pub(crate) mod chunk;
pub(crate) mod index;
pub(crate) mod messages;
pub mod msgdefs;
pub(crate) mod reader;
pub(crate) mod record;
pub(crate) mod writer;
