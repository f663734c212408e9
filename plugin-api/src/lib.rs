//! eventlab-plugin-api — the only crate linked by both the eventlab host and every plugin.
//!
//! > **Stability.** This crate is versioned independently of eventlab. A plugin built
//! > against `1.x` loads in any host built against `1.y` with `y >= x`. Minor versions only
//! > *append*: new root-module fields after the `last_prefix_field`, new error codes as
//! > constants, new optional JSON fields with defaults. Anything else is a major bump and a
//! > rebuild of every plugin. See [`docs::evolution`].
//!
//! # Two layers
//!
//! * [`ffi`]: the `#[repr(C)]`, `StableAbi` types that cross the dynamic-library boundary:
//!   the root modules [`ffi::BaselineMod`] and [`ffi::DatasetMod`] (prefix types), the
//!   trait objects behind them, [`PluginInfo`] and [`PluginError`]. Rich values cross as
//!   JSON strings, so the binary layout stays tiny and stable while the vocabulary grows.
//! * [`Baseline`] and [`Dataset`]: the ordinary Rust traits a plugin author implements,
//!   with typed inputs and outputs ([`types`]). The [`export_baseline!`] and
//!   [`export_dataset!`] macros write the glue: the exported root module, JSON
//!   (de)serialisation, parameter schema, and a `catch_unwind` around every call so a panic
//!   inside a plugin becomes an [`ErrorCode::PANICKED`] error instead of aborting the host.
//!
//! Only this crate and the host's loader module name `abi_stable` in code; plugin crates
//! list it as a dependency only because its derive macros expand to `::abi_stable` paths.
#![deny(missing_docs)]
// abi_stable's macros trip this lint on recent compilers (BUILD_NOTES gotcha 3).
#![allow(non_local_definitions)]

pub mod author;
pub mod client;
pub mod docs;
pub mod error;
mod export;
pub mod ffi;
pub mod info;
mod places;
pub mod types;

pub use author::{Baseline, Dataset};
pub use error::{ErrorCode, PluginError};
pub use info::{PluginInfo, PluginKind};

/// Re-exports used by the export macros; not part of the public API.
#[doc(hidden)]
pub mod __private {
    pub use crate::author::adapters::{baseline_module, dataset_module};
    pub use abi_stable;
}

/// This crate's version, stamped into every plugin's [`PluginInfo::api_version`].
pub const API_VERSION: &str = env!("CARGO_PKG_VERSION");
