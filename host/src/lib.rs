//! eventlab-host: the library behind the `eventlab` binary.
//!
//! Why a library: every subcommand is a thin file in the binary over functions here, so the
//! workspace tests drive the same code the CLI runs. Modules, each with one job:
//! - [`registry`]: `registry.toml` (which plugins exist, where their sources are);
//! - [`build`]: locating and building plugin libraries on demand;
//! - [`plugin`]: loading libraries across the stable ABI (the only module that names
//!   abi_stable) and converting to host types;
//! - [`scaffold`]: `eventlab new-plugin`;
//! - [`yaml`]: YAML parsing with file-and-line errors.

pub mod build;
pub mod config;
pub mod exec;
pub mod ops;
pub mod pipeline;
pub mod plugin;
pub mod registry;
pub mod scaffold;
pub mod yaml;
