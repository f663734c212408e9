//! eventlab-events: the standard event file, and reading every HDF5 event layout in place.
//!
//! Why one crate for both: every consumer (frame builders, exporters, converters, `info`)
//! reads events through one [`EventReader`], whatever the file's layout, so a foreign
//! file needs no conversion to be used, and a fix in reading helps every layout.
//!
//! - [`StandardWriter`] writes the standard file (layout in [`meta`]), validated and atomic.
//! - [`EventReader`] reads the standard file and the known foreign layouts (Event-LAB v0,
//!   NSAVP, DSEC, e2vid), detected or declared by a [`LayoutMapping`]; it implements
//!   [`eventlab_core::EventSource`] and gives random access by index and time.
//! - [`info()`] summarizes a file (`eventlab data info FILE`).
//!
//! Non-HDF5 formats (text, bags, AEDAT, RAW, DAT, parquet) live in eventlab-formats.

#![deny(missing_docs)]

mod attrs;
pub mod checks;
mod codec;
mod column;
mod convert;
mod detect;
pub mod direct;
pub mod error;
mod filters;
pub mod info;
pub mod layout;
pub mod meta;
mod open;
mod rawchunk;
pub mod reader;
pub mod stream;
#[cfg(target_arch = "x86_64")]
mod unshuffle_x86;
pub mod writer;

pub use direct::DirectColumns;
pub use error::EventsError;
pub use info::{info, info_from_source, info_with, EventFileInfo};
pub use layout::{LayoutMapping, PolarityEncoding};
pub use meta::{EventFileMeta, FORMAT_VERSION};
pub use reader::{EventReader, OnUnsorted, ReadOptions};
pub use stream::{write_standard, StreamError};
pub use writer::{Compression, StandardWriter, WriteOptions, WriteSummary};
