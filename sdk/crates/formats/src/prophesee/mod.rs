//! Prophesee files: RAW (EVT 2.0, EVT 3.0) and DAT, which share the `%` text header.

pub(crate) mod dat;
pub(crate) mod evt2;
pub(crate) mod evt3;
pub(crate) mod header;
pub(crate) mod raw;
