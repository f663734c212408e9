//! Plugins as the host sees them: loaded libraries with host-native methods.
//!
//! This module and [`load`] are the only host code that names `abi_stable` or the
//! plugin-api's FFI types; everything else gets [`LoadedBaseline`], [`LoadedDataset`] and
//! their instances, which speak `Result`, `String`, `PathBuf` and the typed JSON values of
//! `eventlab_plugin_api::types` (datafusion-ffi's `FFI_X`/`ForeignX` split).

pub mod load;

pub use eventlab_plugin_api::client::{BaselineInstance, DatasetInstance, PluginCallError};
pub use load::{load_baseline, load_dataset, LoadError, LoadedBaseline, LoadedDataset, PluginMeta};
